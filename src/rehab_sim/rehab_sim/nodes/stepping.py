"""The stepping loop every simulator node shares (knee_sim, lopes_sim): lockstep or real time.

A subclass builds its core, then calls `start_stepping()`. It implements `sim_time_s()`,
`step_physics(safe)` and `publish_sample(stamp)`; this class owns /clock, the ~/start service
(refused until every subscriber the graph shows is matched to the simulator's publishers, so
no one misses the first state), the StepGate handshake (rehab_sim.core.step_gate), deadline
misses, the real-time safe state and the values `sim_time_s`, `finished`, `real_time_factor`,
`latency_*` on /diagnostics.
"""
from __future__ import annotations

import time

from builtin_interfaces.msg import Time as TimeMsg
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import Trigger

from rehab_common.core.boundary import stamp_to_ns
from rehab_common.ros.diagnostics import DiagnosticsReporter
from rehab_common.ros.params import ParamSpec
from rehab_common.ros.qos import CLOCK_QOS
from rehab_sim.core.step_gate import StepGate, StepGateConfig


def stepping_parameters(safe_state: str) -> tuple:
    """The ParamSpec rows this class reads, for the simulator's PARAMETERS table; `safe_state`
    names what a stale command stream does to the actuators in real time."""
    return (
        ParamSpec('lockstep', True, 'advance only when the command of the current tick arrived', read_only=True),
        ParamSpec('start_on_request', False, 'wait for ~/start before the first tick', read_only=True),
        ParamSpec('end_time_s', 0.0, 'stop stepping at this simulated time, 0 = never [s]', 0.0, 1e6,
                  read_only=True),
        ParamSpec('control_period_steps', 1, 'physics steps of 1 ms per control tick [-]', 1, 100,
                  read_only=True),
        ParamSpec('command_timeout_s', 0.5, 'lockstep: wall wait before a deadline miss; real time: '
                  f'command age that triggers the safe state ({safe_state}) [s]', 1e-3, 60.0))


#: start of the ~/start refusal while subscribers are still matching (the runner retries on it)
WAITING = 'waiting for subscribers to match: '


class SteppedSimulatorNode(Node):
    """Base of the simulator nodes; parameters lockstep, start_on_request, end_time_s,
    command_timeout_s and control_period_steps are read from `self.params`."""

    safe_state_text = 'command stream stale: zero torque'

    def start_stepping(self, timestep_s: float) -> None:
        """Create /clock, ~/start, the gate and the timer; start unless start_on_request."""
        p = self.params
        self.gate = StepGate(StepGateConfig(lockstep=p['lockstep'], timeout_s=p['command_timeout_s']))
        self.diag = DiagnosticsReporter(self)
        self.running = self.finished = False
        self.wall_start = 0.0
        self.command_ns = None
        self.pub_clock = self.create_publisher(ClockMsg, '/clock', CLOCK_QOS)
        self.create_service(Trigger, '~/start', self._on_start)
        period = timestep_s * p['control_period_steps']
        self.timer = self.create_timer(0.01 if p['lockstep'] else period, self._on_timer,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.pub_clock.publish(ClockMsg(clock=self._stamp()))
        if not p['start_on_request']:
            self._start()

    def apply_stepping(self, values) -> None:
        """Apply a live change of command_timeout_s (the only live stepping parameter)."""
        self.gate.config = StepGateConfig(lockstep=values['lockstep'], timeout_s=values['command_timeout_s'])

    # Hooks for the subclass.
    def sim_time_s(self) -> float:
        """Simulated time of the current state [s]."""
        raise NotImplementedError

    def step_physics(self, safe: bool) -> None:
        """Advance one control tick with the last command, or in the safe state."""
        raise NotImplementedError

    def publish_sample(self, stamp: TimeMsg) -> None:
        """Publish the state messages of the current sample, all stamped `stamp`."""
        raise NotImplementedError

    # Shared loop.
    def command_received(self, stamp_ns: int) -> None:
        """A valid command stamped `stamp_ns` was stored: release the lockstep tick it answers."""
        self.command_ns = stamp_ns
        if self.gate.on_command(stamp_ns, time.monotonic()) and self.params['lockstep']:
            self._advance()

    def _on_start(self, _request, response):
        unmatched = [] if self.running else self.unmatched_publishers()
        response.success = not self.running and not unmatched
        response.message = ('already running' if self.running else
                            WAITING + ', '.join(unmatched) if unmatched else 'started')
        if response.success:
            self._start()
        return response

    def unmatched_publishers(self) -> list:
        """Topics whose subscribers in the graph are not all matched to our publisher yet, as
        'topic (matched of known)': the first lockstep state would be lost to them."""
        out = []
        for pub in self.publishers:
            known, matched = self.count_subscribers(pub.topic_name), pub.get_subscription_count()
            if matched < known:
                out.append(f'{pub.topic_name} ({matched} of {known})')
        return out

    def _start(self) -> None:
        if not self.running:
            self.running, self.wall_start = True, time.monotonic()
            self._publish_state()

    def _on_timer(self) -> None:
        if not self.running or self.finished:
            return
        if self.params['lockstep']:
            action = self.gate.poll(time.monotonic())
            if action == 'resend':
                self._publish_state()
            elif action == 'miss':
                self.diag.count('deadline_misses')
                self._advance()
            return
        stale = self.gate.command_stale(self.command_ns, int(round(self.sim_time_s() * 1e9)))
        self.diag.set_safe_state(self.safe_state_text if stale else '')
        self._advance(safe=stale)

    def _advance(self, safe: bool = False) -> None:
        self.step_physics(safe)
        end = self.params['end_time_s']
        if end > 0 and self.sim_time_s() >= end - 1e-9:
            self.finished = True
            self._publish_state(expect=False)
            self._report()
            self.diag.publish()
            self.get_logger().info(f"finished at {self.sim_time_s():.3f} s simulated, real-time factor "
                                   f"{self.diag.values['real_time_factor']}, "
                                   f"{self.diag.counters['deadline_misses']} deadline misses")
            return
        self._publish_state()

    def _report(self) -> None:
        wall, t = time.monotonic() - self.wall_start, self.sim_time_s()
        v = self.diag.values
        v['real_time_factor'] = f'{t / wall:.4f}' if wall > 0 else 'nan'
        v['sim_time_s'], v['finished'] = f'{t:.3f}', 'true' if self.finished else 'false'
        v['late_commands'] = str(self.gate.late_commands)
        self.diag.counters.setdefault('deadline_misses', 0)
        latency = self.gate.latency_percentiles_ms()
        if latency:
            v['latency_median_ms'], v['latency_p99_ms'] = f'{latency[0]:.4f}', f'{latency[1]:.4f}'

    def _stamp(self) -> TimeMsg:
        return Time(nanoseconds=int(round(self.sim_time_s() * 1e9))).to_msg()

    def _publish_state(self, expect: bool = True) -> None:
        stamp = self._stamp()
        self.pub_clock.publish(ClockMsg(clock=stamp))
        self.publish_sample(stamp)
        if expect:
            self.gate.expect(stamp_to_ns(stamp.sec, stamp.nanosec), time.monotonic())
        if int(round(self.sim_time_s() * 1000)) % 1000 == 0:
            self._report()
