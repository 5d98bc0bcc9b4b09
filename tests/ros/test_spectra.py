"""Spectra of the displacement stream: the rotation lines, the defect's
fault lines against a healthy run, a speed command moving the lines, and an
SFD lowering a resonance.

Spectra are taken over the discs' x and y channels (root of the summed power
spectra), Hann window, after the start-up transient has settled.
"""

import math

import pytest

from rotor_rig_msgs.msg import SfdEnable, SpeedCommand

from rig_helpers import (RELIABLE10, disc_spectrum, blocks, latest_state, level_at, line_frequencies,
                         publish_when_matched, stamp_ns, states, top_lines, wait_contiguous)

SETTLE_S = 1.5            # start-up transient (lightly damped supports): let it decay first
WINDOW_BLOCKS = 100       # 100 x 20 ms = 2 s: 0.5 Hz bins
# Running free would flood this Python process; a few times real time
# keeps every block while still being quick.
FAST = ("-p", "real_time_factor:=5.0")

# At 700 rad/s the faulty preset's lines at fi and 2fi - fL are more than
# 1000x the healthy run's level there (the healthy bearing has no line at
# these frequencies, only leakage and numerical noise). 20 dB keeps a wide
# margin for window placement and leakage while still failing if the defect
# did not act.
FAULT_MARGIN = 10.0
# Preset sfd at fL = 60 Hz sits on its first resonance: all three SFDs on
# brought the LP disc's amplitude from about 167 um to about 69 um (x0.41)
# when run from the start; entering the resonance by a ramp gave the same
# 167 um -> 69 um. Requiring x0.7 leaves room for the bistable response.
SFD_RATIO = 0.7


def _window(ros, collector, after_s: float):
    return wait_contiguous(ros, collector, WINDOW_BLOCKS, after_ns=int(after_s * 1e9), timeout=180)


def _assert_rotation_lines(run, lp_rad_s, ratio):
    f, amp = disc_spectrum(run)
    lines = line_frequencies(lp_rad_s, ratio)
    bin_hz = f[1] - f[0]
    top = top_lines(f, amp, 2)
    for want in (lines["fL"], lines["fH"]):
        assert any(abs(t - want) <= bin_hz for t in top), \
            f"expected fL={lines['fL']:.2f} Hz and fH={lines['fH']:.2f} Hz on top, got {top} (bin {bin_hz} Hz)"


@pytest.mark.parametrize("preset,speed,ratio,extra", [
    ("sfd", 2 * math.pi * 50.0, 1.3, ()),
    ("defect", 700.0, 1.28, ("-p", "defect.present:=false")),
])
def test_rotation_lines_dominate_at_constant_speed(ros, preset, speed, ratio, extra):
    ros.start_rig("-p", f"preset:={preset}", "-p", f"drive.initial_lp_speed:={speed}", *extra, *FAST)
    disp = blocks(ros, "displacement")
    run = _window(ros, disp, SETTLE_S)
    _assert_rotation_lines(run, speed, ratio)


def test_defect_lines_stand_above_the_healthy_run(ros):
    # Both at the preset's default 700 rad/s, where fi (132.8 Hz) meets the
    # resonance near 132 Hz: a fault-dominated speed of the run-up curve.
    speed = 700.0
    ros.start_rig("-r", "__ns:=/faulty", *FAST)
    ros.start_rig("-r", "__ns:=/healthy", "-p", "defect.present:=false", *FAST)
    faulty = blocks(ros, "displacement", ns="/faulty")
    healthy = blocks(ros, "displacement", ns="/healthy")
    f, a_f = disc_spectrum(_window(ros, faulty, SETTLE_S))
    f_h, a_h = disc_spectrum(_window(ros, healthy, SETTLE_S))
    lines = line_frequencies(speed, 1.28)
    for name in ("fi", "2fi-fL"):
        lf, lh = level_at(f, a_f, lines[name]), level_at(f_h, a_h, lines[name])
        assert lf >= FAULT_MARGIN * lh, \
            f"{name} = {lines[name]:.2f} Hz: faulty {lf:.3e} m vs healthy {lh:.3e} m (< x{FAULT_MARGIN})"
    # The shaft lines themselves are there in both runs.
    for name in ("fL", "fH"):
        assert level_at(f, a_f, lines[name]) > 0.2 * level_at(f_h, a_h, lines[name])


def test_speed_command_moves_the_lines(ros):
    ros.start_rig("-p", "preset:=sfd", *FAST)
    st = states(ros)
    disp = blocks(ros, "displacement")
    cmd = ros.node.create_publisher(SpeedCommand, "/rig/speed_command", RELIABLE10)
    new_speed = 2 * math.pi * 70.0
    publish_when_matched(ros, cmd, SpeedCommand(target_lp_speed_rad_s=new_speed, ramp_rate_rad_s2=500.0,
                                                speed_ratio=0.0))
    reached = latest_state(ros, st, lambda s: abs(s.lp_speed_rad_s - new_speed) < 1e-9, timeout=120)
    assert abs(reached.hp_speed_rad_s - 1.3 * new_speed) < 1e-6
    run = _window(ros, disp, stamp_ns(reached.header.stamp) * 1e-9 + SETTLE_S)
    _assert_rotation_lines(run, new_speed, 1.3)


def _disc_amplitude(run, prefix="lp_disc"):
    from rig_helpers import channel
    x, y = channel(run, f"{prefix}_x"), channel(run, f"{prefix}_y")
    return math.sqrt(((x - x.mean()) ** 2 + (y - y.mean()) ** 2).mean())


def test_sfd_lowers_a_resonance(ros):
    # Two rigs of preset sfd start at fL = 40 Hz, where every journal is well
    # inside its damper's clearance; the "damped" one switches its three
    # SFDs on there (switching on at the resonance itself is
    # test_commands' test_sfds_switched_on_at_the_resonance_take_the_orbit_down).
    # Both then ramp to fL = 60 Hz, onto the first resonance, and the LP
    # disc amplitudes are compared.
    start, speed = 2 * math.pi * 40.0, 2 * math.pi * 60.0
    # Two rigs' 10-channel blocks into one Python process: at 5x real time
    # (500 blocks/s) a loaded machine drops best-effort blocks faster than a
    # 100-block window can fill; 2x keeps every block and is still quick.
    for ns in ("/dry", "/damped"):
        ros.start_rig("-r", f"__ns:={ns}", "-p", "preset:=sfd", "-p", f"drive.initial_lp_speed:={start}",
                      "-p", "real_time_factor:=2.0")
    st = {ns: states(ros, ns=ns) for ns in ("/dry", "/damped")}
    disp = {ns: blocks(ros, "displacement", ns=ns) for ns in ("/dry", "/damped")}
    sfd = ros.node.create_publisher(SfdEnable, "/damped/sfd_enable", RELIABLE10)
    publish_when_matched(ros, sfd, SfdEnable(enabled=[True, True, True]))
    latest_state(ros, st["/damped"], lambda s: list(s.sfd_enabled) == [True, True, True])
    amplitude = {}
    for ns in ("/dry", "/damped"):
        cmd = ros.node.create_publisher(SpeedCommand, f"{ns}/speed_command", RELIABLE10)
        publish_when_matched(ros, cmd, SpeedCommand(target_lp_speed_rad_s=speed, ramp_rate_rad_s2=100.0,
                                                    speed_ratio=0.0))
    for ns in ("/dry", "/damped"):
        reached = latest_state(ros, st[ns], lambda s: abs(s.lp_speed_rad_s - speed) < 1e-9, timeout=120)
        run = _window(ros, disp[ns], stamp_ns(reached.header.stamp) * 1e-9 + SETTLE_S)
        amplitude[ns] = _disc_amplitude(run)
        # Done with this rig's blocks: stop taking them, so that the other
        # rig's window fills on a process that keeps up.
        ros.node.destroy_subscription(disp[ns].sub)
        disp[ns].clear()
    assert amplitude["/damped"] <= SFD_RATIO * amplitude["/dry"], \
        f"LP disc amplitude at 60 Hz: {amplitude['/dry'] * 1e6:.1f} um dry, {amplitude['/damped'] * 1e6:.1f} um with SFDs"
    print(f"LP disc amplitude at 60 Hz: {amplitude['/dry'] * 1e6:.1f} um dry, "
          f"{amplitude['/damped'] * 1e6:.1f} um with SFDs")
