"""Commands: good ones take effect, bad ones are refused (log line and
diagnostic) while the rig goes on unchanged and every sample stays finite;
a numerical blow-up never reaches a topic."""

import math

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Log
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from rotor_rig_msgs.msg import DefectCommand, SfdEnable, SpeedCommand

from rig_helpers import (RELIABLE10, Collector, blocks, channel, first_defect, latest_state,
                         publish_when_matched, stamp_ns, states, truths, wait_contiguous)

ROSOUT_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL, history=HistoryPolicy.KEEP_LAST)
FAST = ("-p", "real_time_factor:=5.0")

# (target rad/s, ramp rad/s^2, ratio, what the refusal names); preset defect:
# drive.max_lp_speed 1500 rad/s, drive.max_ramp_rate 2000 rad/s^2,
# drive.max_speed_ratio 2.
BAD_SPEED_COMMANDS = [
    (math.nan, 100.0, 0.0, "target_lp_speed_rad_s = NaN"),
    (math.inf, 100.0, 0.0, "target_lp_speed_rad_s = inf"),
    (-5.0, 100.0, 0.0, "is negative"),
    (1600.0, 100.0, 0.0, "above drive.max_lp_speed"),
    (800.0, 0.0, 0.0, "ramp_rate_rad_s2 = 0"),
    (800.0, -50.0, 0.0, "ramp_rate_rad_s2 = -50"),
    (800.0, 1e9, 0.0, "above drive.max_ramp_rate"),
    (800.0, 100.0, -1.0, "speed_ratio = -1"),
    (800.0, 100.0, math.nan, "speed_ratio = NaN"),
    (800.0, 100.0, 2.5, "above drive.max_speed_ratio = 2"),
]


def _diag_status(msgs, suffix):
    for arr in reversed(msgs):
        for s in arr.status:
            if s.name.endswith(suffix):
                yield arr, s


def test_bad_speed_commands_are_refused_and_the_rig_goes_on(ros):
    ros.start_rig(*FAST)
    st = states(ros)
    disp = blocks(ros, "displacement")
    acc = blocks(ros, "acceleration")
    diag = Collector(ros, DiagnosticArray, "/diagnostics", RELIABLE10)
    logs = Collector(ros, Log, "/rosout", ROSOUT_QOS)
    cmd = ros.node.create_publisher(SpeedCommand, "/rig/speed_command", RELIABLE10)
    before = latest_state(ros, st, lambda s: s.sim_time_s > 0.5)
    assert before.refused_commands == 0
    for target, ramp, ratio, _ in BAD_SPEED_COMMANDS:
        publish_when_matched(ros, cmd, SpeedCommand(target_lp_speed_rad_s=target, ramp_rate_rad_s2=ramp,
                                                    speed_ratio=ratio))
    n_bad = len(BAD_SPEED_COMMANDS)
    after = latest_state(ros, st, lambda s: s.refused_commands >= n_bad)
    assert after.refused_commands == n_bad
    # Unchanged: same speed, target and ratio.
    assert after.lp_speed_rad_s == before.lp_speed_rad_s == 700.0
    assert after.target_lp_speed_rad_s == 700.0
    assert after.speed_ratio == 1.28
    # One log line per refusal, naming the offending value.
    assert ros.spin_until(lambda: sum("refused" in m.msg for m in logs.msgs if m.name == "rotor_rig") >= n_bad, 30)
    refusals = [m for m in logs.msgs if m.name == "rotor_rig" and "refused" in m.msg]
    assert all(m.level == Log.WARN for m in refusals)
    for _, _, _, what in BAD_SPEED_COMMANDS:
        assert any(what in m.msg for m in refusals), (what, [m.msg for m in refusals])
    # A diagnostic says so.
    assert ros.spin_until(lambda: any(s.level == DiagnosticStatus.WARN and "refused" in s.message
                                      for _, s in _diag_status(diag.msgs, ": commands")), 30)
    # The streams go on, and every sample is finite.
    t_after = stamp_ns(after.header.stamp)
    assert ros.spin_until(lambda: any(stamp_ns(b.header.stamp) > t_after + 1e9 for b in disp.msgs), 60)
    for b in disp.msgs + acc.msgs:
        assert np.all(np.isfinite(np.asarray(b.data)))
    # A good command afterwards is accepted.
    publish_when_matched(ros, cmd, SpeedCommand(target_lp_speed_rad_s=650.0, ramp_rate_rad_s2=1000.0,
                                                speed_ratio=0.0))
    done = latest_state(ros, st, lambda s: s.lp_speed_rad_s == 650.0)
    assert done.refused_commands == n_bad
    assert abs(done.hp_speed_rad_s - 1.28 * 650.0) < 1e-9
    assert done.target_lp_speed_rad_s == 650.0


def test_speed_ratio_and_ramp_keep_speed_continuous(ros):
    ros.start_rig(*FAST)
    st = states(ros)
    cmd = ros.node.create_publisher(SpeedCommand, "/rig/speed_command", RELIABLE10)
    latest_state(ros, st, lambda s: s.sim_time_s > 0.2)
    publish_when_matched(ros, cmd, SpeedCommand(target_lp_speed_rad_s=800.0, ramp_rate_rad_s2=200.0,
                                                speed_ratio=1.35))
    # The HP rotor ramps to 1.35 x 800 at 1.35 x 200 rad/s^2 from its own
    # speed, so it arrives a little after the LP rotor.
    done = latest_state(ros, st, lambda s: s.lp_speed_rad_s == 800.0 and abs(s.hp_speed_rad_s - 1080.0) < 1e-9,
                        timeout=120)
    assert abs(done.speed_ratio - 1.35) < 1e-12
    assert abs(done.hp_speed_rad_s - 1.35 * 800.0) < 1e-9
    # During the ramp, successive states never jump by more than the ramp
    # allows over their interval (continuous speed).
    ramp = [s for s in st.msgs if 700.0 <= s.lp_speed_rad_s <= 800.0]
    for a, b in zip(ramp, ramp[1:]):
        dt = b.sim_time_s - a.sim_time_s
        if 0 < dt < 1.0:
            assert abs(b.lp_speed_rad_s - a.lp_speed_rad_s) <= 200.0 * dt + 1e-9


def _lp_orbit(run):
    """RMS orbit radius of the LP disc over a run of displacement blocks."""
    x, y = channel(run, "lp_disc_x"), channel(run, "lp_disc_y")
    return math.sqrt(((x - x.mean()) ** 2 + (y - y.mean()) ** 2).mean())


def test_sfds_switched_on_at_the_resonance_take_the_orbit_down(ros):
    # Preset sfd held at 385 rad/s, its first-order resonance with the
    # dampers off: the journals orbit beyond the dampers' clearance (LP rear
    # at e/cl about 1.5). All three are switched on there (PHYSICS.md 8.2:
    # accepted at any orbit, each wall found where its journal is). The
    # SFD-on run-up gives 71 um against 265 um off at this speed (x0.27):
    # within 5 s the LP orbit must be 0.15-0.45 of its value before, with
    # nothing refused and no reset.
    ros.start_rig("-p", "preset:=sfd", "-p", "drive.initial_lp_speed:=385.0", *FAST)
    st = states(ros)
    disp = blocks(ros, "displacement")
    diag = Collector(ros, DiagnosticArray, "/diagnostics", RELIABLE10)
    pub = ros.node.create_publisher(SfdEnable, "/rig/sfd_enable", RELIABLE10)
    settled = latest_state(ros, st, lambda s: s.sim_time_s > 2.0)
    assert settled.sfd_max_eccentricity[1] > 1.0, list(settled.sfd_max_eccentricity)
    before = _lp_orbit(wait_contiguous(ros, disp, 10, after_ns=stamp_ns(settled.header.stamp)))
    publish_when_matched(ros, pub, SfdEnable(enabled=[True, True, True]))
    on = latest_state(ros, st, lambda s: list(s.sfd_enabled) == [True, True, True])
    t_on = stamp_ns(on.header.stamp)
    after = _lp_orbit(wait_contiguous(ros, disp, 10, after_ns=t_on + 4_000_000_000))
    ratio = after / before
    print(f"LP orbit at 385 rad/s: {before * 1e6:.1f} um off, {after * 1e6:.1f} um 4 s after the switch (x{ratio:.2f})")
    assert 0.15 <= ratio <= 0.45, ratio
    late = latest_state(ros, st, lambda s: stamp_ns(s.header.stamp) > t_on + 4_000_000_000)
    assert list(late.sfd_enabled) == [True, True, True]
    assert late.refused_commands == 0
    assert max(late.sfd_max_eccentricity) < 0.95
    assert late.sim_time_s > on.sim_time_s, "no reset"
    assert ros.spin_until(lambda: any(True for _ in _diag_status(diag.msgs, ": dampers")), 30)
    resets = [kv.value for _, s in _diag_status(diag.msgs, ": numerics") for kv in s.values if kv.key == "resets"]
    assert resets and resets[0] == "0", resets
    # Switching one off again is taken too.
    pub.publish(SfdEnable(enabled=[True, False, True]))
    latest_state(ros, st, lambda s: list(s.sfd_enabled) == [True, False, True])


def test_defect_command(ros):
    ros.start_rig("-p", "preset:=sfd", *FAST)
    st, tr = states(ros), truths(ros)
    pub = ros.node.create_publisher(DefectCommand, "/rig/defect_command", RELIABLE10)
    t0 = latest_state(ros, tr, lambda t: t.sim_time_s > 0.1)
    assert first_defect(t0) is None
    publish_when_matched(ros, pub, DefectCommand(present=True, depth_m=10e-6, length_m=5e-3, initial_angle_rad=0.0))
    t1 = latest_state(ros, tr, lambda t: first_defect(t) is not None)
    d1 = first_defect(t1)
    assert d1.depth_m == 10e-6 and d1.length_m == 5e-3
    assert abs(d1.span_rad - 5e-3 / 0.058) < 1e-12
    # Longer than the ring: refused, defect unchanged.
    pub.publish(DefectCommand(present=True, depth_m=10e-6, length_m=1.0, initial_angle_rad=0.0))
    s2 = latest_state(ros, st, lambda s: s.refused_commands >= 1)
    t2 = latest_state(ros, tr, lambda t: t.sim_time_s >= s2.sim_time_s)
    assert first_defect(t2) is not None and first_defect(t2).length_m == 5e-3


def test_defect_command_moves_the_defect_to_another_location(ros):
    ros.start_rig("-p", "preset:=defect", *FAST)
    st, tr = states(ros), truths(ros)
    pub = ros.node.create_publisher(DefectCommand, "/rig/defect_command", RELIABLE10)
    t0 = latest_state(ros, tr, lambda t: t.sim_time_s > 0.1 and first_defect(t) is not None)
    assert first_defect(t0).location == DefectCommand.LOCATION_INNER
    assert first_defect(t0).line_hz == t0.inner_defect_freq_hz
    publish_when_matched(ros, pub, DefectCommand(present=True, depth_m=10e-6, length_m=2e-3,
                                                 initial_angle_rad=0.0, location=DefectCommand.LOCATION_ROLLER))
    t1 = latest_state(ros, tr, lambda t: first_defect(t) is not None
                      and first_defect(t).location == DefectCommand.LOCATION_ROLLER)
    # Span on the roller's radius rr = (ro - ri)/2 = 4 mm; the line is 2*fs.
    assert abs(first_defect(t1).span_rad - 2e-3 / 0.004) < 1e-12
    assert first_defect(t1).line_hz == t1.roller_defect_freq_hz
    assert abs(t1.roller_defect_freq_hz - 2 * t1.roller_spin_freq_hz) < 1e-9
    # No such location: refused, the defect stays on the roller.
    s1 = latest_state(ros, st, lambda s: s.sim_time_s >= t1.sim_time_s)
    pub.publish(DefectCommand(present=True, depth_m=10e-6, length_m=2e-3, initial_angle_rad=0.0, location=7))
    s2 = latest_state(ros, st, lambda s: s.refused_commands > s1.refused_commands)
    t2 = latest_state(ros, tr, lambda t: t.sim_time_s >= s2.sim_time_s)
    assert first_defect(t2).location == DefectCommand.LOCATION_ROLLER


def test_a_blow_up_never_reaches_a_topic(ros):
    # A bearing a hundred thousand times too stiff for the step: RK4 diverges
    # within a millisecond of simulated time, every time.
    rig = ros.start_rig("-p", "bearing.contact_stiffness:=1.0e13", "-p", "real_time_factor:=0.0")
    disp = blocks(ros, "displacement")
    acc = blocks(ros, "acceleration")
    diag = Collector(ros, DiagnosticArray, "/diagnostics", RELIABLE10)

    def error_status():
        return [s for _, s in _diag_status(diag.msgs, ": numerics") if s.level == DiagnosticStatus.ERROR]

    assert ros.spin_until(lambda: error_status(), 60), [s for a in diag.msgs for s in a.status]
    assert "blow-up" in error_status()[0].message
    # After repeated futile resets the node holds, and says so.
    assert ros.spin_until(lambda: any("holding" in s.message for s in error_status()), 60)
    assert rig.wait_line(lambda l: "holding" in l, timeout=30)
    ros.spin_for(1.0)
    assert rig.alive()
    for b in disp.msgs + acc.msgs:
        assert np.all(np.isfinite(np.asarray(b.data)))


# Payloads that are not a SpeedCommand: nothing at all, shorter than the
# CDR encapsulation header, and a header with a cut body.
EMPTY = b""
CUT_HEADER = b"\x00\x01"
CUT_BODY = b"\x00\x01\x00\x00\x01\x02\x03"


def test_bad_payloads_are_refused_and_never_hide_the_next_command(ros):
    rig = ros.start_rig(*FAST)
    st = states(ros)
    logs = Collector(ros, Log, "/rosout", ROSOUT_QOS)
    cmd = ros.node.create_publisher(SpeedCommand, "/rig/speed_command", RELIABLE10)
    latest_state(ros, st, lambda s: s.sim_time_s > 0.2)
    # The very first sample of a publisher is empty, then a valid command:
    # the command takes effect (RustDDS drops the empty sample unread, and a
    # reliable reader alone would wait for it for ever).
    assert ros.spin_until(lambda: cmd.get_subscription_count() > 0, 30)
    cmd.publish(EMPTY)
    cmd.publish(SpeedCommand(target_lp_speed_rad_s=650.0, ramp_rate_rad_s2=1000.0, speed_ratio=0.0))
    latest_state(ros, st, lambda s: s.target_lp_speed_rad_s == 650.0, timeout=30)
    # The empty one is refused, counted and logged (once the reliable
    # protocol had time to deliver it, a few seconds).
    s1 = latest_state(ros, st, lambda s: s.refused_commands >= 1, timeout=30)
    assert s1.refused_commands == 1, s1.refused_commands
    # In the middle of a stream: a cut header, a cut body, an empty one.
    for payload, target in [(CUT_HEADER, 600.0), (CUT_BODY, 620.0), (EMPTY, 640.0)]:
        cmd.publish(payload)
        cmd.publish(SpeedCommand(target_lp_speed_rad_s=target, ramp_rate_rad_s2=1000.0, speed_ratio=0.0))
        latest_state(ros, st, lambda s, t=target: s.target_lp_speed_rad_s == t, timeout=30)
    s2 = latest_state(ros, st, lambda s: s.refused_commands >= 4, timeout=30)
    assert s2.refused_commands == 4, s2.refused_commands
    # Each refusal is a WARN line on /rosout naming the topic, located in
    # the node's command code (not in the logger).
    def bad_lines():
        return [m for m in logs.msgs if m.name == "rotor_rig" and "refused" in m.msg and "speed_command" in m.msg]
    assert ros.spin_until(lambda: len(bad_lines()) >= 4, 30), [m.msg for m in logs.msgs]
    for m in bad_lines():
        assert m.level == Log.WARN
        assert m.file.endswith(".rs") and not m.file.endswith("logging.rs"), (m.file, m.line)
        assert m.line > 0
    assert any("never arrived readable" in m.msg for m in bad_lines())
    assert any("malformed" in m.msg for m in bad_lines())
    assert rig.alive()


def test_accepted_commands_are_logged_at_a_limited_rate(ros):
    ros.start_rig(*FAST)
    st = states(ros)
    logs = Collector(ros, Log, "/rosout", ROSOUT_QOS)
    cmd = ros.node.create_publisher(SpeedCommand, "/rig/speed_command", QoSProfile(
        depth=100, reliability=ReliabilityPolicy.RELIABLE))
    latest_state(ros, st, lambda s: s.sim_time_s > 0.2)
    assert ros.spin_until(lambda: cmd.get_subscription_count() > 0, 30)
    for i in range(40):
        cmd.publish(SpeedCommand(target_lp_speed_rad_s=600.0 + i, ramp_rate_rad_s2=1000.0, speed_ratio=0.0))
    latest_state(ros, st, lambda s: s.target_lp_speed_rad_s == 639.0, timeout=30)
    ros.spin_for(1.5)
    info = [m for m in logs.msgs if m.name == "rotor_rig" and m.msg.startswith("speed command")]
    assert 1 <= len(info) <= 5, [m.msg for m in info]
    assert latest_state(ros, st, lambda s: True).refused_commands == 0
