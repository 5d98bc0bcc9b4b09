"""A flood of valid speed commands (up to 10 kHz for 10 s, as a hostile or
careless peer sends them): none is lost. Each one is either applied or
counted as superseded by a newer one (the last speed command wins), none is
reported as a bad payload, the rig ends at the last command's target, the
log stays small (rate-limited lines) and the node's memory returns to where
it was.

The publisher is reliable with a history long enough to repeat what the
loopback drops under load (a keep-last-10 publisher forgets a sample 1 ms
after sending it at 10 kHz: what it loses on the way is its own loss)."""

import re
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from rotor_rig_msgs.msg import SpeedCommand

from rig_helpers import RELIABLE10, Collector, latest_state, states

RATE_HZ = 10_000.0
SECONDS = 10.0
# Publisher history: 2 s of the flood, for repairs.
PUBLISHER_QOS = QoSProfile(depth=20_000, reliability=ReliabilityPolicy.RELIABLE,
                           history=HistoryPolicy.KEEP_LAST)
# The inbox reports a missing sample after 5 s (ros2_glue::inbox::GAP_TIMEOUT).
SETTLE_S = 5.0 + 3.0
LOG_LIMIT_BYTES = 100_000
RSS_MARGIN_KB = 2048


def rss_kb(pid: int) -> int:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError(f"no VmRSS for {pid}")


def commands_status(diag: Collector) -> dict[str, str] | None:
    """The key/values of the newest `commands` diagnostic status."""
    for arr in reversed(diag.msgs):
        for s in arr.status:
            if s.name.endswith(": commands"):
                return {kv.key: kv.value for kv in s.values}
    return None


def refused_warnings(rig, first: int) -> list[str]:
    """The node's WARN lines about refusals since its output line `first`."""
    return [l for l in rig.output()[first:] if l.startswith("[WARN]") and "refused:" in l]


def refusals_counted(lines: list[str], flushed: str) -> int:
    """The refusals the WARN `lines` account for: one each, plus the count of
    lines each says it held back; a flush line (`refused: FLUSHED: N similar
    lines held back`, `flushed` a regex) is only its count."""
    total = 0
    for line in lines:
        held = re.search(r"(\d+) similar lines held back", line)
        flush = re.search(rf"refused: {flushed}: \d+ similar lines held back", line)
        total += (0 if flush else 1) + (int(held.group(1)) if held else 0)
    return total


def target(i: int) -> float:
    # Distinct, valid targets (preset: drive.max_lp_speed 1500 rad/s).
    return 600.0 + (i % 500) * 0.5


def test_a_10_khz_flood_of_valid_speed_commands_loses_none(ros):
    rig = ros.start_rig("-p", "real_time_factor:=1.0")
    st = states(ros)
    diag = Collector(ros, DiagnosticArray, "/diagnostics", RELIABLE10)
    cmd = ros.node.create_publisher(SpeedCommand, "/rig/speed_command", PUBLISHER_QOS)
    assert ros.spin_until(lambda: cmd.get_subscription_count() > 0, 30)
    latest_state(ros, st, lambda s: s.sim_time_s > 1.0)
    assert ros.spin_until(lambda: commands_status(diag) is not None, 30)
    before = commands_status(diag)
    assert int(before["accepted"]) == int(before["superseded"]) == int(before["refused"]) == 0, before
    pid = rig.proc.pid
    rss_before = rss_kb(pid)
    log_before = sum(len(l) + 1 for l in rig.output())

    # The flood: paced to RATE_HZ, or as fast as this process can send.
    n = int(RATE_HZ * SECONDS)
    t0 = time.perf_counter()
    sent = 0
    for i in range(n):
        due = t0 + i / RATE_HZ
        while time.perf_counter() < due:
            pass
        cmd.publish(SpeedCommand(target_lp_speed_rad_s=target(i), ramp_rate_rad_s2=2000.0,
                                 speed_ratio=0.0))
        sent += 1
    elapsed = time.perf_counter() - t0
    print(f"sent {sent} speed commands in {elapsed:.2f} s ({sent / elapsed:.0f} Hz)")

    # Every command is accounted for once the inbox has judged its gaps.
    def counted():
        c = commands_status(diag)
        return c is not None and int(c["accepted"]) + int(c["superseded"]) + int(c["refused"]) >= sent
    assert ros.spin_until(counted, 60), commands_status(diag)
    ros.spin_for(SETTLE_S)
    c = commands_status(diag)
    accepted, superseded, refused = int(c["accepted"]), int(c["superseded"]), int(c["refused"])
    print(f"accepted {accepted}, superseded {superseded}, refused {refused} of {sent}")
    assert refused == 0, c
    assert accepted + superseded == sent, c
    # The last command won.
    last = latest_state(ros, st, lambda s: s.target_lp_speed_rad_s == target(sent - 1), timeout=30)
    assert last.refused_commands == 0

    log_bytes = sum(len(l) + 1 for l in rig.output()) - log_before
    print(f"log during the flood: {log_bytes} bytes")
    assert log_bytes < LOG_LIMIT_BYTES, rig.output()[-20:]
    assert not any("never arrived readable" in l or "malformed" in l for l in rig.output())

    rss_after = rss_kb(pid)
    print(f"RSS before {rss_before} kB, after {rss_after} kB")
    assert rss_after - rss_before <= RSS_MARGIN_KB, (rss_before, rss_after)
    assert rig.alive()


def test_a_flood_of_invalid_commands_is_refused_each_with_few_log_lines_that_count_them(ros):
    # 2000 speed commands above drive.max_lp_speed (1500 rad/s): each one
    # refused and counted; the WARN lines come 20 at once and then one a
    # second (commands::REFUSED_LOG_BURST, REFUSED_LOG_PERIOD), and the
    # lines held back are counted in the later ones, so that the lines and
    # their counts add up to every refusal.
    n_bad = 2000
    rig = ros.start_rig("-p", "real_time_factor:=1.0")
    st = states(ros)
    cmd = ros.node.create_publisher(SpeedCommand, "/rig/speed_command", PUBLISHER_QOS)
    assert ros.spin_until(lambda: cmd.get_subscription_count() > 0, 30)
    latest_state(ros, st, lambda s: s.sim_time_s > 0.5)
    first = len(rig.output())
    for i in range(n_bad):
        cmd.publish(SpeedCommand(target_lp_speed_rad_s=1600.0 + i, ramp_rate_rad_s2=100.0, speed_ratio=0.0))
    done = latest_state(ros, st, lambda s: s.refused_commands >= n_bad, timeout=60)
    assert done.refused_commands == n_bad
    assert done.target_lp_speed_rad_s == 700.0, "nothing applied"

    def counted():
        return refusals_counted(refused_warnings(rig, first), r"\S*speed_command")
    # The last count goes out once the limit lets a line through again.
    assert ros.spin_until(lambda: counted() == n_bad, 15), (counted(), refused_warnings(rig, first)[-5:])
    lines = refused_warnings(rig, first)
    print(f"{n_bad} refusals, {len(lines)} WARN lines")
    assert len(lines) <= 40, len(lines)
    assert all("above drive.max_lp_speed" in l or "similar lines held back" in l for l in lines)


def test_a_flood_of_refused_parameter_sets_is_logged_in_few_lines_that_count_them(ros):
    # 400 sets of real_time_factor above 1 in one request to a node on the
    # wall clock: each one refused by the live row's rule (it would stamp
    # the future), and the WARN lines limited and counted
    # as for a command topic (a peer must not flood the log through the
    # parameter services either). The reply (400 results, about 84 kB) is
    # over a datagram, so it also checks that a fragmented reliable reply
    # with its inline QoS reaches a Fast DDS client (third_party/rustdds,
    # item 8: before it, no reply over 64 kB ever arrived).
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    n_bad = 400
    rig = ros.start_rig("-p", "real_time_factor:=1.0")
    client = ros.node.create_client(SetParameters, "/rig/rotor_rig/set_parameters")
    assert client.wait_for_service(timeout_sec=30)
    first = len(rig.output())
    bad = [Parameter(name="real_time_factor",
                     value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=2.0 + i))
           for i in range(n_bad)]
    future = client.call_async(SetParameters.Request(parameters=bad))
    assert ros.spin_until(future.done, 60), ("no answer", rig.output()[-8:])
    results = future.result().results
    assert len(results) == n_bad
    assert all(not r.successful and "ahead of the wall clock" in r.reason for r in results), results[0]

    def counted():
        return refusals_counted(refused_warnings(rig, first), "parameter sets")
    assert ros.spin_until(lambda: counted() == n_bad, 15), (counted(), refused_warnings(rig, first)[-5:])
    lines = refused_warnings(rig, first)
    print(f"{n_bad} refused sets, {len(lines)} WARN lines")
    assert len(lines) <= 40, len(lines)
    assert rig.alive()
