"""TickSync: exact pairing waits for in-flight inputs; stale and superseded inputs resolve at once."""
import pytest

from rehab_common.core.tick_sync import TickSync

MS = 1_000_000


def test_exact_waits_for_the_matching_stamp_then_pairs_it():
    sync = TickSync(('force',), exact=True, timeout_ns=50 * MS)
    assert sync.push_input('force', 0, 'f0') == []
    ticks = sync.push_state(0, 's0')
    assert [(t.stamp_ns, t.inputs['force']) for t in ticks] == [(0, 'f0')]
    assert sync.push_state(MS, 's1') == []          # force(1 ms) still in flight
    ticks = sync.push_input('force', MS, 'f1')
    assert [(t.stamp_ns, t.state, t.inputs['force']) for t in ticks] == [(MS, 's1', 'f1')]


def test_stale_input_is_handed_over_as_none():
    sync = TickSync(('force',), exact=True, timeout_ns=50 * MS)
    sync.push_input('force', 0, 'f0')
    ticks = sync.push_state(200 * MS, 's')
    assert ticks[0].inputs['force'] is None


def test_a_newer_trigger_releases_the_older_tick_with_the_latest_fresh_sample():
    sync = TickSync(('force',), exact=True, timeout_ns=50 * MS)
    sync.push_input('force', 0, 'f0')
    assert sync.push_state(MS, 's1') == []
    ticks = sync.push_state(2 * MS, 's2')
    assert [(t.stamp_ns, t.inputs['force']) for t in ticks] == [(MS, 'f0')]


def test_latest_mode_never_waits_and_ignores_future_samples():
    sync = TickSync(('force',), exact=False, timeout_ns=50 * MS)
    sync.push_input('force', 5 * MS, 'future')
    sync.push_input('force', 0, 'f0')
    ticks = sync.push_state(MS, 's1')
    assert ticks[0].inputs['force'] == 'f0'


def test_inputs_not_required_are_not_waited_for():
    sync = TickSync(('force', 'oscillator'), exact=True, timeout_ns=50 * MS)
    sync.required = {'force'}
    sync.push_input('force', 0, 'f0')
    ticks = sync.push_state(0, 's0')
    assert len(ticks) == 1 and 'oscillator' not in ticks[0].inputs


def test_timeout_must_be_positive():
    with pytest.raises(ValueError):
        TickSync(('force',), exact=True, timeout_ns=0)


def test_each_input_has_its_own_timeout():
    """A mapping gives each input its own staleness limit; an incomplete mapping is refused."""
    sync = TickSync(('force', 'oscillator'), exact=False, timeout_ns={'force': 5 * MS, 'oscillator': 50 * MS})
    sync.push_input('force', 0, 'f0')
    sync.push_input('oscillator', 0, 'o0')
    (tick,) = sync.push_state(10 * MS, 's')
    assert tick.inputs == {'force': None, 'oscillator': 'o0'}
    with pytest.raises(ValueError):
        TickSync(('force', 'oscillator'), exact=True, timeout_ns={'force': MS})
