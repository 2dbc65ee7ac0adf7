"""Process-level tests: publisher + session_recorder over DDS; SIGINT, split, SIGKILL + recovery."""

import hashlib
import json
import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import time

import pytest
from rosbags.highlevel import AnyReader

from rehab_session.analysis.outside_readers import read_everywhere
from rehab_session.core.bag_reader import BagReader
from rehab_session.core.recovery import recover_bag

PKG = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent


def ros_env():
    env = dict(os.environ, AMENT_PREFIX_PATH=os.environ.get('AMENT_PREFIX_PATH', sys.prefix),
               RMW_IMPLEMENTATION='rmw_fastrtps_cpp', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=str(random.randint(100, 200)),
               PYTHONPATH=os.pathsep.join([str(PKG), os.environ.get('PYTHONPATH', '')]))
    return env


def run_session(tmp_path, n, extra=(), stop_signal=signal.SIGINT):
    """Start recorder, run the fixture publisher to completion, stop the recorder; return (bag, sent)."""
    env, bag, tag = ros_env(), tmp_path / 'bag', f'run{random.randint(0, 10**6)}'
    rec = subprocess.Popen([sys.executable, '-m', 'rehab_session.nodes.session_recorder', '--ros-args',
                            '-p', f'output_dir:={bag}', '-p', 'scenario_name:=graph_test',
                            '-p', 'session_metadata:=\'{"subject": "S01", "params": {"/ctrl": {"kp": 2.0}}}\'',
                            '-p', 'exclude_regex:=^/(rosout|parameter_events|diagnostics)$', *extra],
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        pub = subprocess.run([sys.executable, str(HERE / 'recorder_fixture_pub.py'), str(n), '1000', tag],
                             env=env, capture_output=True, text=True, timeout=60)
        assert pub.returncode == 0, pub.stderr
        sent = json.loads(pub.stdout.strip().splitlines()[-1])
        assert sent['ok']
        time.sleep(1.5)  # > one checkpoint period
        rec.send_signal(stop_signal)
        out, _ = rec.communicate(timeout=20)
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait()
    return bag, sent, rec.returncode, out


def check_rosbags(bag):
    counts, digest = {}, hashlib.sha256()
    everywhere = read_everywhere(bag)
    with AnyReader([bag]) as r:
        for c, _, raw in r.messages():
            r.deserialize(raw, c.msgtype)
            counts[c.topic] = counts.get(c.topic, 0) + 1
            if c.topic == '/joint_states':
                digest.update(raw)
    assert everywhere == counts
    return counts, digest.hexdigest()


def test_record_sigint_split_and_read_back(tmp_path):
    bag, sent, rc, out = run_session(tmp_path, 3000, ['-p', 'split_max_bytes:=60000',
                                                      '-p', 'chunk_size_bytes:=16384'])
    assert rc == 0, out
    counts, sha = check_rosbags(bag)
    n_files = len(list(bag.glob('bag_*.mcap')))
    assert n_files >= 3
    assert counts['/joint_states'] == 3000 and sha == sent['joint_sha256']   # reliable: no loss, same bytes
    assert counts['/late'] == sent['late'] == 50
    assert 0 < counts['/best_effort'] <= sent['best_effort']
    assert counts['/latched'] == n_files        # received once, repeated at the start of every file
    rd = BagReader(bag)
    assert rd.session_metadata()['rehab_session']['subject'] == 'S01'
    assert json.loads(rd.session_metadata()['params']['/ctrl']) == {'kp': 2.0}
    js = [m for m in rd.messages(['/joint_states'])]
    assert len(js) == 3000 and js[1234].message.velocity[0] == 1234.0
    assert all(a.log_time_ns <= b.log_time_ns for a, b in zip(js, js[1:]))


def test_sigkill_then_recover(tmp_path):
    bag, sent, rc, _ = run_session(tmp_path, 2000, ['-p', 'chunk_size_bytes:=16384'], signal.SIGKILL)
    assert rc == -signal.SIGKILL
    assert (bag / 'metadata.yaml').is_file()  # periodic checkpoint wrote it
    with pytest.raises(Exception):
        BagReader(bag)
    recover_bag(bag, tmp_path / 'rec')
    counts, sha = check_rosbags(tmp_path / 'rec')
    # publisher finished 1.5 s before the kill, and checkpoints run every 1 s: nothing is lost
    assert counts['/joint_states'] == 2000 and sha == sent['joint_sha256']
    assert counts['/late'] == 50
