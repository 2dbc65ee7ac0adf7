"""An executor for 1 kHz message-driven nodes: subscriptions skip rclpy's per-callback machinery.

rclpy's SingleThreadedExecutor gathers every entity of every node, builds a new wait set and
wraps each callback in a Task on every wake-up: about 0.3 ms of Python per callback here,
more than the control cores cost. `LeanExecutor` waits on subscriptions and timers only and
runs a ready subscription's callback directly (take, then call). Everything else goes through
rclpy's own dispatch ("housekeeping"): timers when one is due, and services, clients, guard
conditions, QoS events, pending tasks and coroutine callbacks at least every
`housekeeping_period_s` (20 ms), so a service call waits at most that long.

Only the public entity lists of `rclpy.node.Node` and the `_rclpy.WaitSet` binding that
rclpy's own executor uses are touched; both are the same in Jazzy (rclpy 7) and Kilted (9).
"""
from __future__ import annotations

from contextlib import ExitStack
import inspect
import time
from typing import Any, List, Optional

from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor, TimeoutException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy


class LeanExecutor(SingleThreadedExecutor):
    """SingleThreadedExecutor with direct dispatch of synchronous subscription callbacks."""

    def __init__(self, *, context=None, housekeeping_period_s: float = 0.02) -> None:
        super().__init__(context=context)
        self._housekeeping_ns = int(housekeeping_period_s * 1e9)
        self._next_housekeeping = 0
        self._every_sub: tuple = ()
        self._inline: List[Any] = []

    def spin(self) -> None:
        """Serve the nodes until the context shuts down (as SingleThreadedExecutor.spin)."""
        while self._context.ok() and not self._is_shutdown:
            self.spin_once_lean()

    def spin_once_lean(self) -> None:
        """Wait once; run ready subscriptions directly, hand the rest to rclpy's dispatch."""
        nodes = self.get_nodes()
        every_sub = tuple(s for n in nodes for s in n.subscriptions)
        if every_sub != self._every_sub:  # which callbacks run inline: checked once per set
            self._every_sub, self._inline = every_sub, [s for s in every_sub if _direct(s)]
        subs = self._inline
        timers = [t for n in nodes for t in n.timers]
        # Not the executor's own wake-up guard: rclpy triggers it when any task completes, so
        # waiting on it would run the housekeeping after every one (it runs within 20 ms anyway).
        guards = [g for g in (getattr(self, '_sigint_gc', None),) if g is not None]
        now = time.monotonic_ns()
        timeout = max(0, self._next_housekeeping - now)
        with ExitStack() as stack:
            try:
                for entity in (*subs, *timers, *guards):
                    stack.enter_context(entity.handle)
                stack.enter_context(self._context.handle)
            except InvalidHandle:  # an entity was destroyed meanwhile: let rclpy sort it out
                self._housekeeping()
                return
            ws = _rclpy.WaitSet(len(subs), len(guards), len(timers), 0, 0, 0, self._context.handle)
            ws.clear_entities()
            for s in subs:
                ws.add_subscription(s.handle)
            for t in timers:
                ws.add_timer(t.handle)
            for g in guards:
                ws.add_guard_condition(g.handle)
            ws.wait(timeout)
            if not self._context.ok():
                raise ExternalShutdownException()
            ready_subs = [s for i, s in enumerate(subs) if ws.is_ready('subscription', i)]
            other_ready = bool(ws.get_ready_entities('timer') or ws.get_ready_entities('guard_condition'))
        for sub in ready_subs:
            _take_and_call(sub)
        if other_ready or time.monotonic_ns() >= self._next_housekeeping:
            self._housekeeping()

    def _housekeeping(self) -> None:
        """Run everything rclpy's own dispatch finds ready now, without waiting."""
        self._next_housekeeping = time.monotonic_ns() + self._housekeeping_ns
        for _ in range(64):  # bounded, so a flood of services cannot starve the subscriptions
            try:
                handler, _entity, _node = self.wait_for_ready_callbacks(timeout_sec=0.0)
            except TimeoutException:
                return
            handler()
            if handler.exception() is not None:
                raise handler.exception()


def _direct(sub: Any) -> bool:
    """A subscription whose callback can run inline: synchronous, message-only or with info."""
    return not inspect.iscoroutinefunction(sub.callback)


def _take_and_call(sub: Any) -> None:
    """Take one message and call the subscription's callback (rclpy's _take_subscription)."""
    try:
        with sub.handle:
            taken: Optional[List[Any]] = sub.handle.take_message(sub.msg_type, sub.raw)
    except InvalidHandle:
        return
    if taken is None:
        return
    kind = getattr(sub, '_callback_type', None)
    if kind is not None and kind.name != 'MessageOnly':
        sub.callback(*taken)
    else:
        sub.callback(taken[0])
