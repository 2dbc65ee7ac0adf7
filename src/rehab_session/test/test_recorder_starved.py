"""Graph test: reliable topics lose nothing while the recorder process is starved (SIGSTOP 1.5 s).

Load: 3 reliable topics x 1 kHz for 3 s (recorder_load_pub.py). In the middle the recorder is
stopped with SIGSTOP for 1.5 s (harder than a CPU burner: its DDS threads stop too), so each
topic queues ~1500 messages: more than the old keep-last depth of 1000, less than 5000.
"""

import json
import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import time

from rehab_session.analysis.outside_readers import read_everywhere
from rehab_session.core.bag_reader import BagReader

PKG = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent


def test_reliable_topics_lossless_when_recorder_starved(tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.randint(100, 230)), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONPATH=os.pathsep.join([str(PKG), os.environ.get('PYTHONPATH', '')]))
    bag, tag = tmp_path / 'bag', f's{random.randint(0, 10**6)}'
    rec = subprocess.Popen([sys.executable, '-m', 'rehab_session.nodes.session_recorder', '--ros-args',
                            '-p', f'output_dir:={bag}', '-p', 'topic_regex:=^/load_', '-p', 'use_sim_time:=false',
                            '-p', 'record_node_parameters:=false'],
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    pub = subprocess.Popen([sys.executable, str(HERE / 'recorder_load_pub.py'), '3', '1000', '3', tag],
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert json.loads(pub.stdout.readline())['event'] == 'started'
        time.sleep(0.7)
        rec.send_signal(signal.SIGSTOP)
        time.sleep(1.5)
        rec.send_signal(signal.SIGCONT)
        out, err = pub.communicate(timeout=60)
        done = json.loads(out.strip().splitlines()[-1])
        assert done['acked'], err
        time.sleep(0.5)
        rec.send_signal(signal.SIGINT)
        log, _ = rec.communicate(timeout=30)
        assert rec.returncode == 0, log
    finally:
        for p in (pub, rec):
            if p.poll() is None:
                p.send_signal(signal.SIGCONT)
                p.kill()
                p.wait()
    counts = {}
    for m in BagReader(bag).messages(decode=False):
        counts[m.topic] = counts.get(m.topic, 0) + 1
    assert counts == {f'/load_{k}': done['per_topic'] for k in range(3)}, (counts, done, log)
    assert read_everywhere(bag, ordered=False) == counts  # repaired samples are taken late: log times out of order
    js = [m.message for m in BagReader(bag).messages(['/load_1'])]
    # log time = receive time: retransmitted samples arrive after newer ones, so compare as a set
    assert sorted(m.position[0] for m in js) == [float(i) for i in range(done['per_topic'])]
    assert js[0].name == [f'j_{tag}']
