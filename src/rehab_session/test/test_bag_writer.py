"""Pure tests of the bag writer: rosbags/mcap-ros2 readability, metadata.yaml, split, latched repeat, ENOSPC."""

import errno
import io
from pathlib import Path
import sys

from mcap.reader import make_reader
import pytest
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState
from std_msgs.msg import String
import yaml

from rehab_session.core.bag_metadata import qos_profile
from rehab_session.core.bag_reader import BagReader
from rehab_session.core.bag_writer import BagWriter, BagWriterConfig, TopicSpec
from rehab_session.core.msgdefs import build_definition
from rehab_session.core.recorder import RecorderCore, TopicFilter, choose_qos

PREFIX = [Path(sys.prefix)]


def spec(name, type_name, latched=False):
    return TopicSpec(name, type_name, build_definition(type_name, PREFIX),
                     (qos_profile(True, latched, 10),), latched)


def js_bytes(i):
    """CDR bytes of message i (rclpy leaves CDR padding bytes unset: compare stored bytes only)."""
    m = JointState(name=['knee'], position=[0.01 * i], velocity=[1.0], effort=[float(-i)])
    m.header.frame_id = f'f{i}'
    return serialize_message(m)


def fill(w, n, latched_every=0):
    tj = w.add_topic(spec('/joint_states', 'sensor_msgs/msg/JointState'))
    tl = w.add_topic(spec('/latched', 'std_msgs/msg/String', latched=True))
    w.write(tl, serialize_message(String(data='config')), 5)
    sent = [js_bytes(i) for i in range(n)]
    for i, data in enumerate(sent):
        w.write(tj, data, 1_000_000 * (i + 1), publish_time_ns=1_000_000 * (i + 1) - 7)
    return sent


def test_roundtrip_rosbags_and_mcap_ros2(tmp_path):
    bag = tmp_path / 'bag'
    w = BagWriter(bag, BagWriterConfig(), {'rehab_session': {'scenario_name': 'knee', 'git_commit': 'abc'}},
                  {'scenario_name': 'knee'})
    sent = fill(w, 500)
    w.close()
    with AnyReader([bag]) as r:
        got = [(c.topic, t, raw, r.deserialize(raw, c.msgtype)) for c, t, raw in r.messages()]
        qos = {c.topic: c.ext.offered_qos_profiles for c in r.connections}
    js = [g for g in got if g[0] == '/joint_states']
    assert len(js) == 500 and len(got) == 501
    assert [g[2] for g in js] == sent
    assert js[3][1] == 4_000_000 and js[3][3].effort[0] == -3.0 and js[3][3].header.frame_id == 'f3'
    assert qos['/latched'][0].durability.name == 'TRANSIENT_LOCAL'
    with open(bag / 'bag_0.mcap', 'rb') as fh:
        reader = make_reader(fh)
        s = reader.get_summary()
        assert reader.get_header().profile == 'ros2'
        assert s.statistics.message_count == 501 and s.chunk_indexes and all(
            c.compression == 'zstd' for c in s.chunk_indexes)
        assert {sc.encoding for sc in s.schemas.values()} == {'ros2msg'}
        assert {c.message_encoding for c in s.channels.values()} == {'cdr'}
        assert 'offered_qos_profiles' in next(iter(s.channels.values())).metadata
        pubs = [m.publish_time for _, c, m in reader.iter_messages() if c.topic == '/joint_states']
        assert pubs[0] == 1_000_000 - 7
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap' and meta['message_count'] == 501
    assert meta['starting_time']['nanoseconds_since_epoch'] == 5
    assert meta['duration']['nanoseconds'] == 500_000_000 - 5
    assert meta['custom_data'] == {'scenario_name': 'knee'}
    rd = BagReader(bag)
    assert rd.session_metadata()['rehab_session']['git_commit'] == 'abc'
    msgs = list(rd.messages(['/joint_states']))
    assert len(msgs) == 500 and msgs[10].message.position[0] == pytest.approx(0.1) and msgs[10].data == sent[10]


def test_split_by_size_repeats_latched(tmp_path):
    bag = tmp_path / 'b'
    w = BagWriter(bag, BagWriterConfig(split_max_bytes=8000, chunk_size_bytes=2000))
    fill(w, 2000)
    w.close()
    files = sorted(bag.glob('*.mcap'), key=lambda f: int(f.stem.split('_')[1]))
    assert len(files) >= 3 and len(w.files) == len(files)
    for f in files:  # each file standalone-readable and starts with the latched message
        with open(f, 'rb') as fh:
            first = next(make_reader(fh).iter_messages())
        assert first[1].topic == '/latched' and first[2].log_time == 5
    with AnyReader([bag]) as r:
        counts = {}
        for c, _, raw in r.messages():
            r.deserialize(raw, c.msgtype)
            counts[c.topic] = counts.get(c.topic, 0) + 1
    assert counts == {'/joint_states': 2000, '/latched': len(files)}
    sizes = [f.stat().st_size for f in files[:-1]]
    assert all(s >= 8000 for s in sizes) and all(s < 8000 + 4 * 2000 for s in sizes)


def test_split_by_duration_and_manual(tmp_path):
    w = BagWriter(tmp_path / 'd', BagWriterConfig(split_max_duration_s=0.1))
    fill(w, 1000)  # 1 s of log time at 1 kHz -> 10 files
    w.split()
    w.close()
    assert len(w.files) == 11 and w.files[-1].message_count == 1  # manual split: latched only
    assert [f.message_count for f in w.files[:3]] == [101, 101, 101]  # 100 + repeated latched (+ first)


class FailingFile(io.FileIO):
    """Raises ENOSPC once more than ``limit`` bytes have been written."""

    limit = 30000

    def write(self, b):
        if self.tell() + len(b) > self.limit:
            raise OSError(errno.ENOSPC, 'No space left on device')
        return super().write(b)


def test_disk_full_stops_cleanly_and_keeps_file_readable(tmp_path):
    bag = tmp_path / 'full'
    w = BagWriter(bag, BagWriterConfig(chunk_size_bytes=4000), opener=lambda p: FailingFile(p, 'xb'))
    fill(w, 3000)
    assert w.error is not None and 'No space left' in w.error
    assert w.dropped > 0 and w.message_count + w.dropped >= 3001
    assert w.write(0, b'\x00\x01\x00\x00', 10**12) is False
    w.close()
    n = sum(1 for _ in BagReader(bag).messages())
    assert 0 < n == w.message_count  # counts rescanned after sealing: they match what is on disk
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['message_count'] == n
    with AnyReader([bag]) as r:
        assert sum(1 for _ in r.messages()) == n
    assert (bag / 'bag_0.mcap').stat().st_size <= FailingFile.limit


@pytest.mark.parametrize('kwargs,field', [
    ({'split_max_bytes': -1}, 'split_max_bytes'), ({'split_max_duration_s': -0.1}, 'split_max_duration_s'),
    ({'split_max_duration_s': float('nan')}, 'split_max_duration_s'), ({'chunk_size_bytes': 0}, 'chunk_size_bytes'),
    ({'compression': 'gzip'}, 'compression'), ({'ros_distro': ''}, 'ros_distro')])
def test_config_rules(kwargs, field):
    with pytest.raises(ValueError, match=field):
        BagWriterConfig(**kwargs)


def test_spec_filter_and_core_rules(tmp_path):
    with pytest.raises(ValueError, match='name'):
        TopicSpec('chatter', 'std_msgs/msg/String', '')
    with pytest.raises(ValueError, match='type'):
        TopicSpec('/chatter', 'std_msgs/String', '')
    with pytest.raises(ValueError, match='topic_regex'):
        TopicFilter(topic_regex='(')
    with pytest.raises(ValueError, match='exclude_regex'):
        TopicFilter(exclude_regex='[')
    with pytest.raises(ValueError, match='topics'):
        TopicFilter(topics=('rel',))
    with pytest.raises(ValueError, match='max_buffered'):
        RecorderCore(max_buffered=0)
    with pytest.raises(FileExistsError):
        (tmp_path / 'x').mkdir()
        (tmp_path / 'x' / 'f').write_text('')
        BagWriter(tmp_path / 'x', BagWriterConfig())
    f = TopicFilter(topic_regex='^/knee', exclude_regex='raw$')
    assert f.accepts('/knee/state') and not f.accepts('/knee/raw') and not f.accepts('/clock')
    assert TopicFilter(topics=('/a',)).accepts('/a') and not TopicFilter(topics=('/a',)).accepts('/b')
    assert choose_qos([(True, True), (True, False)]) == (True, False)
    assert choose_qos([(True, True), (False, True)]) == (False, True)
    assert choose_qos([]) == (True, False)


def test_recorder_core_buffer_overflow_counts_loss(tmp_path):
    core = RecorderCore(max_buffered=10)
    tid = core.add_topic(spec('/joint_states', 'sensor_msgs/msg/JointState'))
    core.start(tmp_path / 'r', BagWriterConfig(), {}, {})
    for i in range(15):
        core.push(tid, i, js_bytes(i))
    assert core.stats()['messages_lost'] == 5 and core.drain() == 10
    w = core.stop()
    assert w.message_count == 10 and not core.recording


def test_metadata_yaml_failing_midway_keeps_the_last_good_one_and_no_temp_file(tmp_path, monkeypatch):
    from rehab_session.core import bag_metadata
    bag_metadata.write_metadata(tmp_path, {'first': 1})

    def full(*_a, **_k):
        raise OSError(errno.ENOSPC, 'No space left on device')
    monkeypatch.setattr(bag_metadata.yaml, 'dump', full)
    with pytest.raises(OSError):
        bag_metadata.write_metadata(tmp_path, {'second': 2})
    assert not (tmp_path / 'metadata.yaml.tmp').exists()
    assert yaml.safe_load((tmp_path / 'metadata.yaml').read_text()) == {'first': 1}


def test_split_repeats_the_last_latched_message_of_every_publisher(tmp_path):
    """Two nodes latch one topic (as with /tf_static): each new file starts with both nodes' last messages."""
    bag = tmp_path / 'b'
    core = RecorderCore()
    tl = core.add_topic(spec('/tf_like', 'std_msgs/msg/String', latched=True))
    tj = core.add_topic(spec('/joint_states', 'sensor_msgs/msg/JointState'))
    core.start(bag, BagWriterConfig(split_max_bytes=6000, chunk_size_bytes=1500), {}, {})

    def info(who, seq, t):
        return {'received_timestamp': t, 'source_timestamp': t, 'publication_sequence_number': seq,
                'publisher_gid': {'implementation_identifier': 'x', 'data': who}}
    core.ingest(tl, [(serialize_message(String(data='a1')), info(b'A', 1, 1)),
                     (serialize_message(String(data='b1')), info(b'B', 1, 2)),
                     (serialize_message(String(data='a2')), info(b'A', 2, 3))], 0)
    core.ingest(tj, [(js_bytes(i), info(b'C', i + 1, 10 + i)) for i in range(1500)], 0)
    core.drain()
    writer = core.stop()
    files = sorted(bag.glob('*.mcap'), key=lambda f: int(f.stem.split('_')[1]))
    assert len(files) >= 3 and len(writer.files) == len(files)
    for f in files[1:]:
        with open(f, 'rb') as fh:
            latched = [m.data for _, c, m in make_reader(fh).iter_messages() if c.topic == '/tf_like']
        assert sorted(latched) == sorted([serialize_message(String(data='b1')), serialize_message(String(data='a2'))])
