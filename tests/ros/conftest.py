"""pytest fixtures for the rclpy tests of the rotor_rig node.

Every test starts the node as a separate process (``rig_node``) and talks to
it with its own rclpy context on its own ROS domain, so that tests never see
each other's participants. Everything runs inside a private network
namespace: ``tests/ros/run.sh`` creates it; when pytest is started some other
way, this file re-executes pytest under ``unshare -n`` before anything speaks
DDS, and refuses to run if that is impossible.
"""

from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
NODE_BINARY = Path(os.environ.get("ROTOR_RIG_NODE", REPO / "target" / "release" / "rotor_rig_node"))


# --------------------------------------------------------------------------
# Network isolation: only the loopback interface may exist.

def _interfaces() -> set[str]:
    """Interfaces of this process's network namespace (/proc/self/net/dev;
    /sys/class/net would show the namespace sysfs was mounted in)."""
    try:
        with open("/proc/self/net/dev") as f:
            lines = f.read().splitlines()[2:]
    except OSError:
        return {"?"}
    return {line.split(":", 1)[0].strip() for line in lines if ":" in line}


def _ensure_private_namespace() -> None:
    if os.environ.get("ROTOR_RIG_TESTS_ALLOW_NETWORK") == "1":
        return
    if _interfaces() <= {"lo"}:
        subprocess.run(["ip", "link", "set", "lo", "up"], check=False,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return
    if os.environ.get("ROTOR_RIG_NETNS_REEXEC") == "1":
        sys.stderr.write("conftest: still not in a private network namespace after unshare -n; refusing to run\n")
        sys.stderr.flush()
        os._exit(3)
    env = dict(os.environ, ROTOR_RIG_NETNS_REEXEC="1")
    argv = ["unshare", "-n", "--", "sh", "-c", 'ip link set lo up && exec "$@"', "sh",
            sys.executable, "-m", "pytest", *sys.argv[1:]]
    sys.stderr.write("conftest: re-executing pytest inside a private network namespace (unshare -n)\n")
    sys.stderr.flush()
    try:
        os.execvpe("unshare", argv, env)
    except OSError as e:
        sys.stderr.write(f"conftest: cannot unshare -n ({e}); run tests/ros/run.sh as root\n")
        os._exit(3)


_ensure_private_namespace()

import pytest  # noqa: E402
import rclpy  # noqa: E402
import rclpy.executors  # noqa: E402
from rclpy.context import Context  # noqa: E402

# Each test gets its own ROS domain (ids 100..199, cycling).
_domains = itertools.cycle(range(100, 200))


class RigProcess:
    """The node as a child process; its console output is collected."""

    def __init__(self, args: list[str], env: dict[str, str]):
        self.args = args
        self.lines: list[str] = []
        self._lock = threading.Lock()
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, env=env, bufsize=1)
        self._pump = threading.Thread(target=self._read, daemon=True)
        self._pump.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            with self._lock:
                self.lines.append(line.rstrip("\n"))

    def output(self) -> list[str]:
        with self._lock:
            return list(self.lines)

    def wait_line(self, predicate, timeout: float = 60.0) -> str | None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for line in self.output():
                if predicate(line):
                    return line
            if self.proc.poll() is not None:
                time.sleep(0.2)
                return next((l for l in self.output() if predicate(l)), None)
            time.sleep(0.05)
        return None

    def finish(self, timeout: float = 30.0) -> int:
        """Wait for the process to exit by itself; return its exit code."""
        code = self.proc.wait(timeout=timeout)
        self._pump.join(timeout=10)
        return code

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout: float = 20.0) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self._pump.join(timeout=5)
        return self.proc.returncode


class RosSession:
    """One test's ROS world: a domain, an rclpy context and node, and the
    rig processes started in it."""

    def __init__(self, domain: int):
        self.domain = domain
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node(f"rig_test_{domain}", context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.rigs: list[RigProcess] = []

    def env(self, extra: dict[str, str] | None = None) -> dict[str, str]:
        env = dict(os.environ)
        env["ROS_DOMAIN_ID"] = str(self.domain)
        env.update(extra or {})
        return env

    def start_rig(self, *ros_args: str, node_args: tuple[str, ...] = (), env: dict[str, str] | None = None,
                  wait_ready: bool = True) -> RigProcess:
        if not NODE_BINARY.exists():
            pytest.fail(f"{NODE_BINARY} is missing: build it with `cargo build --release -p rotor_rig` "
                        "(tests/ros/run.sh does)")
        args = [str(NODE_BINARY), *node_args, "--ros-args", *ros_args]
        rig = RigProcess(args, self.env(env))
        self.rigs.append(rig)
        if wait_ready:
            line = rig.wait_line(lambda l: l.startswith("READY "), timeout=60)
            if line is None:
                out = "\n".join(rig.output()[-30:])
                pytest.fail(f"node did not start: {' '.join(args)}\n{out}")
        return rig

    def spin_until(self, condition, timeout: float = 30.0, step: float = 0.02) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=step)
        return bool(condition())

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, timeout=seconds)

    def close(self) -> None:
        for rig in self.rigs:
            rig.stop()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def ros():
    session = RosSession(next(_domains))
    try:
        yield session
    finally:
        session.close()


@pytest.fixture(scope="session")
def node_binary() -> Path:
    return NODE_BINARY
