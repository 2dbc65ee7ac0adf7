"""Re-drive the real adaptive_oscillator with a recorded /joint_states stream (lockstep), record its output.

Two runs with the same parameters give byte-identical /oscillator/state streams; a different epsilon
gives a different one. Also: plain timed replay with /clock, pause/resume, offset/duration window.
"""
from pathlib import Path
import sys
import time

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from session_synth import write_knee_bag  # noqa: E402

from rehab_common.testing.ros_graph import NodeProcesses, Probe, isolated_domain  # noqa: E402
from rehab_session.core.bag_reader import BagReader  # noqa: E402

N = 1500  # 1.5 s at 1 kHz


@pytest.fixture(scope='module')
def source_bag(tmp_path_factory):
    return write_knee_bag(tmp_path_factory.mktemp('src') / 'bag', N, topics={'/joint_states'})


def _call(probe, name):
    from std_srvs.srv import Trigger
    cli = probe.node.create_client(Trigger, name)
    try:
        assert cli.wait_for_service(timeout_sec=15.0), f'{name} missing'
        fut = cli.call_async(Trigger.Request())
        assert probe.spin_until(fut.done, 10.0), f'{name} did not answer'
        return fut.result()
    finally:
        probe.node.destroy_client(cli)


def redrive(source_bag, out_dir: Path, epsilon: float):
    """Oscillator + recorder + bag_replay in re-drive mode; returns the recorded output CDR list."""
    out_dir.mkdir(parents=True)
    domain = isolated_domain()
    procs, probe = NodeProcesses(domain, out_dir), Probe(domain, 'redrive_probe')
    bag = out_dir / 'bag'
    try:
        procs.start('rehab_estimation', 'adaptive_oscillator', {'epsilon': epsilon, 'initial_frequency_rad_s': 2.5})
        rec = procs.start('rehab_session', 'session_recorder', {
            'output_dir': str(bag), 'topics': "['/oscillator/state']", 'use_sim_time': False})
        procs.start('rehab_session', 'bag_replay', {
            'bag': str(source_bag), 'topics': "['/joint_states']", 'redrive_output': '/oscillator/state',
            'start_paused': True, 'redrive_timeout_s': 5.0})
        n = probe.node
        assert probe.spin_until(lambda: n.count_subscribers('/oscillator/state') >= 2
                                and n.count_subscribers('/joint_states') >= 1
                                and n.count_publishers('/joint_states') >= 1, 30.0), 'graph not ready'
        probe.spin_until(lambda: False, 1.0)  # recorder discovery period
        assert _call(probe, '/bag_replay/resume').success
        assert probe.spin_until(lambda: probe.diagnostics.get('/bag_replay', {}).get('finished') == 'true', 90.0)
        d = probe.diagnostics['/bag_replay']
        assert d['published'] == str(N) and d.get('redrive_timeouts', '0') == '0', d
        probe.spin_until(lambda: False, 1.5)
        rec.send_signal(2)
        rec.wait(timeout=20)
    finally:
        probe.close()
        procs.stop()
    return [m.data for m in BagReader(bag).messages(['/oscillator/state'], decode=False)]


def test_redrive_is_deterministic_and_sensitive(source_bag, tmp_path):
    a = redrive(source_bag, tmp_path / 'a', 4.0)
    b = redrive(source_bag, tmp_path / 'b', 4.0)
    c = redrive(source_bag, tmp_path / 'c', 12.0)
    assert len(a) == len(b) == len(c) == N
    assert a == b                      # identical run to run, byte for byte
    assert a != c and sum(x != y for x, y in zip(a, c)) > N // 2   # the algorithm change shows


def test_timed_replay_clock_pause_window(source_bag, tmp_path):
    domain = isolated_domain()
    procs, probe = NodeProcesses(domain, tmp_path), Probe(domain, 'replay_probe')
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    deep = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)  # the probe must not lose any
    got, clock = [], []
    try:
        probe.node.create_subscription(JointState, '/joint_states', lambda m: got.append(
            (m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, time.monotonic())), deep)
        probe.node.create_subscription(Clock, '/clock', lambda m: clock.append(
            m.clock.sec * 10**9 + m.clock.nanosec), deep)
        procs.start('rehab_session', 'bag_replay', {
            'bag': str(source_bag), 'rate': 2.0, 'publish_clock': True, 'start_offset_s': 0.2,
            'duration_s': 1.0, 'start_paused': True})
        assert probe.spin_until(lambda: probe.node.count_publishers('/joint_states') >= 1, 20.0)
        probe.spin_until(lambda: False, 0.5)
        assert not got                                         # paused: nothing yet
        assert _call(probe, '/bag_replay/resume').success
        assert probe.spin_until(lambda: len(got) >= 1000, 20.0)
        probe.spin_until(lambda: False, 0.3)
    finally:
        probe.close()
        procs.stop()
    stamps = [s for s, _ in got]
    assert stamps == list(range(200_000_000, 1_200_000_000, 1_000_000))   # window [0.2, 1.2) s
    wall = got[-1][1] - got[0][1]
    assert 0.4 < wall < 5.0, wall   # paced: 1 s of bag time at rate 2 takes >= 0.5 s (the probe's own
    # Python callbacks, ~0.5 ms each for 2000 messages, stretch the receive side; exact pacing: test_replay_core)
    assert clock and clock[0] == 200_000_000 and len(clock) >= 990
