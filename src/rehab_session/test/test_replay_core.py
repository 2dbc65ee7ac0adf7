"""Pure tests of rehab_session.core.replay (pacing, window, pause, stamps), rclpy blocked."""
import importlib
import struct
import sys

import pytest


@pytest.fixture()
def replay(monkeypatch):
    monkeypatch.setitem(sys.modules, 'rclpy', None)
    import rehab_session.core.replay as mod
    return importlib.reload(mod)


def test_config_validates(replay):
    for kw in ({'rate': -1.0}, {'start_offset_s': -0.1}, {'duration_s': float('nan')}):
        with pytest.raises(ValueError, match=next(iter(kw))):
            replay.ReplayConfig(**kw)


def test_window_and_filter(replay):
    begin, end = replay.window(1_000, replay.ReplayConfig(start_offset_s=1e-6, duration_s=2e-6))
    assert (begin, end) == (2_000, 4_000)
    items = [('/a', t, b'') for t in range(0, 6_000, 500)]
    assert [t for _, t, _ in replay.in_window(items, begin, end)] == [2000, 2500, 3000, 3500]
    assert replay.window(5, replay.ReplayConfig())[1] is None


def test_pacer_rate_pause_resume(replay):
    p = replay.Pacer(2.0, begin_ns=1_000_000_000)
    assert not p.due(1_000_000_000, 0)          # not started
    p.start(10)
    assert p.due(1_000_000_000, 10) and not p.due(1_000_000_002, 10) and p.due(1_000_000_002, 11)
    p.pause(11)
    assert p.paused and not p.due(1_000_000_000, 10**12)
    p.resume(1_011)                             # 1000 ns paused: not counted
    assert not p.due(1_000_000_006, 1_012) and p.due(1_000_000_006, 1_013)
    fast = replay.Pacer(0.0, 0)
    fast.start(0)
    assert fast.due(10**15, 0)


def test_stamps_and_clock(replay):
    data = b'\x00\x01\x00\x00' + struct.pack('<iI', 3, 250) + b'\x00' * 8
    assert replay.header_stamp_ns(data) == 3_000_000_250
    assert replay.header_stamp_ns(b'\x00\x00\x00\x00' + data[4:]) is None   # big-endian: refused
    assert replay.header_stamp_ns(replay.clock_cdr(7_000_000_001)) == 7_000_000_001


def _stamped(t_ns):
    return b'\x00\x01\x00\x00' + struct.pack('<iI', t_ns // 10**9, t_ns % 10**9) + b'\x00' * 4


def test_pacer_started_while_paused(replay):
    p = replay.Pacer(1.0, 0)
    p.pause(0)
    p.start(100)                                # start wait over at 100, still paused
    assert p.started and not p.due(0, 10**9)
    p.resume(600)                               # bag clock runs from 600
    assert p.due(0, 600) and not p.due(10, 609) and p.due(10, 610)


def test_start_wait(replay):
    w = replay.StartWait(timeout_ns=1000, since_ns=0)
    assert w.check({'/a': 1, '/b': 0}, 500) is None and not w.done
    assert w.check({'/a': 1, '/b': 2}, 600) == [] and w.done
    late = replay.StartWait(timeout_ns=1000, since_ns=0)
    assert late.check({'/a': 0, '/b': 1}, 1000) == ['/a']            # timed out: plays anyway
    assert replay.StartWait(0, 0).check({'/a': 0}, 0) == ['/a']       # 0 = do not wait


def test_tick_groups_by_stamp_despite_receive_lag(replay):
    ms = 1_000_000
    # (topic, log time, CDR): /s and /f carry header stamps, /n has no header (keyed by log time);
    # the /f sample of tick 1 ms was received 3 ms late, the one of tick 0 ms 50 ms late (beyond reorder)
    items = [('/s', 0, _stamped(0)), ('/n', 0, b'x'), ('/s', 1 * ms, _stamped(1 * ms)),
             ('/s', 2 * ms, _stamped(2 * ms)),
             ('/f', 2 * ms, _stamped(2 * ms)), ('/f', 4 * ms, _stamped(1 * ms)), ('/s', 20 * ms, _stamped(20 * ms)),
             ('/f', 25 * ms, _stamped(20 * ms)), ('/f', 50 * ms, _stamped(0))]
    g = replay.TickGrouper({'/s', '/f'}, reorder_ns=10 * ms)
    groups = list(g.groups(items))
    assert [(x.key_ns, x.stamped, [i[0] for i in x.items]) for x in groups] == [
        (0, True, ['/s', '/n']), (1 * ms, True, ['/s', '/f']), (2 * ms, True, ['/s', '/f']),
        (20 * ms, True, ['/s', '/f'])]
    assert g.late == 1
    assert replay.answers(groups[1], 1 * ms) and not replay.answers(groups[1], 2 * ms)
    assert not replay.answers(None, 0) and replay.answers(replay.TickGroup(5), None)   # unstamped: any output


def test_recorded_qos(replay):
    from rehab_session.core.bag_metadata import dump_qos, qos_profile
    latched = dump_qos([qos_profile(True, True), qos_profile(True, True)])
    mixed = dump_qos([qos_profile(True, True), qos_profile(False, False)])
    assert replay.recorded_qos(latched) == (True, True)
    assert replay.recorded_qos(mixed) == (False, False)          # rosbag2 play: only if all publishers
    assert replay.recorded_qos('') == (True, False)
    assert replay.recorded_qos('- reliability: 2\n  durability: 1\n') == (False, True)   # pre-v9 enum numbers
