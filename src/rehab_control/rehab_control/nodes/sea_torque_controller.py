"""sea_torque_controller: cascaded SEA spring-torque loop for the 8 LOPES joints at 1 kHz.

Implements thesis eq. (2.5)-(2.6) (outer PI(D) on spring torque -> motor-velocity reference;
the inner PI velocity loop of eq. (2.7) runs in the drive) via rehab_control.core.sea_controller.
Reacts to each /joint_states sample, pairs it with /lopes/sea_state of the same stamp
(TickSync), takes the newest /lopes/torque_reference stamped at or before it (or, with
reference_sync:=exact, waits for the one with the same stamp: lockstep with a reference node
that answers each state, so a session repeats exactly), publishes
/lopes/command (MODE_MOTOR_VELOCITY) stamped with the state stamp and echoes the applied
reference on ~/applied_reference. A re-sent state (lockstep start-up) is answered again with the
same messages (rehab_common.ros.intake); a re-sent SEA state or reference changes nothing.
Stale reference -> zero torque; stale SEA state -> MODE_OFF; a joint outside its range of
motion latches the zero-torque safe state (~/clear_faults).
Gain sets are refused on set unless passive (thesis §2.2.2), see core.sea_gain_check.
"""
from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from rehab_common.core.boundary import stamp_to_ns
from rehab_common.core.tick_sync import TickSync
from rehab_common.ros.diagnostics import DiagnosticsReporter
from rehab_common.ros.intake import JointStateIntake
from rehab_common.ros.main import spin
from rehab_common.ros.params import ParameterTable
from rehab_common.ros.qos import STREAM_QOS
from rehab_control.core.sea_controller import SeaTorqueController
from rehab_control.nodes.sea_controller_params import (
    PARAMETERS,
    config_problem,
    controller_config,
    gain_check,
    timeouts_ns,
)
from rehab_control.nodes.sea_messages import SeaStateMapper, parse_reference, reference_msg, stamp_msg
from rehab_msgs.msg import ActuatorCommand, SeaReference, SeaState


class SeaTorqueControllerNode(Node):
    """Thin adapter: paired samples -> SeaTorqueController.step -> ActuatorCommand."""

    def __init__(self) -> None:
        super().__init__('sea_torque_controller')
        self.diag = DiagnosticsReporter(self)
        self.params = ParameterTable(self, PARAMETERS, validate=config_problem, apply=self._apply)
        p = self.params
        self.joints = list(p['joint_names'])
        self.core = SeaTorqueController(controller_config(p.values), len(self.joints))
        self.intake, self.sea_map = JointStateIntake(self.joints, self.diag), SeaStateMapper(self.joints)
        timeouts = timeouts_ns(p.values)
        if p['reference_sync'] == 'exact':  # one exact tick of state, SEA state and reference
            self.sync, self.ref_sync = TickSync(('sea', 'reference'), exact=True, timeout_ns=timeouts), None
        else:
            self.sync = TickSync(('sea',), exact=p['sync'] == 'exact', timeout_ns={'sea': timeouts['sea']})
            self.ref_sync = TickSync(('reference',), exact=False, timeout_ns={'reference': timeouts['reference']})
        self._apply(p.values)
        self.last_ns, self.had_reference = -1, False
        self.pub_cmd = self.create_publisher(ActuatorCommand, '/lopes/command', STREAM_QOS)
        self.pub_applied = self.create_publisher(SeaReference, '~/applied_reference', STREAM_QOS)
        self.create_subscription(JointState, '/joint_states', self._on_joint_state, STREAM_QOS)
        self.create_subscription(SeaState, '/lopes/sea_state', self._on_sea_state, STREAM_QOS)
        self.create_subscription(SeaReference, '/lopes/torque_reference', self._on_reference, STREAM_QOS)
        self.create_service(Trigger, '~/clear_faults', self._on_clear_faults)

    def _apply(self, v: Dict[str, Any]) -> None:
        if hasattr(self, 'core'):
            faults = self.core.output.fault.copy()
            self.core = SeaTorqueController(controller_config(v), len(self.joints))  # fresh states
            self.core.output.fault[:] = faults   # a latched fault survives a gain change
            self.core._fault[:] = faults
            timeouts = timeouts_ns(v)
            for sync in (self.sync, self.ref_sync):
                if sync is not None:
                    sync.timeout_ns = {name: timeouts[name] for name in sync.required}
        check = gain_check(v)
        self.diag.values.update(passive=str(check.passive).lower(), passivity=check.reason or 'passive')
        if not check.passive:
            self.get_logger().warning('OVERRIDE allow_non_passive: running a NON-PASSIVE gain set '
                                      f'(thesis §2.5): {check.reason}')

    def _on_clear_faults(self, _request, response):
        self.core.clear_faults()
        self.diag.set_safe_state('')
        response.success, response.message = True, 'faults cleared'
        return response

    def _on_joint_state(self, msg: JointState) -> None:
        stamp = self.intake.accept(msg)
        if stamp is None:
            return
        state = (self.intake.position.copy(), self.intake.velocity.copy())
        self._run(self.sync.push_state(stamp, state))

    def _on_sea_state(self, msg: SeaState) -> None:
        reason = self.sea_map.map(msg)
        if reason:
            self.diag.drop('sea_state', reason)
            return
        stamp = stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)
        self._run(self.sync.push_input('sea', stamp, self.sea_map.spring_torque.copy()))

    def _on_reference(self, msg: SeaReference) -> None:
        ref, reason = parse_reference(msg, self.joints)
        if reason:
            self.diag.drop('reference', reason)
            return
        stamp = stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)
        if self.ref_sync is None:
            self._run(self.sync.push_input('reference', stamp, ref))
        else:
            self.ref_sync.push_input('reference', stamp, ref)

    def _run(self, ticks) -> None:
        for tick in ticks:
            ref = (tick.inputs['reference'] if self.ref_sync is None
                   else self.ref_sync.push_state(tick.stamp_ns, None)[0].inputs['reference'])
            self._command(tick.stamp_ns, tick.state, tick.inputs['sea'], ref)

    def _command(self, stamp_ns: int, state, spring_torque: Optional[np.ndarray], ref) -> None:
        dt = min(max((stamp_ns - self.last_ns) * 1e-9, 1e-6), self.core.config.max_dt_s) \
            if self.last_ns >= 0 else self.core.config.period_s
        self.last_ns = stamp_ns
        cmd = ActuatorCommand(name=self.joints, mode=[ActuatorCommand.MODE_OFF] * len(self.joints),
                              value=[0.0] * len(self.joints))
        cmd.header.stamp = stamp_msg(self.get_clock().now().to_msg(), stamp_ns)
        if spring_torque is None:
            self.diag.set_safe_state('SEA state stale: MODE_OFF')
            self.core.reset()
            self.intake.answer(stamp_ns, (self.pub_cmd, cmd))
            return
        self._note_reference(ref is not None)
        out = self.core.step(dt, spring_torque, state[0], state[1], *(ref or (np.zeros(len(self.joints), int),)))
        self._report(out)
        cmd.mode = [ActuatorCommand.MODE_MOTOR_VELOCITY] * len(self.joints)
        cmd.value = out.motor_velocity_ref_rad_s.tolist()
        self.intake.answer(stamp_ns, (self.pub_cmd, cmd),
                           (self.pub_applied, reference_msg(cmd.header.stamp, self.joints, out, ref)))

    def _note_reference(self, fresh: bool) -> None:
        self.had_reference |= fresh
        self.diag.values['reference'] = 'fresh' if fresh else ('stale: zero torque' if self.had_reference
                                                                 else 'none: zero torque')
        if not fresh and self.had_reference:
            self.diag.count('reference_stale_ticks')

    def _report(self, out) -> None:
        for key, flags in (('clamped_torque_ref', out.torque_ref_clamped), ('clamped_motor_velocity',
                           out.velocity_clamped), ('clamped_gain', out.gain_clamped),
                           ('dropped_nonfinite_input', out.nonfinite_input)):
            if flags.any():
                self.diag.count(key)
        if out.fault.any():
            bad = [j for j, f in zip(self.joints, out.rom_violation) if f]
            self.diag.set_safe_state('fault latched (range of motion or non-finite' +
                                     (f': {", ".join(bad)}' if bad else '') + '): zero torque; call ~/clear_faults')
        else:
            self.diag.set_safe_state('')


def main(args=None) -> int:
    """Entry point (`ros2 run` executable)."""
    return spin(SeaTorqueControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
