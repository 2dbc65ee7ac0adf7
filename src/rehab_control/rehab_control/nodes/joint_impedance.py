"""joint_impedance: the reference generator for sea_torque_controller (/lopes/torque_reference).

Modes: 'zero_torque' (transparent, thesis SEA-C5), 'impedance' (tau_L,ref = P (phi_ref - phi)
+ D (dphi_ref - dphi) about a 'hold' / 'sine' / 'step' trajectory, thesis Fig. 2.4) and
'torque_multisine' (torque-mode excitation for the force-loop frequency response, thesis
§2.4.1). Answers each /joint_states sample with a reference stamped lead_s later (so that in
lockstep it is in before the controller needs it); a re-sent state gets the same reference
again (rehab_common.ros.intake). In 'impedance' mode the stiffness P is
checked with the gains of the loop it runs in (thesis §2.3.2, (2.20)-(2.22)); a non-passive
set is refused with the violation frequency and size unless allow_non_passive (logged).
"""
from __future__ import annotations

from typing import Any, Dict, Optional

from rclpy.node import Node
from sensor_msgs.msg import JointState

from rehab_common.ros.diagnostics import DiagnosticsReporter
from rehab_common.ros.intake import JointStateIntake
from rehab_common.ros.main import spin
from rehab_common.ros.params import ParameterTable, ParamSpec
from rehab_common.ros.qos import STREAM_QOS
from rehab_control.core.sea_gain_check import check_gains
from rehab_control.core.sea_reference import (
    TRAJECTORIES,
    MultisineConfig,
    TrajectoryConfig,
    multisine_torque,
    trajectory,
)
from rehab_control.nodes.sea_controller_params import PARAMETERS as CONTROLLER_PARAMETERS
from rehab_control.nodes.sea_controller_params import gains_of
from rehab_control.nodes.sea_messages import LOPES_JOINTS, stamp_msg
from rehab_msgs.msg import SeaReference

MODES = {'zero_torque': SeaReference.MODE_ZERO_TORQUE, 'impedance': SeaReference.MODE_IMPEDANCE,
         'torque_multisine': SeaReference.MODE_TORQUE}
_LOOP = ('gains.', 'drive.', 'plant.', 'allow_non_passive')   # same rows as the controller's
PARAMETERS = (
    ParamSpec('joints', list(LOPES_JOINTS[2:]), 'joints given the reference (others: zero torque) [-]',
              read_only=True),
    ParamSpec('mode', 'zero_torque', 'reference mode', choices=tuple(MODES)),
    ParamSpec('lead_s', 0.001, 'reference stamp = state stamp + lead (one control tick) [s]', 0.0, 0.1),
    ParamSpec('stiffness_nm_rad', 100.0, 'virtual stiffness P, thesis Fig. 2.4 / (2.22) [N*m/rad]', 0.0, 2000.0),
    ParamSpec('damping_nm_s_rad', 0.0, 'virtual damping D (not in the passivity model) [N*m*s/rad]', 0.0, 50.0),
    ParamSpec('trajectory.kind', 'hold', 'impedance reference about the first posture', choices=TRAJECTORIES),
    ParamSpec('trajectory.offset_rad', 0.0, 'offset added to the held posture [rad]', -1.0, 1.0),
    ParamSpec('trajectory.amplitude_rad', 0.0, 'sine amplitude or step size [rad]', -1.0, 1.0),
    ParamSpec('trajectory.frequency_hz', 0.5, 'sine frequency [Hz]', 0.01, 10.0),
    ParamSpec('trajectory.step_time_s', 0.5, 'step time (sim time since the first state) [s]', 0.0, 1e6),
    ParamSpec('multisine.amplitude_nm', 0.3, 'torque amplitude per component [N*m]', 0.0, 10.0),
    ParamSpec('multisine.f_min_hz', 1.0, 'lowest excited frequency [Hz]', 0.01, 500.0),
    ParamSpec('multisine.f_max_hz', 30.0, 'highest excited frequency [Hz]', 0.01, 500.0),
    ParamSpec('multisine.period_s', 1.0, 'multisine period; lines at k/period [s]', 0.01, 100.0),
) + tuple(spec for spec in CONTROLLER_PARAMETERS if spec.name.startswith(_LOOP))


def signals(v: Dict[str, Any]):
    """Parameters -> (TrajectoryConfig, MultisineConfig); raises ValueError naming the field."""
    return (TrajectoryConfig(v['trajectory.kind'], v['trajectory.offset_rad'], v['trajectory.amplitude_rad'],
                             v['trajectory.frequency_hz'], v['trajectory.step_time_s']),
            MultisineConfig(v['multisine.amplitude_nm'], v['multisine.f_min_hz'], v['multisine.f_max_hz'],
                            v['multisine.period_s']))


def stiffness_check(v: Dict[str, Any]):
    """Passivity verdict of the rendered stiffness with these gains (thesis §2.3.2)."""
    return check_gains(gains_of(v), v['plant.spring_stiffness_nm_rad'], v['plant.motor_inertia_kg_m2'],
                       v['plant.friction_nm_s_rad'], v['stiffness_nm_rad'], v['allow_non_passive'])


def config_problem(v: Dict[str, Any]) -> Optional[str]:
    """Why the parameter set is refused, or None; passivity is checked in 'impedance' mode."""
    try:
        signals(v)
        if v['mode'] != 'impedance':
            return None
        check = stiffness_check(v)
    except ValueError as err:
        return str(err)
    return None if check.accepted else ('stiffness_nm_rad: not passive (set allow_non_passive:=true to '
                                        'override): ' + check.reason)


class JointImpedanceNode(Node):
    """Thin adapter: /joint_states -> reference per mode -> /lopes/torque_reference."""

    def __init__(self) -> None:
        super().__init__('joint_impedance')
        self.diag = DiagnosticsReporter(self)
        self.params = ParameterTable(self, PARAMETERS, validate=config_problem, apply=self._apply)
        self.joints = list(self.params['joints'])
        self.intake = JointStateIntake(self.joints, self.diag)
        self.hold, self.t0_ns = None, None
        self._apply(self.params.values)
        self.pub = self.create_publisher(SeaReference, '/lopes/torque_reference', STREAM_QOS)
        self.create_subscription(JointState, '/joint_states', self._on_joint_state, STREAM_QOS)

    def _apply(self, v: Dict[str, Any]) -> None:
        self.trajectory, self.multisine = signals(v)
        self.v = dict(v)
        check = stiffness_check(v) if v['mode'] == 'impedance' else None
        bound = check.stiffness_bound_nm_rad if check else None
        self.diag.values.update(mode=v['mode'], passive='n/a' if check is None else str(check.passive).lower(),
                                stiffness_bound_nm_rad='n/a' if bound is None else f'{bound:.6g}')
        if check is not None and not check.passive:
            self.get_logger().warning('OVERRIDE allow_non_passive: rendering a NON-PASSIVE stiffness '
                                      f"{v['stiffness_nm_rad']} Nm/rad (thesis §2.5): {check.reason}")

    def _on_joint_state(self, msg: JointState) -> None:
        stamp = self.intake.accept(msg)
        if stamp is None:
            return
        if self.hold is None:
            self.hold, self.t0_ns = self.intake.position.copy(), stamp
        self.intake.answer(stamp, (self.pub, self._reference(stamp + int(self.v['lead_s'] * 1e9))))

    def _reference(self, stamp_ns: int) -> SeaReference:
        n, v, t = len(self.joints), self.v, (stamp_ns - self.t0_ns) * 1e-9
        msg = SeaReference(name=self.joints, mode=[MODES[v['mode']]] * n, torque_nm=[0.0] * n,
                           angle_ref_rad=self.hold.tolist(), velocity_ref_rad_s=[0.0] * n,
                           stiffness_nm_rad=[0.0] * n, damping_nm_s_rad=[0.0] * n)
        if v['mode'] == 'impedance':
            dq, dqd = trajectory(self.trajectory, t)
            msg.angle_ref_rad = (self.hold + dq).tolist()
            msg.velocity_ref_rad_s = [dqd] * n
            msg.stiffness_nm_rad, msg.damping_nm_s_rad = [v['stiffness_nm_rad']] * n, [v['damping_nm_s_rad']] * n
        elif v['mode'] == 'torque_multisine':
            msg.torque_nm = [multisine_torque(self.multisine, t)] * n
        msg.header.stamp = stamp_msg(self.get_clock().now().to_msg(), stamp_ns)
        return msg


def main(args=None) -> int:
    """Entry point (`ros2 run` executable)."""
    return spin(JointImpedanceNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
