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
    assert js['log_time_gaps'] == 1 and js['header_stamp_gaps'] == 1
    assert js['largest_log_gaps'][0] == {'start_s': pytest.approx(1.499), 'length_s': pytest.approx(0.021)}
    assert js['largest_stamp_gaps'] == js['largest_log_gaps']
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
    (tmp_path / 'notes.txt').write_text('hello')
    r = _cli(tmp_path / 'notes.txt', '--out', tmp_path / 'o')
    assert r.returncode == 1 and r.stderr.count('\n') == 1, r.stderr
    assert 'is a file, not a bag folder (give the folder that holds metadata' in r.stderr
    r = _cli(bag / 'bag_0.mcap', '--out', tmp_path / 'single', '--quiet', '--no-plots')  # one .mcap: a bag of one file
    assert r.returncode == 0, r.stderr
    whole = json.loads((tmp_path / 'single' / 'summary.json').read_text())
    assert whole['message_count'] > 0 and whole['topics']


def test_doctor_clean_and_detects_corruption(bag, tmp_path):
    assert doctor(bag / 'bag_0.mcap') == []
    raw = bytearray((bag / 'bag_0.mcap').read_bytes())
    raw[len(raw) // 3] ^= 0xFF                      # inside a compressed chunk
    (tmp_path / 'bad.mcap').write_bytes(bytes(raw))
    assert doctor(tmp_path / 'bad.mcap') != []


def _joint_bag(path, stamps_ms, logs_ms, pub_ns=None, commands=None, diag=None):
    """/joint_states with the given header stamps and log times (ms); optional /knee/command rows
    (stamp_ms, publish_ns) and one /knee_sim diagnostics status with the values ``diag``."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    from session_synth import _stamp

    from rehab_msgs.msg import ActuatorCommand
    from rehab_session.core.msgdefs import build_definition
    w = BagWriter(path, BagWriterConfig(chunk_size_bytes=16 * 1024))
    tid = w.add_topic(TopicSpec('/joint_states', TYPES['/joint_states'], build_definition(TYPES['/joint_states'])))
    for i, (s, t) in enumerate(zip(stamps_ms, logs_ms)):
        msg = _stamp(JointState(name=['knee'], position=[0.001 * s], velocity=[0.0], effort=[0.0]), s * 10**6)
        w.write(tid, serialize_message(msg), t * 10**6, None if pub_ns is None else pub_ns[i])
    if commands:
        ty = 'rehab_msgs/msg/ActuatorCommand'
        cid = w.add_topic(TopicSpec('/knee/command', ty, build_definition(ty)))
        for s, p in commands:
            msg = _stamp(ActuatorCommand(name=['knee'], mode=[1], value=[0.0]), s * 10**6)
            w.write(cid, serialize_message(msg), s * 10**6 + 1, p)
    if diag:
        did = w.add_topic(TopicSpec('/diagnostics', TYPES['/diagnostics'], build_definition(TYPES['/diagnostics'])))
        st = DiagnosticStatus(name='/knee_sim', values=[KeyValue(key=k, value=v) for k, v in diag.items()])
        w.write(did, serialize_message(DiagnosticArray(status=[st])), logs_ms[-1] * 10**6)
    w.close()
    return path


def _summary(bag, tmp_path):
    assert main([str(bag), '--out', str(tmp_path / 'o'), '--no-plots', '--quiet']) == 0
    return json.loads((tmp_path / 'o' / 'summary.json').read_text())


def test_receive_jitter_is_not_a_stamp_gap(tmp_path):
    stamps = list(range(1000))
    logs = [508 if 500 <= s < 508 else s for s in stamps]     # eight messages received 1-8 ms late, together
    js = _summary(_joint_bag(tmp_path / 'b', stamps, logs), tmp_path)['topics']['/joint_states']
    assert js['log_time_gaps'] == 1 and js['max_log_gap_s'] == pytest.approx(0.009)
    assert js['header_stamp_gaps'] == 0 and js['max_stamp_gap_s'] == pytest.approx(0.001)
    assert js['repeated_stamps'] == 0 and js['median_stamp_interval_s'] == pytest.approx(0.001)


def test_missing_stamps_are_one_stamp_gap(tmp_path):
    stamps = [s for s in range(1000) if not 500 <= s < 505]   # five samples never produced
    s = _summary(_joint_bag(tmp_path / 'b', stamps, stamps), tmp_path)
    js = s['topics']['/joint_states']
    assert js['header_stamp_gaps'] == 1 and js['count'] == 995
    assert js['largest_stamp_gaps'] == [{'start_s': pytest.approx(0.499), 'length_s': pytest.approx(0.006)}]
    assert set(s['gap_definitions']) == {'log_time_gaps', 'header_stamp_gaps'}


def test_command_latency_from_publish_times(tmp_path):
    stamps = list(range(1, 1001))
    wall0 = 1_700_000_000 * 10**9
    pub = [wall0 + s * 4_000_000 for s in stamps]             # state published at wall0 + 4 ms per tick
    lat_ms = [3.0 if s % 100 == 0 else 1.5 for s in stamps]   # 1 % of the answers take 3 ms
    cmds = [(s, p + int(m * 1e6)) for s, p, m in zip(stamps, pub, lat_ms)]
    cmds.append((500, cmds[499][1] + 10**9))                  # a second command for one stamp: ignored
    s = _summary(_joint_bag(tmp_path / 'b', stamps, stamps, pub, cmds), tmp_path)
    m = s['knee_assist_metrics']
    assert m['command_publish_latency_median_ms'] == pytest.approx(1.5)
    assert m['command_publish_latency_p99_ms'] == pytest.approx(np.percentile(lat_ms, 99))
    assert m['command_latency_median_ms'] is None                 # no /knee_sim diagnostics in this bag
    assert any('command_publish_latency' in k for k in s['knee_assist_metric_sources'])
    # without source timestamps (publish time = log time) the bag cannot tell
    s = _summary(_joint_bag(tmp_path / 'c', stamps, stamps, None, [(c, None) for c in stamps]), tmp_path)
    assert s['knee_assist_metrics']['command_publish_latency_median_ms'] is None


def test_sim_latency_taken_from_diagnostics(tmp_path):
    diag = {'latency_median_ms': '1.25', 'latency_p99_ms': '2.5', 'deadline_misses': '0'}
    m = _summary(_joint_bag(tmp_path / 'b', range(100), range(100), diag=diag), tmp_path)['knee_assist_metrics']
    assert m['command_latency_median_ms'] == pytest.approx(1.25) and m['command_latency_p99_ms'] == pytest.approx(2.5)


def test_progress_plain_lines_when_not_a_terminal(bag, tmp_path):
    r = subprocess.run([sys.executable, '-m', 'rehab_session.cli.analyze', str(bag), '--out', str(tmp_path / 'o'),
                        '--csv', '/joint_states'], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert '\r' not in r.stderr
    lines = r.stderr.splitlines()
    assert [ln.split(':')[0] for ln in lines] == ['reading', 'plots', 'csv'], r.stderr


def test_progress_bar_on_a_terminal():
    import io

    from rehab_session.analysis.progress import PhaseProgress
    out = io.StringIO()
    show = PhaseProgress(out, tty=True).phase('reading')
    for done in range(0, 100_001, 10):                     # 10^4 updates: redrawn at most once per 0.1 %
        show(done, 100_000)
    show(100_000, 100_000)
    assert out.getvalue().count('\r') <= 1001 and out.getvalue().endswith(' s\n')
    assert '100.0 %' in out.getvalue() and out.getvalue().count('\n') == 1
