"""Assemble the inputs of one control tick from several streams, by stamp.

A controller reacts to each state sample (the trigger). Its other inputs (an interaction force,
an oscillator estimate) come on their own topics. With `exact=True` (lockstep simulation: every
stream carries the state's stamp) a tick waits until each required input with the trigger's
stamp is in, so the computation is the same run to run. With `exact=False` (hardware whose
sensors are not stamped together) the latest sample of each input is used at once. Either way an
input older than `timeout_ns` counts as stale and is handed over as None, so the controller can
fall back to its safe output; a newer trigger never waits behind an older one. In exact mode a
tick also waits for an input that has never been seen (start-up): the next trigger releases it.
`timeout_ns` is one value for every input, or a mapping input -> timeout.
"""
from __future__ import annotations

from collections import OrderedDict, deque
from dataclasses import dataclass
from typing import Any, Deque, Dict, List, Mapping, Optional, Sequence, Set, Tuple, Union

KEEP = 64  # samples kept per input for exact matching


@dataclass(frozen=True)
class Tick:
    """One control tick: the trigger's stamp and values, and each input's values or None (stale)."""

    stamp_ns: int
    state: Any
    inputs: Dict[str, Any]


class TickSync:
    """Exact-stamp or latest-sample synchroniser (pure, no clock of its own)."""

    def __init__(self, inputs: Sequence[str], exact: bool, timeout_ns: Union[int, Mapping[str, int]]) -> None:
        self.exact = exact
        self.required: Set[str] = set(inputs)
        self.timeout_ns = timeout_ns
        self._samples: Dict[str, 'OrderedDict[int, Any]'] = {name: OrderedDict() for name in inputs}
        self._pending: Deque[Tuple[int, Any]] = deque()

    @property
    def timeout_ns(self) -> Dict[str, int]:
        """Staleness limit of each input [ns]."""
        return dict(self._timeouts)

    @timeout_ns.setter
    def timeout_ns(self, value: Union[int, Mapping[str, int]]) -> None:
        timeouts = dict(value) if isinstance(value, Mapping) else {name: value for name in self.required}
        if set(timeouts) != self.required or any(t <= 0 for t in timeouts.values()):
            raise ValueError(f'timeout_ns must be > 0 for each of {sorted(self.required)}, got {value}')
        self._timeouts = timeouts

    def push_state(self, stamp_ns: int, state: Any) -> List[Tick]:
        """A trigger sample arrived; older pending ticks are resolved with what is there."""
        ready = [self._resolve(stamp, value, force=True) for stamp, value in self._pending]
        self._pending.clear()
        self._pending.append((stamp_ns, state))
        return ready + self._drain()

    def push_input(self, name: str, stamp_ns: int, value: Any) -> List[Tick]:
        """An input sample arrived."""
        samples = self._samples[name]
        samples[stamp_ns] = value
        while len(samples) > KEEP:
            samples.popitem(last=False)
        return self._drain()

    def _drain(self) -> List[Tick]:
        ready = []
        while self._pending:
            stamp, value = self._pending[0]
            tick = self._resolve(stamp, value, force=not self.exact)
            if tick is None:
                break
            ready.append(tick)
            self._pending.popleft()
        return ready

    def _resolve(self, stamp: int, state: Any, force: bool) -> Optional[Tick]:
        inputs: Dict[str, Any] = {}
        for name in self.required:
            samples = self._samples[name]
            if self.exact and stamp in samples:
                inputs[name] = samples[stamp]
                continue
            latest = next(reversed(samples), None) if samples else None
            newer_seen = latest is not None and latest > stamp
            timeout = self._timeouts[name]
            stale = latest is not None and stamp - latest > timeout
            if self.exact and not (newer_seen or stale or force):
                return None  # wait: the matching sample is still in flight
            usable = [s for s in samples if s <= stamp and stamp - s <= timeout]
            inputs[name] = samples[usable[-1]] if usable else None
        return Tick(stamp, state, inputs)
