"""Lockstep: a re-sent request gets the re-sent reply.

A node answers each trigger sample (a state) with one or more messages stamped from it. In
lockstep start-up the simulator re-sends its first state until an answer arrives (an answer
published before its reader was matched is lost). So a trigger whose stamp equals the newest one
accepted *and* already answered is answered again with the very same messages: no recomputation,
no state change. A stamp older than the newest accepted one, or equal to it while its answer is
still pending (the tick waits for an input), is a plain repeat and is dropped.
"""
from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

NEW, RESEND, REPEATED = 'new', 'resend', 'repeated'


class LastAnswer:
    """The newest accepted trigger stamp [ns] and the answer given to it (pure, any item type)."""

    def __init__(self) -> None:
        self.accepted_ns = -1
        self.answered_ns: Optional[int] = None
        self.answer: Tuple[Any, ...] = ()

    def classify(self, stamp_ns: int) -> str:
        """NEW (newer than every accepted stamp: now accepted), RESEND (replay .answer) or REPEATED."""
        if stamp_ns > self.accepted_ns:
            self.accepted_ns = stamp_ns
            return NEW
        if stamp_ns == self.accepted_ns == self.answered_ns:
            return RESEND
        return REPEATED

    def remember(self, stamp_ns: int, answer: Sequence[Any]) -> None:
        """`answer` was given to the trigger stamped `stamp_ns` [ns] (replaces the previous one)."""
        self.answered_ns, self.answer = stamp_ns, tuple(answer)
