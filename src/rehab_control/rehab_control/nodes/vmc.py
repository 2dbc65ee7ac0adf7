"""vmc: Virtual Model Control of the LOPES ankles -> /lopes/torque_reference (thesis §2.3.3, App. B).

Per leg, step length (horizontal) and step height (vertical) virtual springs and dampers pull the
ankle towards a reference point relative to the hip: F = K (x_ref - x) + D (v_ref - v),
tau = J^T F on hip and knee flexion (rehab_control.core.vmc with rehab_description's LopesModel,
thesis eq. (B.1)). Each /joint_states sample is answered with a SeaReference in MODE_TORQUE for
<leg>_hip_flexion and <leg>_knee_flexion, stamped lead_s later (as joint_impedance); the other
joints get zero torque from sea_torque_controller. A re-sent state (lockstep start-up) gets the
same SeaReference again (rehab_common.ros.intake).
The App. B bounds at the current posture (step length / height stiffness bounds, N/m, and the
utilisation rho = lambda_max(K_v C_x), <= 1 when J^T K_v J <= K_phi) are reported on /diagnostics.
A parameter set whose springs exceed the bound at the current posture is refused unless
allow_exceed_bound (logged override); if the posture later makes rho > 1 the core scales the
springs by 1/rho (counted as clamped_vmc_stiffness) unless the override is on.
"""
from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState

from rehab_common.ros.diagnostics import DiagnosticsReporter
from rehab_common.ros.intake import JointStateIntake
from rehab_common.ros.main import spin
from rehab_common.ros.params import ParameterTable, ParamSpec
from rehab_common.ros.qos import STREAM_QOS
from rehab_control.core.vmc import VirtualModelController, VmcConfig
from rehab_control.nodes.sea_messages import stamp_msg
from rehab_msgs.msg import SeaReference

LEGS = ('left', 'right')
REPORT_EVERY = 50   # samples between refreshes of the /diagnostics values (formatting costs)
PARAMETERS = (
    ParamSpec('legs', list(LEGS), 'legs given VMC torques (others: zero torque) [-]', read_only=True),
    ParamSpec('lead_s', 0.001, 'reference stamp = state stamp + lead (one control tick) [s]', 0.0, 0.1),
    ParamSpec('step_length_stiffness_n_m', 150.0, 'horizontal virtual spring, thesis §2.3.3 [N/m]', 0.0, 5000.0),
    ParamSpec('step_height_stiffness_n_m', 150.0, 'vertical virtual spring, thesis §2.3.3 [N/m]', 0.0, 5000.0),
    ParamSpec('step_length_damping_n_s_m', 0.0, 'horizontal virtual damper [N*s/m]', 0.0, 500.0),
    ParamSpec('step_height_damping_n_s_m', 0.0, 'vertical virtual damper [N*s/m]', 0.0, 500.0),
    ParamSpec('reference.x_m', 0.0, 'reference ankle x (forward) relative to the hip [m]', -0.8, 0.8),
    ParamSpec('reference.z_m', -0.78, 'reference ankle z (up) relative to the hip [m]', -0.9, 0.0),
    ParamSpec('step_length_scale', 1.0, 'reference scaling about step_length_origin_m [-]', 0.01, 5.0),
    ParamSpec('step_height_scale', 1.0, 'reference scaling about step_height_origin_m [-]', 0.01, 5.0),
    ParamSpec('step_length_origin_m', 0.0, 'ankle x left fixed by the scaling [m]', -0.8, 0.8),
    ParamSpec('step_height_origin_m', -0.80, 'ankle z left fixed by the scaling [m]', -0.9, 0.0),
    ParamSpec('joint_stiffness_limit_nm_rad', 155.0, 'K_phi, hip/knee passivity limit = SEA spring, App. A '
              '[N*m/rad]', 1.0, 2000.0, read_only=True),
    ParamSpec('max_force_n', 300.0, 'clip of each virtual force component, ASSUMED [N]', 1.0, 2000.0,
              read_only=True),
    ParamSpec('gravity_compensation', False, 'add g(q) (App. B: "felt unnatural") [-]'),
    ParamSpec('allow_exceed_bound', False, 'render springs above the App. B bound (logged override) [-]'),
)


def vmc_config(v: Dict[str, Any]) -> VmcConfig:
    """Parameters -> core config (raises ValueError naming the field)."""
    return VmcConfig(**{k: v[k] for k in (
        'step_length_stiffness_n_m', 'step_height_stiffness_n_m', 'step_length_damping_n_s_m',
        'step_height_damping_n_s_m', 'step_length_scale', 'step_height_scale', 'step_length_origin_m',
        'step_height_origin_m', 'joint_stiffness_limit_nm_rad', 'max_force_n', 'gravity_compensation',
        'allow_exceed_bound')})


def bound_problem(controller: VirtualModelController, q: np.ndarray) -> Optional[str]:
    """Why the controller's springs exceed the App. B bound at posture q, or None."""
    c, side = controller.config, controller.side
    jac = controller.model.sagittal_jacobian(q, side)
    rho = controller.utilization(jac)
    if rho <= 1.0:
        return None
    b = controller.model.cartesian_bounds(q, side, c.joint_stiffness_limit_nm_rad)
    length_over = c.step_length_stiffness_n_m / b.step_length_stiffness_bound_n_m
    name = 'step_length_stiffness_n_m' if length_over >= c.step_height_stiffness_n_m / \
        b.step_height_stiffness_bound_n_m else 'step_height_stiffness_n_m'
    return (f'{name}: springs ({c.step_length_stiffness_n_m:g}, {c.step_height_stiffness_n_m:g}) N/m exceed the '
            f'App. B bound of the {side} leg at the current posture (rho = {rho:.3f} > 1; bounds: step length '
            f'{b.step_length_stiffness_bound_n_m:.4g} N/m, step height {b.step_height_stiffness_bound_n_m:.4g} '
            'N/m); set allow_exceed_bound:=true to override')


class VmcNode(Node):
    """Thin adapter: /joint_states -> VirtualModelController per leg -> /lopes/torque_reference."""

    def __init__(self) -> None:
        super().__init__('vmc')
        from rehab_description.lopes_model import LOPES_JOINT_NAMES, LopesModel
        self.diag = DiagnosticsReporter(self)
        self.model = LopesModel()   # rehab_description's lopes.urdf, the one lopes_sim loads
        self.intake = JointStateIntake(LOPES_JOINT_NAMES, self.diag)
        self.q, self.v = self.model.neutral(), np.zeros(self.model.nv)
        self.samples = 0
        self.controllers = {}
        self.params = ParameterTable(self, PARAMETERS, validate=self._check, apply=self._apply)
        self._apply(self.params.values)
        self.pub = self.create_publisher(SeaReference, '/lopes/torque_reference', STREAM_QOS)
        self.create_subscription(JointState, '/joint_states', self._on_joint_state, STREAM_QOS)

    def _controllers(self, v: Dict[str, Any]):
        cfg = vmc_config(v)
        return {leg: VirtualModelController(cfg, self.model, leg) for leg in v['legs']}

    def _check(self, v: Dict[str, Any]) -> Optional[str]:
        if not v['legs'] or any(leg not in LEGS for leg in v['legs']) or len(set(v['legs'])) != len(v['legs']):
            return f"legs: must be distinct entries of {LEGS}, got {list(v['legs'])}"
        try:
            controllers = self._controllers(v)
        except ValueError as err:
            return str(err)
        if v['allow_exceed_bound']:
            return None
        return next((r for r in (bound_problem(c, self.q) for c in controllers.values()) if r), None)

    def _apply(self, v: Dict[str, Any]) -> None:
        self.controllers, self.v_params = self._controllers(v), dict(v)
        self.reference = np.array([v['reference.x_m'], v['reference.z_m']])
        if v['allow_exceed_bound']:
            self.get_logger().warning('OVERRIDE allow_exceed_bound: virtual springs are rendered even above the '
                                      'App. B bound (not passive for every wearer, thesis App. B)')

    def _on_joint_state(self, msg: JointState) -> None:
        stamp = self.intake.accept(msg)
        if stamp is None:
            return
        self.samples += 1
        self.q[:], self.v[:] = self.intake.position, self.intake.velocity
        outputs = {leg: c.step(self.q, self.v, self.reference) for leg, c in self.controllers.items()}
        reference = self._reference(outputs, stamp + int(self.v_params['lead_s'] * 1e9))
        self.intake.answer(stamp, (self.pub, reference))
        self._report(outputs)

    def _reference(self, outputs, stamp_ns: int) -> SeaReference:
        names = [f'{leg}_{j}' for leg in outputs for j in ('hip_flexion', 'knee_flexion')]
        torque = [float(x) for out in outputs.values() for x in out.joint_torque_nm]
        n = len(names)
        msg = SeaReference(name=names, mode=[SeaReference.MODE_TORQUE] * n, torque_nm=torque,
                           angle_ref_rad=[0.0] * n, velocity_ref_rad_s=[0.0] * n, stiffness_nm_rad=[0.0] * n,
                           damping_nm_s_rad=[0.0] * n)
        msg.header.stamp = stamp_msg(self.get_clock().now().to_msg(), stamp_ns)
        return msg

    def _report(self, outputs) -> None:
        for leg, out in outputs.items():
            if out.clamped:
                self.diag.count('clamped_vmc_stiffness')
            if out.force_saturated:
                self.diag.count('clamped_vmc_force')
            if self.samples % REPORT_EVERY == 1:
                b = out.bounds
                self.diag.values.update({
                    f'{leg}.bound_utilization': f'{out.bound_utilization:.4f}',
                    f'{leg}.bound_exceeded': str(out.bound_exceeded).lower(),
                    f'{leg}.step_length_bound_n_m': f'{b.step_length_stiffness_bound_n_m:.6g}',
                    f'{leg}.step_height_bound_n_m': f'{b.step_height_stiffness_bound_n_m:.6g}',
                    f'{leg}.stiffness_applied_n_m': f'{out.stiffness_n_m[0]:.6g}, {out.stiffness_n_m[1]:.6g}',
                    f'{leg}.ankle_m': f'{out.ankle_m[0]:.4f}, {out.ankle_m[1]:.4f}'})


def main(args=None) -> int:
    """ros2 run rehab_control vmc."""
    return spin(VmcNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
