"""End to end through `scripts/scenario knee_assist`: separate node processes over DDS, lockstep.

Issue 2 §6: assist (K = 0.5) lowers the wearer's RMS torque by >= 25 % against off; transparent
at least halves the RMS interaction force against off; a lockstep run repeated gives the same
metrics (all but the wall-clock ones).
"""
import json
import os
from pathlib import Path
import subprocess

import pytest

from rehab_common.testing.ros_graph import isolated_domain
from rehab_session.analysis.outside_readers import read_everywhere
from rehab_session.core.bag_reader import BagReader

ROOT = Path(__file__).resolve().parents[3]
DURATION_S = 20.0
WALL_CLOCK_KEYS = {'real_time_factor', 'command_latency_median_ms', 'command_latency_p99_ms'}


def run_scenario(out: Path, *sets: str) -> dict:
    args = [str(ROOT / 'scripts' / 'scenario'), 'knee_assist', '--duration', str(DURATION_S), '--out', str(out),
            # generous lockstep wait: a deadline miss would hold a command and break reproducibility
            '--set', 'knee_sim:command_timeout_s=10']
    for item in sets:
        args += ['--set', item]
    env = dict(os.environ, ROS_DOMAIN_ID=isolated_domain())
    result = subprocess.run(args, capture_output=True, text=True, timeout=900, env=env)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    return json.loads((out / 'metrics.json').read_text())


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp('knee_assist')
    return {
        'off': run_scenario(base / 'off', 'knee_assistance:mode=off'),
        'transparent': run_scenario(base / 'transparent', 'knee_assistance:mode=transparent'),
        'assist': run_scenario(base / 'assist', 'knee_assistance:mode=assist', 'knee_assistance:assist_gain=0.5'),
        'assist_again': run_scenario(base / 'assist_again', 'knee_assistance:mode=assist',
                                     'knee_assistance:assist_gain=0.5'),
        'base': base,
    }


def test_assist_lowers_the_wearers_torque_by_a_quarter(runs):
    off, assist = runs['off']['human_torque_rms_nm'], runs['assist']['human_torque_rms_nm']
    assert assist <= 0.75 * off, f'off {off:.3f} N·m, assist {assist:.3f} N·m'


def test_transparent_at_least_halves_the_interaction_force(runs):
    off, transparent = runs['off']['interaction_force_rms_n'], runs['transparent']['interaction_force_rms_n']
    assert transparent <= 0.5 * off, f'off {off:.3f} N, transparent {transparent:.3f} N'


def test_the_oscillator_learns_the_movement(runs):
    m = runs['assist']
    assert m['oscillator_final_frequency_rad_s'] == pytest.approx(2 * 3.141592653589793 * 0.6, rel=0.05)
    assert m['oscillator_convergence_time_s'] is not None and m['oscillator_convergence_time_s'] < 15.0
    assert m['angle_estimate_rms_error_rad'] < 0.05
    assert m['deadline_misses'] == 0


def test_a_lockstep_run_repeats_exactly(runs):
    first = {k: v for k, v in runs['assist'].items() if k not in WALL_CLOCK_KEYS}
    second = {k: v for k, v in runs['assist_again'].items() if k not in WALL_CLOCK_KEYS}
    assert first == second


def chain_by_stamp(bag: Path) -> dict:
    """{(topic, stamp ns): set of serialized messages} of the lockstep chain's topics."""
    out: dict = {}
    topics = ('/joint_states', '/knee/interaction_force', '/oscillator/state', '/knee/command',
              '/knee_assistance/terms', '/sim/knee/ground_truth')
    for item in BagReader(bag).messages(topics):
        stamp = item.message.header.stamp
        out.setdefault((item.topic, stamp.sec * 10**9 + stamp.nanosec), set()).add(bytes(item.data))
    return out


def test_a_lockstep_run_repeats_bit_for_bit_and_resends_are_identical(runs):
    # metrics compare the recorded window; this compares the simulation itself: every message of
    # a stamp recorded in both runs is the same bytes, and a re-sent one equals the first
    first, second = (chain_by_stamp(runs['base'] / name / 'bag') for name in ('assist', 'assist_again'))
    common = first.keys() & second.keys()
    assert len(common) >= 6 * int(DURATION_S * 1000) - 12
    assert all(len(v) == 1 for v in list(first.values()) + list(second.values()))
    assert all(first[k] == second[k] for k in common)


def test_the_bag_is_readable_by_rosbags_and_holds_every_tick(runs):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    bag = runs['base'] / 'assist' / 'bag'
    counts = {}
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for connection, _t, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    ticks = int(DURATION_S * 1000)
    assert counts['/joint_states'] >= ticks and counts['/knee/command'] >= ticks
    assert counts['/oscillator/state'] >= ticks
    assert set(BagReader(bag).topics()) >= {'/clock', '/diagnostics', '/sim/knee/ground_truth',
                                            '/knee_assistance/terms', '/knee/interaction_force'}
    assert (runs['base'] / 'assist' / 'plots' / 'knee_assist.png').stat().st_size > 10_000
    assert read_everywhere(bag) == counts  # + mcap-ros2-support, Go mcap_check, doctor
