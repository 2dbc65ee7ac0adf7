"""When a simulator may advance: lockstep (wait for the command of the current tick) or real time.

Pure logic, no clock of its own: the node passes wall times in. Shared by knee_sim and lopes_sim.

Both modes measure the command latency: wall time from publishing a state to receiving the
command that carries its stamp (the loop's round trip through the controllers).

Lockstep: after publishing the state of tick k (stamp t_k) the simulator waits for a command
stamped t_k. A command with that stamp releases the step. If none arrives within `timeout_s` of
wall time, the step proceeds holding the last command and a deadline miss is counted. Before the
first command (start-up, while DDS discovery settles) the state is re-sent instead and nothing
counts as a miss.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional

import numpy as np


@dataclass(frozen=True)
class StepGateConfig:
    """How a simulator paces its control ticks."""

    lockstep: bool = True
    timeout_s: float = 0.5          # lockstep: wall time to wait for a command; real time: max command age, s
    resend_period_s: float = 0.1    # lockstep start-up: re-send the first state this often, s

    def __post_init__(self) -> None:
        if not self.timeout_s > 0:
            raise ValueError(f'timeout_s must be > 0, got {self.timeout_s}')
        if not self.resend_period_s > 0:
            raise ValueError(f'resend_period_s must be > 0, got {self.resend_period_s}')


class StepGate:
    """Bookkeeping of the lockstep handshake and of deadline misses."""

    def __init__(self, config: StepGateConfig) -> None:
        self.config = config
        self.deadline_misses = 0
        self.late_commands = 0
        self.commands_seen = 0
        self.latencies_s: List[float] = []   # state published -> its command received, wall time
        self._waiting_ns: Optional[int] = None
        self._since_wall_s = 0.0
        self._published_ns: Optional[int] = None
        self._published_wall_s = 0.0

    def expect(self, stamp_ns: int, wall_s: float) -> None:
        """The state stamped `stamp_ns` was just published at wall time `wall_s`."""
        self._published_ns, self._published_wall_s = stamp_ns, wall_s
        if self.config.lockstep:
            self._waiting_ns = stamp_ns
            self._since_wall_s = wall_s

    def on_command(self, stamp_ns: int, wall_s: float) -> bool:
        """A valid command arrived at `wall_s`; True when it releases the lockstep tick."""
        if stamp_ns == self._published_ns:
            self.latencies_s.append(wall_s - self._published_wall_s)
            self._published_ns = None
        if self._waiting_ns is None:
            return False
        if stamp_ns == self._waiting_ns:
            self.commands_seen += 1
            self._waiting_ns = None
            return True
        if stamp_ns < self._waiting_ns:
            self.late_commands += 1
        return False

    def latency_percentiles_ms(self) -> Optional[tuple]:
        """(median, p99) of the command latency in ms, or None before any command."""
        if not self.latencies_s:
            return None
        median, p99 = np.percentile(np.asarray(self.latencies_s), [50.0, 99.0]) * 1e3
        return float(median), float(p99)

    def poll(self, wall_s: float) -> str:
        """'' (keep waiting), 'resend' (start-up: publish the state again) or 'miss' (step anyway)."""
        if self._waiting_ns is None or wall_s - self._since_wall_s < self._patience():
            return ''
        if self.commands_seen == 0:
            self._since_wall_s = wall_s
            return 'resend'
        self.deadline_misses += 1
        self._waiting_ns = None
        return 'miss'

    def _patience(self) -> float:
        return self.config.resend_period_s if self.commands_seen == 0 else self.config.timeout_s

    def command_stale(self, command_stamp_ns: Optional[int], now_ns: int) -> bool:
        """Real time: the last command is missing or older than timeout_s."""
        return command_stamp_ns is None or now_ns - command_stamp_ns > self.config.timeout_s * 1e9
