"""Crash recovery and CLI error handling (pure; CLIs run as subprocesses)."""

import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from std_msgs.msg import String

from rehab_session.core.bag_metadata import qos_profile
from rehab_session.core.bag_reader import BagError, BagReader
from rehab_session.core.bag_writer import BagWriter, BagWriterConfig, TopicSpec
from rehab_session.core.msgdefs import build_definition
from rehab_session.core.recovery import recover_bag

PKG = Path(__file__).resolve().parents[1]


def run_cli(module, *args):
    env = dict(os.environ, PYTHONPATH=str(PKG))
    return subprocess.run([sys.executable, '-m', module, *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=60)


def crashed_bag(tmp_path, n_before=1500, n_after=700):
    """Copy of a bag folder taken while recording (what SIGKILL leaves): no summary, no footer."""
    bag = tmp_path / 'live'
    w = BagWriter(bag, BagWriterConfig(chunk_size_bytes=4000), {'rehab_session': {'scenario_name': 's1'}})
    tid = w.add_topic(TopicSpec('/chatter', 'std_msgs/msg/String',
                                build_definition('std_msgs/msg/String', [Path(sys.prefix)]), (qos_profile(),)))
    sent = [serialize_message(String(data=f'm{i}')) for i in range(n_before + n_after)]
    for i in range(n_before):
        w.write(tid, sent[i], 1000 * i)
    w.checkpoint()
    for i in range(n_before, n_before + n_after):
        w.write(tid, sent[i], 1000 * i)
    crashed = tmp_path / 'crashed'
    shutil.copytree(bag, crashed)
    w.close()
    return crashed, sent, n_before


def test_recover_keeps_every_complete_chunk(tmp_path):
    crashed, sent, n_checkpoint = crashed_bag(tmp_path)
    with pytest.raises(BagError, match='truncated or corrupt'):
        BagReader(crashed)
    report = recover_bag(crashed, tmp_path / 'out')
    assert report.damaged == ['bag_0.mcap']
    # everything up to the checkpoint plus the chunks auto-closed after it; at most one chunk lost
    assert n_checkpoint <= report.message_count < len(sent)
    assert len(sent) - report.message_count < 4000 // 10
    with AnyReader([tmp_path / 'out']) as r:
        raws = [raw for c, _, raw in r.messages()]
        assert all(r.deserialize(x, 'std_msgs/msg/String') for x in raws)
    assert raws == sent[:len(raws)]
    rd = BagReader(tmp_path / 'out')
    assert rd.session_metadata()['rehab_session']['scenario_name'] == 's1'


def test_recover_cli_and_one_line_errors(tmp_path):
    crashed, _, _ = crashed_bag(tmp_path, 300, 100)
    r = run_cli('rehab_session.cli.bag_info', crashed)
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1 and 'bag_recover' in r.stderr
    r = run_cli('rehab_session.cli.recover', crashed)
    assert r.returncode == 0, r.stderr
    r = run_cli('rehab_session.cli.bag_info', tmp_path / 'crashed_recovered', '--decode')
    assert r.returncode == 0 and '/chatter std_msgs/msg/String' in r.stdout
    (tmp_path / 'notabag').mkdir()
    (tmp_path / 'notabag' / 'x.txt').write_text('hello')
    (tmp_path / 'garbage').mkdir()
    (tmp_path / 'garbage' / 'bag_0.mcap').write_bytes(b'not an mcap file at all')
    for module in ('rehab_session.cli.bag_info', 'rehab_session.cli.recover'):
        for folder, text in (('missing', 'not found'), ('notabag', 'not a bag')):
            r = run_cli(module, tmp_path / folder)
            assert r.returncode == 1 and r.stdout == ''
            assert len(r.stderr.strip().splitlines()) == 1 and text in r.stderr, r.stderr
    (tmp_path / 'file.txt').write_text('hello')
    for module, path, text in (
            ('rehab_session.cli.bag_info', tmp_path / 'file.txt', 'is a file, not a bag folder'),
            ('rehab_session.cli.recover', tmp_path / 'file.txt', 'is a file, not a bag folder'),
            ('rehab_session.cli.bag_info', tmp_path / 'garbage' / 'bag_0.mcap', 'not an MCAP file'),  # read as one
            ('rehab_session.cli.recover', tmp_path / 'garbage' / 'bag_0.mcap', 'is an MCAP file, not a bag folder')):
        r = run_cli(module, path)
        assert r.returncode == 1 and r.stderr.count('\n') == 1 and text in r.stderr, r.stderr
    r = run_cli('rehab_session.cli.bag_info', tmp_path / 'garbage')
    assert r.returncode == 1 and 'not an MCAP file' in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = run_cli('rehab_session.cli.recover', tmp_path / 'garbage')
    assert r.returncode == 1 and 'nothing recoverable' in r.stderr


def test_recover_rebuilds_damaged_metadata(tmp_path):
    _, sent, _ = crashed_bag(tmp_path, 300, 100)
    bag = tmp_path / 'live'                                   # the complete bag (closed writer)
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed\n  : :')
    r = run_cli('rehab_session.cli.bag_info', bag)
    assert r.returncode == 1 and 'not rosbag2 metadata' in r.stderr
    r = run_cli('rehab_session.cli.recover', bag, '-o', tmp_path / 'fixed')
    assert r.returncode == 0 and 'damaged: metadata.yaml' in r.stdout, r.stderr
    out = tmp_path / 'fixed'
    assert (out / 'metadata.yaml.bad').read_text().startswith('rosbag2_bagfile_information: [unclosed')
    assert [m.data for m in BagReader(out).messages(decode=False)] == sent
    with AnyReader([out]) as rd:
        assert sum(1 for _ in rd.messages()) == len(sent)
