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
from rehab_common.ros.params import ParameterTable, ParamSpec
from rehab_common.ros.qos import STREAM_QOS
from rehab_control.core.sea_controller import SeaTorqueController, lopes_controller_config
from rehab_control.core.sea_gain_check import check_gains
from rehab_control.core.sea_linear import CascadeGains
from rehab_control.nodes.sea_messages import LOPES_JOINTS, SeaStateMapper, parse_reference, reference_msg, stamp_msg
from rehab_msgs.msg import ActuatorCommand, SeaReference, SeaState

PELVIS_P_O_SCALE = 155.0 / 7960.0   # pelvis P_o = rotary P_o * K_rot/K_pelvis (assumed, core doc)
PARAMETERS = (
    ParamSpec('joint_names', list(LOPES_JOINTS), 'actuated joints, sea_params order [-]', read_only=True),
    ParamSpec('sync', 'exact', 'state/SEA-state pairing: exact stamps (lockstep) or latest',
              choices=('exact', 'latest'), read_only=True),
    ParamSpec('reference_sync', 'latest', 'reference pairing: exact stamp (lockstep, a reference per state; '
              'needs sync exact) or latest at or before the state', choices=('exact', 'latest'), read_only=True),
    ParamSpec('sea_state_timeout_s', 0.05, 'SEA state older than this is stale -> MODE_OFF [s]', 1e-3, 1.0),
    ParamSpec('reference_timeout_s', 0.05, 'reference older than this -> zero torque [s]', 1e-3, 10.0),
    ParamSpec('gains.p_o', 0.8, 'outer P_o of eq. (2.5), rotary joints [(rad/s)/(N*m)]', 0.0, 10.0),
    ParamSpec('gains.i_o', 0.8 / 3.0, 'outer I_o of eq. (2.5), thesis §2.4.1: P_o/3 [(rad/s)/(N*m*s)]', 0.0, 10.0),
    ParamSpec('gains.d_o', 0.0, 'outer D_o of eq. (2.5) [rad/(N*m)]', 0.0, 1.0),
    ParamSpec('gains.t_s', 0.005, 'D_o filter time constant T of eq. (2.5) [s]', 0.0, 1.0),
    ParamSpec('drive.p_i', 5.0, "drive's inner P_i of eq. (2.5), for the passivity check [N*m*s/rad]", 0.0, 100.0),
    ParamSpec('drive.i_i', 5.0 / 3.0, "drive's inner I_i of eq. (2.5), for the check [N*m/rad]", 0.0, 100.0),
    ParamSpec('drive.td_s', 0.0, 'motor-velocity filter T_d of eq. (2.7), for the check [s]', 0.0, 1.0),
    ParamSpec('plant.spring_stiffness_nm_rad', [155.0, 252.7], 'K values checked, Table A.2 [N*m/rad]',
              read_only=True),
    ParamSpec('plant.motor_inertia_kg_m2', 0.13, 'J_A of eq. (2.3), Table A.2 [kg*m^2]', 1e-4, 10.0, read_only=True),
    ParamSpec('plant.friction_nm_s_rad', 0.0, 'motor friction v assumed by the check (0 = worst) [N*m*s/rad]',
              0.0, 100.0),
    ParamSpec('max_stiffness_nm_rad', 155.0, 'impedance P clamp, hip/knee (= K, LOPES-6; others scaled) '
              '[N*m/rad]', 0.0, 2000.0, read_only=True),
    ParamSpec('allow_non_passive', False, 'accept non-passive gains (logged override, thesis §2.5) [-]'),
    ParamSpec('torque_ref_limit_nm', 40.0, '|tau_L,ref| clamp, rotary joints (assumed) [N*m]', 0.1, 200.0,
              read_only=True),
    ParamSpec('motor_velocity_limit_rad_s', 14.0, '|w_A,ref| clamp, rotary joints (assumed) [rad/s]', 0.1, 100.0,
              read_only=True),
)


def _timeouts_ns(v: Dict[str, Any]) -> Dict[str, int]:
    return {'sea': int(v['sea_state_timeout_s'] * 1e9), 'reference': int(v['reference_timeout_s'] * 1e9)}


def gains_of(v: Dict[str, Any]) -> CascadeGains:
    """Parameters -> the cascade gains of eq. (2.5) checked for passivity."""
    return CascadeGains(p_i=v['drive.p_i'], i_i=v['drive.i_i'], p_o=v['gains.p_o'], i_o=v['gains.i_o'],
                        d_o=v['gains.d_o'], t_s=v['gains.t_s'], td_s=v['drive.td_s'])


def controller_config(v: Dict[str, Any]):
    """Parameters -> SeaControllerConfig (pelvis gains and limits scaled as in the core)."""
    if list(v['joint_names']) != list(LOPES_JOINTS):
        raise ValueError(f"joint_names: must be {list(LOPES_JOINTS)}, got {list(v['joint_names'])}")
    s = PELVIS_P_O_SCALE
    t_scale = v['torque_ref_limit_nm'] / 40.0
    w_scale = v['motor_velocity_limit_rad_s'] / 14.0
    base = lopes_controller_config()
    return lopes_controller_config(
        p_o_rad_s_per_nm=(v['gains.p_o'] * s,) * 2 + (v['gains.p_o'],) * 6,
        i_o_rad_s_per_nm_s=(v['gains.i_o'] * s,) * 2 + (v['gains.i_o'],) * 6,
        d_o_rad_per_nm=(v['gains.d_o'] * s,) * 2 + (v['gains.d_o'],) * 6, d_filter_s=v['gains.t_s'],
        max_stiffness_nm_per_rad=tuple(v['max_stiffness_nm_rad'] / 155.0 * x for x in base.max_stiffness_nm_per_rad),
        torque_ref_limit_nm=tuple(t_scale * x for x in base.torque_ref_limit_nm),
        motor_velocity_limit_rad_s=tuple(w_scale * x for x in base.motor_velocity_limit_rad_s))


def gain_check(v: Dict[str, Any]):
    """Passivity verdict of the force loop with these gains (thesis §2.2.2)."""
    return check_gains(gains_of(v), v['plant.spring_stiffness_nm_rad'], v['plant.motor_inertia_kg_m2'],
                       v['plant.friction_nm_s_rad'], None, v['allow_non_passive'])


def config_problem(v: Dict[str, Any]) -> Optional[str]:
    """Why the parameter set is refused (range, config rules, passivity), or None."""
    if v['reference_sync'] == 'exact' and v['sync'] != 'exact':
        return 'reference_sync: exact pairing needs sync:=exact'
    try:
        controller_config(v)
        check = gain_check(v)
    except ValueError as err:
        return str(err)
    return None if check.accepted else ('gains: not passive (set allow_non_passive:=true to override): '
                                        + check.reason)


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
        timeouts = _timeouts_ns(p.values)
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
            timeouts = _timeouts_ns(v)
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
