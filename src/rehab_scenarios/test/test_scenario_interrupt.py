"""Ctrl-C on `scripts/scenario` stops every node and still leaves a readable bag; bad --set is refused."""
import os
from pathlib import Path
import signal
import subprocess
import time

from rehab_common.testing.ros_graph import isolated_domain
from rehab_session.analysis.outside_readers import read_everywhere

ROOT = Path(__file__).resolve().parents[3]


def test_interrupted_run_leaves_a_readable_bag(tmp_path):
    out = tmp_path / 'run'
    proc = subprocess.Popen([str(ROOT / 'scripts' / 'scenario'), 'knee_assist', '--duration', '600', '--out', str(out)],
                            env=dict(os.environ, ROS_DOMAIN_ID=isolated_domain()),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list((out / 'bag').glob('*.mcap')):
        time.sleep(0.5)
    time.sleep(8.0)  # record a few simulated seconds
    proc.send_signal(signal.SIGINT)
    output, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130, output
    assert sum(read_everywhere(out / 'bag').values()) > 100  # every outside reader reads all of it
    left = subprocess.run(['pgrep', '-f', str(out)], capture_output=True, text=True).stdout.split()
    assert left == [], f'processes still running: {left}'


def test_a_bad_override_is_refused_before_anything_starts(tmp_path):
    result = subprocess.run([str(ROOT / 'scripts' / 'scenario'), 'knee_assist',
                             '--set', 'knee_assistance:assist_gain=2', '--out', str(tmp_path / 'x')],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert 'assist_gain' in result.stderr and 'Traceback' not in result.stderr
    assert not (tmp_path / 'x').exists()
