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
