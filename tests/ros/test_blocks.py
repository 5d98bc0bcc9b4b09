"""Sample blocks: layout, declared rate, documented channels, exact and
contiguous timestamps on both time bases, finite samples."""

import numpy as np

from rig_helpers import (ACCELERATION_CHANNELS, BLOCK, DISPLACEMENT_CHANNELS, RATE, blocks,
                         contiguous_runs, now_ns, stamp_ns, wait_contiguous)

BLOCK_NS = 20_000_000  # 512 samples at 25.6 kHz: exactly 20 ms


def _check_layout(b, names, unit, frame):
    assert b.sample_rate_hz == RATE
    assert list(b.channel_names) == names
    assert b.unit == unit
    assert b.header.frame_id == frame
    assert b.samples_per_channel == BLOCK
    assert len(b.data) == len(names) * BLOCK
    assert np.all(np.isfinite(np.asarray(b.data)))


def _check_sim_stamps(disp, acc, same_instants=True):
    # Sim-time stamps: block k starts at exactly k * 20 ms.
    for b in disp.msgs + acc.msgs:
        assert stamp_ns(b.header.stamp) % BLOCK_NS == 0, b.header.stamp
    # Whatever arrived (best effort may drop): strictly increasing, no
    # duplicate, never an overlap; gaps are whole blocks.
    for c in (disp, acc):
        stamps = [stamp_ns(b.header.stamp) for b in c.msgs]
        assert all(b > a for a, b in zip(stamps, stamps[1:])), "stamps not strictly increasing"
        assert all((b - a) % BLOCK_NS == 0 for a, b in zip(stamps, stamps[1:]))
    if same_instants:
        # Both streams cover the same instants.
        common = {stamp_ns(b.header.stamp) for b in disp.msgs} & {stamp_ns(b.header.stamp) for b in acc.msgs}
        assert common


def test_blocks_on_sim_time_are_exact_and_contiguous(ros):
    # Twice real time: 100 blocks a second a topic, which an rclpy
    # subscriber keeps up with. Running free, the node publishes faster
    # than a Python subscriber takes, and a run of 50 contiguous blocks is
    # luck (one CI run on a slow day: the longest of 5 626 received, 44).
    ros.start_rig("-p", "real_time_factor:=2.0")
    disp = blocks(ros, "displacement")
    acc = blocks(ros, "acceleration")
    run_d = wait_contiguous(ros, disp, 50)
    run_a = wait_contiguous(ros, acc, 50)
    for b in run_d:
        _check_layout(b, DISPLACEMENT_CHANNELS, "m", "displacement_probes")
    for b in run_a:
        _check_layout(b, ACCELERATION_CHANNELS, "m/s^2", "housing_accelerometers")
    _check_sim_stamps(disp, acc)


def test_blocks_running_free_are_on_sim_time(ros):
    # As fast as it goes: the subscriber gets what it can take (each stream
    # its own share, so no common instant is promised), every stamp still
    # exact simulated time.
    ros.start_rig("-p", "real_time_factor:=0.0")
    disp = blocks(ros, "displacement")
    acc = blocks(ros, "acceleration")
    assert ros.spin_until(lambda: len(disp.msgs) >= 100 and len(acc.msgs) >= 100, timeout=120.0), (
        f"{len(disp.msgs)} displacement and {len(acc.msgs)} acceleration blocks in 120 s")
    _check_sim_stamps(disp, acc, same_instants=False)


def test_blocks_on_the_wall_clock(ros):
    t0 = now_ns()
    ros.start_rig()  # real_time_factor 1: stamps = wall time at start + sim time
    disp = blocks(ros, "displacement")
    run = wait_contiguous(ros, disp, 25)
    first = stamp_ns(run[0].header.stamp)
    # The stamps are wall-clock times (this test started at t0) ...
    assert t0 - 5e9 < first < now_ns() + 5e9
    # ... and follow each other by exactly 20 ms.
    assert all(stamp_ns(b.header.stamp) - first == k * BLOCK_NS for k, b in enumerate(run))
    for b in run:
        _check_layout(b, DISPLACEMENT_CHANNELS, "m", "displacement_probes")


def test_another_rate_and_block_size(ros):
    # 51.2 kHz steps / 5 = 10.24 kHz; 256 samples = 25 ms.
    ros.start_rig("-p", "acquisition.sample_rate_hz:=10240.0", "-p", "acquisition.block_size:=256",
                  "-p", "real_time_factor:=5.0")
    acc = blocks(ros, "acceleration")
    run = wait_contiguous(ros, acc, 20)
    for b in run:
        assert b.sample_rate_hz == 10240.0
        assert b.samples_per_channel == 256
        assert len(b.data) == len(ACCELERATION_CHANNELS) * 256
        assert stamp_ns(b.header.stamp) % 25_000_000 == 0
    assert len(contiguous_runs(run)) == 1
