"""Re-drive the real knee_assistance controller (three inputs per tick) from a recorded knee_assist session.

bag_replay sends each tick group (/joint_states, /oscillator/state, /knee/interaction_force of one
stamp) and waits for the /knee/command answering it: no timeouts, one command per tick, the same
bytes in two re-drive runs and the same bytes the controller published in the original session.
"""
import os
from pathlib import Path
import subprocess

import pytest

from rehab_common.testing.ros_graph import NodeProcesses, Probe, isolated_domain
from rehab_scenarios.scenarios import SCENARIOS
from rehab_session.core.bag_reader import BagReader
from rehab_session.core.replay import header_stamp_ns

ROOT = Path(__file__).resolve().parents[3]
INPUTS = ['/joint_states', '/oscillator/state', '/knee/interaction_force']
DURATION_S = 2.0


@pytest.fixture(scope='module')
def session(tmp_path_factory):
    """A 2 s lockstep knee_assist session recorded by scripts/scenario; returns its bag folder."""
    out = tmp_path_factory.mktemp('knee_assist') / 'run'
    args = [str(ROOT / 'scripts' / 'scenario'), 'knee_assist', '--duration', str(DURATION_S), '--out', str(out),
            '--set', 'knee_sim:command_timeout_s=10']  # no deadline miss: every command answers its own state
    res = subprocess.run(args, capture_output=True, text=True, timeout=300,
                         env=dict(os.environ, ROS_DOMAIN_ID=isolated_domain()))
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    return out / 'bag'


def _resume(probe):
    from std_srvs.srv import Trigger
    cli = probe.node.create_client(Trigger, '/bag_replay/resume')
    try:
        assert cli.wait_for_service(timeout_sec=15.0), 'resume missing'
        fut = cli.call_async(Trigger.Request())
        assert probe.spin_until(fut.done, 10.0) and fut.result().success
    finally:
        probe.node.destroy_client(cli)


def redrive(bag: Path, log_dir: Path):
    """knee_assistance (the scenario's parameters) + bag_replay re-drive; returns (commands CDR, diagnostics)."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from rehab_msgs.msg import ActuatorCommand
    log_dir.mkdir(parents=True)
    domain = isolated_domain()
    procs, probe = NodeProcesses(domain, log_dir), Probe(domain, 'redrive_ctl_probe')
    got = []
    params = next(n.parameters for n in SCENARIOS['knee_assist'].nodes if n.executable == 'knee_assistance')
    try:
        probe.node.create_subscription(ActuatorCommand, '/knee/command', got.append,
                                       QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE), raw=True)
        procs.start('rehab_control', 'knee_assistance', dict(params))
        procs.start('rehab_session', 'bag_replay', {
            'bag': str(bag), 'topics': str(INPUTS), 'redrive_output': '/knee/command',
            'start_paused': True, 'redrive_timeout_s': 5.0})
        n = probe.node
        assert probe.spin_until(lambda: n.count_subscribers('/knee/command') >= 2
                                and all(n.count_publishers(t) >= 1 and n.count_subscribers(t) >= 1 for t in INPUTS),
                                30.0), 'graph not ready'
        probe.spin_until(lambda: False, 0.5)
        _resume(probe)
        assert probe.spin_until(lambda: probe.diagnostics.get('/bag_replay', {}).get('finished') == 'true', 120.0)
        probe.spin_until(lambda: False, 1.0)
        return got, dict(probe.diagnostics['/bag_replay'])
    finally:
        probe.close()
        procs.stop()


def test_redrive_controller_matches_original(session, tmp_path):
    recorded = sorted((header_stamp_ns(m.data), m.data) for m in BagReader(session).messages(['/knee/command'],
                                                                                            decode=False))
    inputs = [header_stamp_ns(m.data) for m in BagReader(session).messages(INPUTS, decode=False)]
    ticks = sorted(set(inputs))   # (a lockstep start-up re-send is in the bag twice: same group)
    assert len(ticks) >= DURATION_S * 1000
    a, diag_a = redrive(session, tmp_path / 'a')
    b, diag_b = redrive(session, tmp_path / 'b')
    for diag in (diag_a, diag_b):
        assert diag.get('redrive_timeouts', '0') == '0' and diag['late_inputs'] == '0', diag
        assert diag['redrive_ticks'] == str(len(ticks)) and diag['published'] == str(len(inputs)), diag
    assert [header_stamp_ns(d) for d in a] == ticks        # one command per tick, in order
    assert a == b                                          # byte-identical run to run
    assert a == [d for _, d in recorded]                   # and to the original session's commands
