"""Pure tests of the recorder core: parameter rules, session records, topic specs, intake, chunk writer."""

import io
import json

from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
import pytest

from rehab_session.core.mcap_chunks import ChunkedMcapWriter
from rehab_session.core.msgdefs import MsgDefError
from rehab_session.core.recorder import (
    RecorderCore,
    check_parameters,
    make_topic_spec,
    session_records,
    writer_config,
)

VALUES = {'output_dir': '/tmp/a', 'session_metadata': '{}', 'topics': [''], 'topic_regex': '', 'exclude_regex': '',
          'split_max_bytes': 0, 'split_max_duration_s': 0.0, 'chunk_size_bytes': 1 << 20, 'scenario_name': 'knee'}


def info(recv, seq, gid=b'g', src=None):
    return {'received_timestamp': recv, 'source_timestamp': src or recv - 3, 'publication_sequence_number': seq,
            'publisher_gid': {'implementation_identifier': 'x', 'data': gid}}


def test_check_parameters_reasons_name_the_parameter():
    assert check_parameters(VALUES, None) is None
    assert check_parameters({**VALUES, 'output_dir': '/b'}, None) is None  # stopped: may change
    assert check_parameters({**VALUES, 'output_dir': '/b'}, '/tmp/a').startswith('output_dir:')
    assert check_parameters(VALUES, '/tmp/a') is None
    assert check_parameters({**VALUES, 'session_metadata': '[1]'}, None).startswith('session_metadata:')
    assert check_parameters({**VALUES, 'session_metadata': '{'}, None).startswith('session_metadata:')
    assert check_parameters({**VALUES, 'topic_regex': '('}, None).startswith('topic_regex')
    assert check_parameters({**VALUES, 'topics': ['rel']}, None).startswith('topics')
    assert writer_config(VALUES).chunk_size_bytes == 1 << 20


def test_session_records_split_scalars_and_objects():
    vals = {**VALUES, 'session_metadata': json.dumps({'subject': 'S01', 'age': 30, 'params': {'/c': {'kp': 2}}})}
    records, head = session_records(vals, {'git_commit': 'abc'}, '2026-01-01T00:00:00+00:00', 42)
    assert head == {'scenario_name': 'knee', 'git_commit': 'abc', 'start_wall_time': '2026-01-01T00:00:00+00:00',
                    'start_ros_time_ns': '42', 'subject': 'S01', 'age': '30'}
    assert records == {'rehab_session': head, 'params': {'/c': '{"kp": 2}'}}


def test_make_topic_spec_qos_rule_and_unknown_type():
    pubs = [(True, True, {'depth': 1}, 'RIHS01_x'), (False, True, {'depth': 2}, 'RIHS01_x')]
    spec, reliable = make_topic_spec('/a', 'std_msgs/msg/String', pubs, print, lambda t: 'string data\n')
    assert (reliable, spec.transient_local, spec.type_hash, len(spec.qos_profiles)) == (False, True, 'RIHS01_x', 2)
    notes = []

    def missing(t):
        raise MsgDefError('no .msg')
    spec, _ = make_topic_spec('/b', 'x_msgs/msg/Y', pubs[:1], notes.append, missing)
    assert spec.definition == '' and spec.type_hash == '' and notes and '/b' in notes[0]


def test_ingest_stamps_counts_gaps_and_buffer(tmp_path):
    core = RecorderCore(max_buffered=3, sim_time=True)
    tid = core.add_topic(make_topic_spec('/a', 'std_msgs/msg/String', [], print, lambda t: 'string data\n')[0])
    core.ingest(tid, [(b'x', info(100, 1))], 7)   # stopped: not buffered, sequence still tracked
    core.start(tmp_path / 'b', writer_config(VALUES), {}, {})
    clock = b'\x00\x01\x00\x00' + (5).to_bytes(4, 'little') + (0).to_bytes(4, 'little')
    core.add_clock([(clock, {'received_timestamp': 150})])
    core.ingest(tid, [(b'\x00\x01\x00\x00', info(140, 2)), (b'\x00\x01\x00\x00', info(160, 5)),
                      (b'\x00\x01\x00\x00', info(170, 6, gid=b'h')), (b'\x00\x01\x00\x00', info(180, 7))], 99)
    core.end_poll()
    st = core.stats()
    assert (st['lost_upstream'], st['lost_buffer'], st['buffered']) == (3, 1, 3)  # g: 1 2 _ _ 5 _ 7; h: 6
    assert [b[1] for b in core._buf] == [5 * 10**9] * 3  # before the first /clock: its value; after: the last one
    w = core.stop()
    assert w.message_count == 3


def clock_cdr(sec):
    return b'\x00\x01\x00\x00' + sec.to_bytes(4, 'little') + (0).to_bytes(4, 'little')


def test_recorded_clock_feeds_the_clock_map(tmp_path):
    core = RecorderCore(sim_time=True)
    spec = make_topic_spec('/a', 'std_msgs/msg/String', [], print, lambda t: 'string data\n')[0]
    aid = core.add_topic(spec)
    cid = core.add_topic(make_topic_spec('/clock', 'rosgraph_msgs/msg/Clock', [], print, lambda t: 'x\n')[0])
    assert core.clock_tid == cid
    core.start(tmp_path / 'b', writer_config(VALUES), {}, {})
    core.ingest_poll([(cid, [(clock_cdr(5), info(100, 1)), (clock_cdr(6), info(200, 2))]),
                      (aid, [(b'\x00\x01\x00\x00', info(k, k)) for k in (50, 150, 250)])], 0)
    assert core.clock_map.latest == 6 * 10**9
    # each /clock sample at its own value; /a at the last /clock received at or before it (before the first: it)
    assert [(b[0], b[1] // 10**9) for b in core._buf] == [(cid, 5), (cid, 6), (aid, 5), (aid, 5), (aid, 6)]
    wall = RecorderCore(sim_time=False)
    wall.add_topic(spec)
    assert wall.add_topic(core.specs[cid]) == wall.clock_tid
    wall.start(tmp_path / 'w', writer_config(VALUES), {}, {})
    wall.ingest(wall.clock_tid, [(clock_cdr(5), info(100, 1))], 0)
    assert wall.clock_map.latest is None and wall._buf[0][1] == 100  # wall time: receive timestamp, no map
    dedicated = RecorderCore(sim_time=True)  # /clock not recorded: its own reader, topic id None
    dedicated.add_topic(spec)
    dedicated.start(tmp_path / 'd', writer_config(VALUES), {}, {})
    dedicated.ingest_poll([(None, [(clock_cdr(5), info(100, 1))]), (0, [(b'\x00\x01\x00\x00', info(120, 1))])], 0)
    assert [b[:2] for b in dedicated._buf] == [(0, 5 * 10**9)] and dedicated.clock_tid is None
    dedicated.stop()
    core.stop()
    wall.stop()


def test_chunked_writer_is_valid_mcap_with_crcs():
    buf = io.BytesIO()
    w = ChunkedMcapWriter(buf, chunk_size=200, compression='zstd')
    w.start('ros2', 'test')
    sid = w.register_schema('std_msgs/msg/String', 'ros2msg', b'string data\n')
    cids = [w.register_channel(f'/t{i}', 'cdr', sid, {'offered_qos_profiles': ''}) for i in range(2)]
    w.add_metadata('m', {'k': 'v'})
    for i in range(100):
        w.add_message(cids[i % 2], 1000 + i, bytes([i]) * 10, 900 + i, sequence=i)
    w.finish()
    data = buf.getvalue()
    list(StreamReader(io.BytesIO(data), validate_crcs=True).records)
    r = make_reader(io.BytesIO(data))
    s = r.get_summary()
    assert s.statistics.message_count == 100 and s.statistics.channel_message_counts == {1: 50, 2: 50}
    assert len(s.chunk_indexes) > 5 and s.statistics.message_start_time == 1000
    msgs = list(r.iter_messages(log_time_order=True))
    assert [m.log_time for _, _, m in msgs] == list(range(1000, 1100))
    assert msgs[3][2].data == bytes([3]) * 10 and msgs[3][2].publish_time == 903 and msgs[3][2].sequence == 3
    assert {m.name: m.metadata for m in r.iter_metadata()} == {'m': {'k': 'v'}}
    with pytest.raises(ValueError, match='chunk_size'):
        ChunkedMcapWriter(io.BytesIO(), chunk_size=0)


def test_polls_taking_topic_after_topic_still_write_log_time_order(tmp_path):
    """A message received during a poll (after the first take) waits for the next drain, so the file holds every
    message in log-time order (as rosbag2's files do; the mcap CLI's doctor warns otherwise)."""
    core = RecorderCore()
    spec = make_topic_spec('/a', 'std_msgs/msg/String', [], print, lambda t: 'string data\n')[0]
    ta = core.add_topic(spec)
    tb = core.add_topic(make_topic_spec('/b', 'std_msgs/msg/String', [], print, lambda t: 'string data\n')[0])
    core.start(tmp_path / 'b', writer_config(VALUES), {}, {})
    cdr = b'\x00\x01\x00\x00\x01\x00\x00\x00\x00\x00\x00\x00'
    seq = iter(range(1, 100))
    # poll 1 starts at t=100: /a taken at once, /b a little later (got one received at 105, after /a's take)
    core.ingest_poll([(ta, [(cdr, info(t, next(seq), gid=b'a')) for t in (10, 50, 90)]),
                      (tb, [(cdr, info(t, next(seq), gid=b'b')) for t in (20, 60, 105)])], 100)
    assert core.drain() == 6 - 1 and core.stats()['buffered'] == 1  # 105 waits: /a may still bring 101..104
    core.ingest_poll([(ta, [(cdr, info(t, next(seq), gid=b'a')) for t in (102, 150)]),
                      (tb, [(cdr, info(t, next(seq), gid=b'b')) for t in (160,)])], 200)
    core.drain()
    core.ingest_poll([(ta, [(cdr, info(250, next(seq), gid=b'a'))])], 300)
    w = core.stop()  # the rest, whatever the watermark
    assert w.message_count == 10
    with open(tmp_path / 'b' / 'bag_0.mcap', 'rb') as fh:
        times = [m.log_time for _, _, m in make_reader(fh).iter_messages(log_time_order=False)]
    assert times == sorted(times) == [10, 20, 50, 60, 90, 102, 105, 150, 160, 250]
