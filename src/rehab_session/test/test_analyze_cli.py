"""scripts/analyze on synthetic knee bags: summary, gaps, metrics, plots, CSV, fast path == full decode, bad input."""
import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from session_synth import TYPES, write_knee_bag  # noqa: E402

from rehab_session.analysis.columns import ColumnReader  # noqa: E402
from rehab_session.analysis.doctor import doctor  # noqa: E402
from rehab_session.cli.analyze import main  # noqa: E402
from rehab_session.core.bag_reader import BagReader  # noqa: E402
from rehab_session.core.bag_writer import BagWriter, BagWriterConfig, TopicSpec  # noqa: E402

N = 3000


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    return write_knee_bag(tmp_path_factory.mktemp('an') / 'bag', N, gap_at=1500, chunk=64 * 1024)


def test_summary_plots_csv(bag, tmp_path, capsys):
    assert main([str(bag), '--out', str(tmp_path / 'o'), '--csv', '/joint_states', '--quiet']) == 0
    s = json.loads((tmp_path / 'o' / 'summary.json').read_text())
    js = s['topics']['/joint_states']
    assert js['count'] == N - 20 and js['rate_hz'] == pytest.approx((N - 21) / ((N - 1) * 1e-3))
    assert js['gaps'] == 1
    assert js['largest_gaps'][0] == {'start_s': pytest.approx(1.499), 'length_s': pytest.approx(0.021)}
    assert s['topics']['/diagnostics']['count'] == 3 and s['duration_s'] == pytest.approx((N - 1) * 1e-3)
    m = s['knee_assist_metrics']
    assert m['oscillator_final_frequency_rad_s'] == pytest.approx(0.6 * 2 * np.pi, rel=0.1)
    assert m['deadline_misses'] == 2 and m['real_time_factor'] == 1.0
    assert m['human_torque_rms_nm'] == pytest.approx(np.sqrt(0.5), rel=0.1)
    assert s['session']['scenario_name'] == 'synthetic' and s['notes'] == []
    for p in s['plots']:
        assert Path(p).stat().st_size > 10_000
    rows = np.genfromtxt(tmp_path / 'o' / 'csv' / 'joint_states.csv', delimiter=',', names=True)
    assert rows.dtype.names == ('log_time_s', 'stamp_s', 'positionknee', 'velocityknee', 'effortknee',
                                'phase_rad', 'gait_cycle')  # genfromtxt strips the '.'
    assert len(rows) == N - 20 and rows['gait_cycle'][-1] == 1     # 3 s at 0.6 Hz: one phase wrap


def test_fast_path_equals_full_decode(bag):
    cols = ColumnReader(bag).read({t: None for t in TYPES if t != '/diagnostics'})
    for topic in cols:
        ref = [m for m in BagReader(bag).messages([topic])]
        tc = cols[topic]
        assert tc.slow_messages == 0 and len(tc.log_time_ns) == len(ref)
        assert list(tc.log_time_ns) == [m.log_time_ns for m in ref]
        from rehab_session.analysis.columns import _resolve
        for path, col in tc.columns.items():
            assert list(col) == [float(_resolve(m.message, path)) for m in ref], (topic, path)


def test_variable_layout_uses_slow_path(tmp_path):
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from rehab_session.core.msgdefs import build_definition
    w = BagWriter(tmp_path / 'b', BagWriterConfig())
    tid = w.add_topic(TopicSpec('/joint_states', TYPES['/joint_states'], build_definition(TYPES['/joint_states'])))
    for i in range(10):
        names = ['knee'] if i % 3 else ['knee', 'hip']
        w.write(tid, serialize_message(JointState(name=names, position=[float(i)] * len(names))), i)
    w.close()
    tc = ColumnReader(tmp_path / 'b').read({'/joint_states': ['position[0]', 'position[1]']})['/joint_states']
    assert list(tc.columns['position[0]']) == [float(i) for i in range(10)]
    assert np.isnan(tc.columns['position[1]'][1]) and tc.columns['position[1]'][3] == 3.0
    assert tc.slow_messages > 0


def test_unknown_type_is_noted(tmp_path):
    w = BagWriter(tmp_path / 'b', BagWriterConfig())
    tid = w.add_topic(TopicSpec('/mystery', 'foo_msgs/msg/Bar', 'wstring x\n'))
    w.write(tid, b'\x00\x01\x00\x00\x01\x00\x00\x00\x00', 5)
    w.close()
    assert main([str(tmp_path / 'b'), '--out', str(tmp_path / 'o'), '--quiet']) == 0
    s = json.loads((tmp_path / 'o' / 'summary.json').read_text())
    assert s['topics']['/mystery']['count'] == 1
    assert any('/mystery' in n and 'skipped' in n for n in s['notes'])


def _cli(*args):
    return subprocess.run([sys.executable, '-m', 'rehab_session.cli.analyze', *map(str, args), '--quiet'],
                          capture_output=True, text=True, timeout=60)


def test_bad_input_one_line_nonzero(bag, tmp_path):
    (tmp_path / 'empty').mkdir()
    (tmp_path / 'foreign').mkdir()
    (tmp_path / 'foreign' / 'x_0.mcap').write_bytes(b'hello world, not a bag')
    (tmp_path / 'trunc').mkdir()
    raw = (bag / 'bag_0.mcap').read_bytes()
    (tmp_path / 'trunc' / 'bag_0.mcap').write_bytes(raw[: len(raw) // 2])
    for folder in (tmp_path / 'missing', tmp_path / 'empty', tmp_path / 'foreign', tmp_path / 'trunc'):
        r = _cli(folder, '--out', tmp_path / 'o')
        assert r.returncode == 1, r
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith('analyze: ') and 'Traceback' not in r.stderr, r.stderr


def test_doctor_clean_and_detects_corruption(bag, tmp_path):
    assert doctor(bag / 'bag_0.mcap') == []
    raw = bytearray((bag / 'bag_0.mcap').read_bytes())
    raw[len(raw) // 3] ^= 0xFF                      # inside a compressed chunk
    (tmp_path / 'bad.mcap').write_bytes(bytes(raw))
    assert doctor(tmp_path / 'bad.mcap') != []
