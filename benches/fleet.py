#!/usr/bin/env python3
"""Many rigs started at once: is every one seen by one subscriber?

    python3 benches/fleet.py --rigs 32                  # RTF 0.1, 30 s, LOCALHOST
    python3 benches/fleet.py --rigs 8 --rtf 1.0 --seconds 20
    python3 benches/fleet.py --rigs 16 --subscriber-last   # rigs first, then the subscriber
    python3 benches/fleet.py --rigs 8 --stall 2.0       # the subscriber stopped 2 s at their start

Starts N `rotor_rig_node` processes, each in its own namespace
(`-r __ns:=/rigK`), on one domain, all within the same second, and one rclpy
subscriber process (the venv's rmw, Fast DDS) to every /rigK/state and
/rigK/acceleration (on rclpy's EventsExecutor, the blocks taken raw and
only their header read, best effort with a queue of 50 blocks:
`--executor single` for the SingleThreadedExecutor, `--block-queue N`;
`--param NAME:=VALUE` gives every rig one more parameter). Everything runs inside ONE private network namespace
(`unshare -n`, only the loopback up: no discovery traffic leaves the
machine; needs root). After --seconds of wall time it prints, per rig: its
DDS participant id (from the SPDP port it holds, `ss`), seen or not (a state
or a block received), the time of the first message after the start, states
received, blocks/s of acceleration, the gaps in their stamps (a step of more
than 1.5 blocks), and what the subscriber's graph knows of it (the node by
name, and its state/acceleration writers); then the datagrams the kernel
dropped per socket (full receive buffers) and a summary line `FLEET ...`.
`--receive-buffer BYTES` gives the subscriber a Fast DDS profile whose UDP
sockets ask for that receive buffer (the DDS tuning ROS 2 documents for
high-rate data; the kernel caps it at net.core.rmem_max).
`--subscriber-nice N` runs the subscriber at nice N (-5: ahead of the
rigs, so that its sockets are drained while the nodes fill the cores).
`--capture FILE` writes the loopback's traffic as a pcap file and counts
the jumps in each block writer's sequence numbers on the wire (blocks a rig
never sent, against the gaps the subscriber counted);
`--second-subscriber S` then starts a fresh subscriber for S s and says
which of the rigs the first missed it sees.

`--stall S` stops the subscriber (SIGSTOP) for S s from the rigs' start, as
a starved process would be: its sockets overflow, and what follows shows
whether discovery recovers from lost datagrams.

Per rig it also prints the real-time factor as delivered (the slope of the
least-squares line through (arrival, simulated time) of its states and of
its acceleration blocks), its overruns, the CPU time of the nodes and of the
subscriber, and the load average at the end (the machine is shared: say it
with every figure).

Exits 1 when a rig was never seen or one of its two writers stayed unknown.
Run at a low real_time_factor (the default, 0.1) so that CPU does not decide
discovery; `--rtf 1.0` measures the fleet at real time.
"""
import argparse
import json
import os
import re
import shutil
import signal
import socket
import statistics
import struct
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
NODE = os.path.join(REPO, "target", "release", "rotor_rig_node")
VENV = os.environ.get("ROTOR_RIG_VENV", os.path.join(REPO, ".venv"))
# RTPS well-known ports (spec 9.6.2.3): SPDP unicast = 7400 + 250 d + 10 + 2 pid.
PB, DG, D1, PG = 7400, 250, 10, 2
DOMAIN = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)


def outside():
    """Re-run this script inside a private network namespace, the venv sourced."""
    script = ('set -e; ip link set lo up; export ROTOR_RIG_VENV="$1"; shift; '
              'source "$0/launch-scripts/env.sh"; exec python "$0/benches/fleet.py" --inside "$@"')
    cmd = ["unshare", "-n", "bash", "-c", script, REPO, VENV] + sys.argv[1:]
    sys.exit(subprocess.call(cmd))


def participant_ids(pids):
    """{process id: DDS participant id} from the SPDP unicast port each holds."""
    out = subprocess.run(["ss", "-uanpH"], capture_output=True, text=True).stdout
    base = PB + DG * DOMAIN + D1
    found = {}
    for line in out.splitlines():
        m = re.search(r":(\d+)\s.*pid=(\d+)", line)
        if not m:
            continue
        port, pid = int(m.group(1)), int(m.group(2))
        if pid in pids and port >= base and (port - base) % PG == 0 and port - base < 2 * 120:
            found[pid] = min(found.get(pid, 999), (port - base) // PG)
    return found


def socket_drops(owners):
    """{(owner, local port): datagrams dropped} of the sockets that dropped any."""
    out = subprocess.run(["ss", "-uanpmH"], capture_output=True, text=True).stdout
    drops, sock = {}, None
    for line in out.splitlines():
        m = re.search(r":(\d+)\s+\S+\s+users:\(\(.*?pid=(\d+)", line)
        if m:
            sock = (owners.get(int(m.group(2)), m.group(2)), int(m.group(1)))
        d = re.search(r"skmem:\(.*,d(\d+)\)", line)
        if d and sock and int(d.group(1)) > 0:
            drops[sock] = int(d.group(1))
    return drops


def block_head(raw):
    """(stamp ns, sample rate Hz, samples per channel) of a SampleBlock from its
    CDR bytes: the header and the fields before `data`, without turning the
    samples into Python objects. CDR aligns each primitive to its size,
    counted from the end of the 4-byte encapsulation header."""
    little = raw[1] & 1  # encapsulation 0x0001: CDR little-endian
    end = "<" if little else ">"
    pos = 4

    def take(fmt, size):
        nonlocal pos
        pos += (-(pos - 4)) % size
        value = struct.unpack_from(end + fmt, raw, pos)[0]
        pos += size
        return value

    def skip_string():
        nonlocal pos
        length = take("I", 4)  # with its terminating NUL
        pos += length

    sec, nanosec = take("i", 4), take("I", 4)
    skip_string()  # header.frame_id
    rate_hz = take("d", 8)
    for _ in range(take("I", 4)):  # channel_names
        skip_string()
    skip_string()  # unit
    samples = take("I", 4)
    return sec * 10**9 + nanosec, rate_hz, samples


def listen(args):
    """The subscriber process: tallies per rig, as JSON on stdout at the end.

    It takes the acceleration blocks as raw CDR and reads only their
    header (`block_head`), and runs on rclpy's EventsExecutor (a C++ event
    queue) unless `--executor single`: the default SingleThreadedExecutor
    rebuilds its wait set of all 2N subscriptions in Python for every
    message, so with many rigs the subscriber, not the rigs, was the limit."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rotor_rig_msgs.msg import RigState, SampleBlock

    lock = threading.Lock()
    tally = [{"first": None, "states": 0, "blocks": 0, "gaps": 0, "last": None, "state_fit": [0.0] * 5,
              "block_fit": [0.0] * 5, "block_span": [None, None], "overruns": 0, "gap_s": []}
             for _ in range(args.rigs)]
    t_origin = time.monotonic()

    def fit(sums, sim, now):
        """Running sums for a least-squares line sim time = a + rtf * arrival
        (arrival jitter averages out, unlike a two-point ratio)."""
        x = now - t_origin
        for i, v in enumerate((1.0, x, sim, x * x, x * sim)):
            sums[i] += v

    def state(k, m):
        now = time.monotonic()
        with lock:
            t = tally[k]
            t["states"] += 1
            t["first"] = t["first"] or now
            fit(t["state_fit"], m.sim_time_s, now)
            t["overruns"] = m.overruns

    def block(k, raw):
        now = time.monotonic()
        stamp, rate_hz, samples = block_head(raw)
        period = 1e9 * samples / rate_hz
        with lock:
            t = tally[k]
            t["blocks"] += 1
            t["first"] = t["first"] or now
            fit(t["block_fit"], stamp * 1e-9, now)
            t["block_span"] = [t["block_span"][0] or now, now]
            if t["last"] is not None and stamp - t["last"] > 1.5 * period:
                t["gaps"] += 1
                t["gap_s"].append(round(now - t_origin, 2))
            t["last"] = stamp

    rclpy.init()
    node = rclpy.create_node("fleet_listener")
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    # Sensor-data QoS (best effort, volatile) with a queue of a second of
    # blocks instead of rclpy's 5 (100 ms): a subscriber of 2N topics on a
    # shared core is sometimes away longer than that.
    sensor_data = QoSProfile(depth=args.block_queue, reliability=ReliabilityPolicy.BEST_EFFORT,
                             durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    for k in range(args.rigs):
        node.create_subscription(RigState, f"/rig{k}/state", lambda m, k=k: state(k, m), reliable)
        node.create_subscription(SampleBlock, f"/rig{k}/acceleration", lambda m, k=k: block(k, m),
                                 sensor_data, raw=True)
    executor = EventsExecutor() if args.executor == "events" else SingleThreadedExecutor()
    executor.add_node(node)
    print("LISTENING", flush=True)
    end = time.monotonic() + args.seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    names = {ns for _, ns in node.get_node_names_and_namespaces()}
    for k, t in enumerate(tally):
        t["node"] = f"/rig{k}" in names
        t["writers"] = [node.count_publishers(f"/rig{k}/state"),
                        node.count_publishers(f"/rig{k}/acceleration")]
    for t in tally:
        t["subscriber_cpu_s"] = time.process_time()  # every thread of this process
    print(json.dumps(tally), flush=True)
    node.destroy_node()
    rclpy.shutdown()


# Every process the script started, stopped at its exit whatever happened
# (a subscriber that died used to leave its rigs running).
STARTED = []


def stop(procs):
    for p in procs:
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()


def tallies_of(listener, timeout):
    """The subscriber's tallies, the last line it prints."""
    lines = listener.communicate(timeout=timeout)[0].strip().splitlines()
    if not lines:
        sys.exit(f"fleet.py: the subscriber ended without its tallies (exit status "
                 f"{listener.returncode}; --logs DIR keeps its stderr)")
    return json.loads(lines[-1])


def start_rigs(args):
    procs = []
    for k in range(args.rigs):
        cmd = [args.node, "--ros-args", "-r", f"__ns:=/rig{k}", "-p", f"real_time_factor:={args.rtf}",
               "-p", f"preset:={args.preset}", "-p", "node.status_period_s:=1000.0"]
        if args.own_clock:
            cmd += ["-r", f"/clock:=/rig{k}/clock"]
        for param in args.param:
            cmd += ["-p", param]
        log = open(os.path.join(args.logs, f"rig{k}.log"), "w") if args.logs else subprocess.DEVNULL
        procs.append(subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT))
    STARTED.extend(procs)
    return procs


def receive_buffer_profile(size, folder):
    """A Fast DDS profile (its path, in `folder`) whose UDPv4 sockets ask for `size` bytes of
    receive buffer (the kernel caps it at net.core.rmem_max), the tuning ROS 2's
    DDS-tuning guide gives for high-rate data; shared memory is left out, as no
    rig speaks it."""
    path = os.path.join(folder, "receive_buffer.xml")
    with open(path, "w") as f:
        f.write(f"""<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>udp_receive_buffer</transport_id>
      <type>UDPv4</type>
      <receiveBufferSize>{size}</receiveBufferSize>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="fleet_subscriber" is_default_profile="true">
    <rtps>
      <userTransports><transport_id>udp_receive_buffer</transport_id></userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
""")
    return path


def start_listener(args, seconds):
    cmd = [sys.executable, os.path.abspath(__file__), "--inside", "--listen", "--rigs", str(args.rigs),
           "--seconds", str(seconds), "--executor", args.executor,
           "--block-queue", str(args.block_queue)]
    err = open(os.path.join(args.logs, "subscriber.log"), "w") if args.logs else None
    env = dict(os.environ)
    if args.receive_buffer:
        args.profile_dir = tempfile.TemporaryDirectory(prefix="fleet_")  # gone at exit
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = receive_buffer_profile(args.receive_buffer,
                                                                       args.profile_dir.name)
    if args.subscriber_nice:
        cmd = ["nice", "-n", str(args.subscriber_nice)] + cmd
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err, text=True, env=env)
    STARTED.append(p)
    if p.stdout.readline().strip() != "LISTENING":
        sys.exit("fleet.py: the subscriber did not start")
    return p


def capture(path, seconds):
    """Write what passes on the loopback for `seconds` as a pcap file (a
    diagnosis aid, read with Wireshark): with tcpdump when there is one,
    else from Python (which misses packets under load)."""
    if shutil.which("tcpdump"):
        dump = subprocess.Popen(["tcpdump", "-i", "lo", "-B", "65536", "-s", "0", "-w", path, "udp"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(seconds)
        dump.terminate()
        dump.wait()
        return
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
    s.bind(("lo", 0))
    s.settimeout(0.2)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 64 << 20)
    end = time.time() + seconds
    with open(path, "wb") as out:
        out.write(struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, 262144, 1))
        while time.time() < end:
            try:
                pkt, addr = s.recvfrom(262144)
            except socket.timeout:
                continue
            if addr[2] == socket.PACKET_OUTGOING:
                continue  # the loopback shows each datagram twice
            t = time.time()
            out.write(struct.pack("<IIII", int(t), int((t % 1) * 1e6), len(pkt), len(pkt)) + pkt)


# Sample blocks are the only samples above this size (a state is 0.2 kB).
BLOCK_MIN_BYTES = 10_000
# RTPS submessage ids: DATA, DATA_FRAG.
DATA, DATA_FRAG = 0x15, 0x16


def wire_jumps(path):
    """Read a capture of `capture`: {(writer GUID prefix, entity id, port it
    sent to): (samples, jumps)} for every writer that sent sample blocks, a
    jump being a sequence number that does not follow the one before. A block the
    subscriber missed that is a jump here was never sent; one that is not
    was lost on the subscriber's side."""
    offsets = {1: 14, 113: 16, 276: 20, 0: 4}  # link-layer header per pcap link type
    sns = {}
    with open(path, "rb") as f:
        head = f.read(24)
        if len(head) < 24:
            return {}
        link = struct.unpack("<I", head[20:24])[0]
        while True:
            record = f.read(16)
            if len(record) < 16:
                break
            packet = f.read(struct.unpack("<I", record[8:12])[0])
            ip = packet[offsets.get(link, 14):]
            if len(ip) < 28 or ip[0] >> 4 != 4 or ip[9] != 17:  # IPv4, UDP
                continue
            udp = (ip[0] & 15) * 4
            port, rtps = struct.unpack(">H", ip[udp + 2:udp + 4])[0], ip[udp + 8:]
            if rtps[:4] != b"RTPS":
                continue
            prefix, pos = rtps[8:20].hex(), 20
            while pos + 4 <= len(rtps):
                kind, flags = rtps[pos], rtps[pos + 1]
                end = "<" if flags & 1 else ">"
                length = struct.unpack(end + "H", rtps[pos + 2:pos + 4])[0]
                body = rtps[pos + 4:pos + 4 + length] if length else rtps[pos + 4:]
                if kind in (DATA, DATA_FRAG) and len(body) >= 32:
                    writer = body[8:12].hex()
                    hi, lo = struct.unpack(end + "iI", body[12:20])
                    if kind == DATA:
                        block = len(body) > BLOCK_MIN_BYTES
                    else:  # counted once, at its first fragment
                        first, size = struct.unpack(end + "I", body[20:24])[0], \
                            struct.unpack(end + "I", body[28:32])[0]
                        block = first == 1 and size > BLOCK_MIN_BYTES
                    if block:
                        sns.setdefault((prefix, writer, port), []).append((hi << 32) + lo)
                if length == 0:
                    break
                pos += 4 + length
    return {w: (len(v), sum(b != a + 1 for a, b in zip(v, v[1:]))) for w, v in sns.items()}


def cpu_seconds(pid):
    """User + system CPU time of a running process so far [s]."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def machine_cpu():
    """(busy, total) jiffies of every CPU so far, from /proc/stat's first
    line as compare.py's `cpu_times` reads it (user … steal; guest time is
    inside user, so not added again): busy is all but idle and iowait
    (steal included: the machine was not ours)."""
    with open("/proc/stat") as f:
        fields = [int(v) for v in f.readline().split()[1:9]]
    idle = fields[3] + fields[4]
    return sum(fields) - idle, sum(fields)


def busy_fraction(start, end):
    """Share of the machine's CPU time that was busy between two `machine_cpu()`."""
    total = end[1] - start[1]
    return (end[0] - start[0]) / total if total > 0 else 0.0


def rate(sums):
    """Simulated seconds per wall second as the subscriber received them: the
    slope of the least-squares line through (arrival, sim time)."""
    n, sx, sy, sxx, sxy = sums
    den = n * sxx - sx * sx
    if n < 20 or den <= 0.0:
        return None
    return (n * sxy - sx * sy) / den


def fmt_rtf(r):
    return "-" if r is None else f"{r:.4f}"


def run(args):
    capturing = None
    if args.capture:
        capturing = threading.Thread(target=capture, args=(args.capture, args.seconds), daemon=True)
        capturing.start()
    procs, t0, busy_start = [], time.monotonic(), machine_cpu()
    if args.subscriber_last:
        procs = start_rigs(args)
    lead = 0.0 if args.subscriber_last else args.subscriber_lead
    listener = start_listener(args, lead + args.seconds + 3.0)
    if not args.subscriber_last:
        time.sleep(lead)
        t0, busy_start = time.monotonic(), machine_cpu()
        if args.stall > 0:
            listener.send_signal(signal.SIGSTOP)
        procs = start_rigs(args)
    started_in = time.monotonic() - t0
    if args.stall > 0:
        time.sleep(args.stall)
        listener.send_signal(signal.SIGCONT)
    time.sleep(max(0.0, min(3.0, args.seconds) - (time.monotonic() - t0)))
    owners = {p.pid: f"rig{k}" for k, p in enumerate(procs)} | {listener.pid: "subscriber"}
    ids = participant_ids(owners)
    drops_early = socket_drops(owners)
    time.sleep(max(0.0, args.seconds - 0.5 - (time.monotonic() - t0)))
    drops = socket_drops(owners)  # while the subscriber still runs
    # The nodes' CPU and the machine's over the same window as the figures,
    # [rigs' start, now]: read after the subscriber's exit, they also held
    # its shutdown (seconds with 2N subscriptions), beyond the window.
    window = time.monotonic() - t0
    rig_cpu = [cpu_seconds(p.pid) for p in procs if p.poll() is None]
    busy_end = machine_cpu()
    tallies = tallies_of(listener, args.seconds + 60)
    late = None
    if args.second_subscriber > 0:
        # A fresh subscriber while the rigs run on: does it see those the first missed?
        second = start_listener(args, args.second_subscriber)
        late = tallies_of(second, args.second_subscriber + 60)
    crashed = [k for k, p in enumerate(procs) if p.poll() is not None]
    stop(procs)
    wall = args.seconds
    print(f"rigs started in {started_in:.2f} s; subscriber participant id {ids.get(listener.pid)}; "
          f"rtf {args.rtf}, {wall:g} s, range {os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '(unset)')}"
          f"{f', subscriber stalled {args.stall:g} s' if args.stall else ''}, subscriber receive "
          f"buffer {f'{args.receive_buffer} B asked' if args.receive_buffer else 'Fast DDS default'}")
    fmt = lambda d: ", ".join(f"{who}:{port} {n}" for (who, port), n in sorted(d.items(), key=lambda kv: -kv[1]))
    print(f"datagrams dropped (full receive buffer) at 3 s: {fmt(drops_early) or 'none'}")
    print(f"datagrams dropped (full receive buffer) by the end: {fmt(drops) or 'none'}")
    print(f"{'rig':>5} {'pid':>4} {'seen':>5} {'first_s':>8} {'states':>7} {'blocks/s':>9} {'gaps':>5} "
          f"{'graph':>6} {'writers':>8} {'rtf_state':>9} {'rtf_accel':>9} {'overruns':>8}")
    unseen, firsts, rtfs = [], [], []
    for k, t in enumerate(tallies):
        rtf_state, rtf_accel = rate(t["state_fit"]), rate(t["block_fit"])
        rtfs += [r for r in (rtf_state, rtf_accel) if r is not None]
        span = (t["block_span"][1] - t["block_span"][0]) if t["block_span"][0] else 0.0
        t["rate"] = t["blocks"] / span if span > 0 else 0.0
        first = None if t["first"] is None else t["first"] - t0
        (unseen.append(k) if first is None else firsts.append(first))
        first_txt = f"{first:8.2f}" if first is not None else f"{'-':>8}"
        print(f"rig{k:<2} {ids.get(procs[k].pid, '?'):>4} {'NO' if first is None else 'yes':>5} {first_txt} "
              f"{t['states']:>7} {t['rate']:>9.2f} {t['gaps']:>5} {'node' if t['node'] else '-':>6} "
              f"{t['writers'][0]}/{t['writers'][1]:<6} {fmt_rtf(rtf_state):>9} {fmt_rtf(rtf_accel):>9} "
              f"{t['overruns']:>8}")
    first_txt = (f"first seen median {statistics.median(firsts):.2f} s max {max(firsts):.2f} s"
                 if firsts else "none seen")
    partial = [k for k, t in enumerate(tallies) if t["first"] is not None and min(t["writers"]) == 0]
    if rig_cpu and tallies:
        busy = busy_fraction(busy_start, busy_end)
        print(f"CPU in the {window:.1f} s from the rigs' start: rig nodes median {statistics.median(rig_cpu):.2f} s "
              f"max {max(rig_cpu):.2f} s (sum {sum(rig_cpu):.1f} s, {sum(rig_cpu) / window:.2f} cores); "
              f"the machine's {os.cpu_count()} cores {100 * busy:.0f} % busy; subscriber "
              f"{tallies[0]['subscriber_cpu_s']:.2f} s over its whole run")
    gap_seconds = sorted(int(g) for t in tallies for g in t.get("gap_s", []))
    if gap_seconds:
        by_second = {sec: gap_seconds.count(sec) for sec in sorted(set(gap_seconds))}
        print("gaps by second since the subscriber's start: "
              + ", ".join(f"{sec}:{n}" for sec, n in by_second.items()))
    if capturing is not None:
        capturing.join(timeout=30)
        wire = wire_jumps(args.capture)
        caveat = "" if shutil.which("tcpdump") else \
            "; captured from Python, which misses packets under load: a jump may be the capture's"
        print(f"on the wire ({args.capture}): {len(wire)} writers sent blocks, "
              f"{sum(n for n, _ in wire.values())} blocks, {sum(j for _, j in wire.values())} "
              f"sequence-number jumps (blocks never sent; the subscriber counted "
              f"{sum(t['gaps'] for t in tallies)} gaps{caveat})")
    if late is not None:
        missed = [k for k in unseen + partial if late[k]["first"] is not None and min(late[k]["writers"]) > 0]
        print(f"a second subscriber started at {args.seconds:g} s saw {sum(t['first'] is not None for t in late)} "
              f"of {args.rigs} in {args.second_subscriber:g} s; of those the first missed, it saw fully: {missed}")
    print(f"FLEET rigs={args.rigs} seen={args.rigs - len(unseen)} unseen={unseen} "
          f"writer_unknown={partial} {first_txt} gaps={sum(t['gaps'] for t in tallies)} crashed={crashed} "
          f"rtf_min={fmt_rtf(min(rtfs) if rtfs else None)} "
          f"load={' '.join(open('/proc/loadavg').read().split()[:3])}")
    return 1 if unseen or partial or crashed else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--listen", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--node", default=NODE, help=f"the node binary (default {NODE})")
    ap.add_argument("--rigs", type=int, default=32)
    ap.add_argument("--rtf", default="0.1", help="real_time_factor, with a decimal point")
    ap.add_argument("--preset", default="defect")
    ap.add_argument("--seconds", type=float, default=30.0, help="wall time after the start")
    ap.add_argument("--subscriber-last", action="store_true",
                    help="start the rigs first and the subscriber after them")
    ap.add_argument("--subscriber-lead", type=float, default=2.0,
                    help="s the subscriber runs before the rigs start (default order)")
    ap.add_argument("--stall", type=float, default=0.0,
                    help="stop the subscriber for this many s from the rigs' start")
    ap.add_argument("--second-subscriber", type=float, default=0.0,
                    help="then start a fresh subscriber for this many s (which side forgot?)")
    ap.add_argument("--own-clock", action="store_true",
                    help="each rig publishes its /clock as /rigK/clock (-r /clock:=/rigK/clock)")
    ap.add_argument("--executor", choices=["events", "single"], default="events",
                    help="the subscriber's rclpy executor (default events: EventsExecutor)")
    ap.add_argument("--block-queue", type=int, default=50,
                    help="the subscriber's queue of acceleration blocks (default 50: 1 s)")
    ap.add_argument("--receive-buffer", type=int, default=0,
                    help="bytes of UDP receive buffer the subscriber asks for (a Fast DDS "
                         "profile; default 0: Fast DDS's own)")
    ap.add_argument("--subscriber-nice", type=int, default=0, metavar="N",
                    help="run the subscriber at nice N (negative: ahead of the rigs; needs root)")
    ap.add_argument("--param", action="append", default=[], metavar="NAME:=VALUE",
                    help="one more node parameter for every rig (repeatable; doubles with a "
                         "decimal point, e.g. node.tick_period_s:=0.02)")
    ap.add_argument("--logs", help="a folder for each rig's output and the subscriber's stderr")
    ap.add_argument("--capture", help="a pcap file of the loopback traffic (diagnosis aid)")
    args = ap.parse_args()
    if "." not in args.rtf:
        sys.exit("fleet.py: --rtf needs a decimal point (a ROS double)")
    if not (1 <= args.rigs <= 100):
        sys.exit("fleet.py: --rigs in 1..100")
    if not args.inside:
        outside()
    if args.listen:
        sys.exit(listen(args))
    if args.logs:
        os.makedirs(args.logs, exist_ok=True)
    try:
        code = run(args)
    finally:
        stop(STARTED)
    sys.exit(code)


if __name__ == "__main__":
    main()
