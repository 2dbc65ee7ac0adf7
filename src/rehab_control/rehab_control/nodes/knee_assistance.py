"""knee_assistance: off / transparent / assist torque for the knee orthosis (report §4.1, §3.2.2).

Reacts to each /joint_states sample; pairs it with /knee/interaction_force and (assist mode)
/oscillator/state of the same stamp (rehab_common.core.tick_sync), calls the pure core
rehab_control.core.knee_assistance and publishes /knee/command and /knee_assistance/terms.
A stale force stream gives MODE_OFF (zero torque); a stale oscillator drops the assist term.
A re-sent state (lockstep start-up) is answered again with the same two messages; a re-sent
force or oscillator sample of a stamp already held changes nothing.
"""
from __future__ import annotations

from typing import Any, Dict

from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState

from rehab_common.core.boundary import first_non_finite, stamp_to_ns
from rehab_common.core.tick_sync import Tick, TickSync
from rehab_common.ros.diagnostics import DiagnosticsReporter
from rehab_common.ros.intake import JointStateIntake
from rehab_common.ros.main import spin
from rehab_common.ros.params import ParameterTable, ParamSpec, refused_by
from rehab_common.ros.qos import STREAM_QOS
from rehab_control.core.knee_assistance import KneeAssistance
from rehab_control.core.knee_assistance_config import KneeAssistanceConfig
from rehab_msgs.msg import ActuatorCommand, KneeAssistanceTerms, OscillatorState

PARAMETERS = (
    ParamSpec('joint_name', 'knee', 'joint to command', read_only=True),
    ParamSpec('mode', 'off', 'assistance mode', choices=('off', 'transparent', 'assist')),
    ParamSpec('assist_gain', 0.0, 'K of report eq. (3.8), K in [0, 1) [-]', 0.0, 1.0),
    ParamSpec('sync', 'exact', 'input pairing: exact stamps (lockstep) or latest samples (hardware)',
              choices=('exact', 'latest'), read_only=True),
    ParamSpec('input_timeout_s', 0.05, 'force/oscillator older than this is stale [s]', 1e-3, 1.0),
    ParamSpec('torque_limit_nm', 50.0, 'output torque clamp [N*m]', 0.0, 50.0, read_only=True),
    ParamSpec('torque_rate_limit_nm_s', 500.0, 'output torque-rate limit [N*m/s]', 1.0, 1e4, read_only=True),
    ParamSpec('cuff_lever_arm_m', 0.3, 'force sensor lever arm about the knee [m]', 0.01, 1.0, read_only=True),
    ParamSpec('force_kp', 2.0, 'force-loop proportional gain, report §4.1.4 [-]', 0.0, 20.0),
    ParamSpec('force_ki_1_s', 15.0, 'force-loop integral gain [1/s]', 0.0, 1000.0),
    ParamSpec('integrator_limit_nm', 15.0, 'force-loop anti-windup bound [N*m]', 0.0, 50.0),
    ParamSpec('arm.mass_kg', 1.5, 'orthosis arm mass, gravity compensation [kg]', 0.0, 20.0),
    ParamSpec('arm.com_m', 0.2, 'orthosis arm COM distance [m]', 0.0, 1.0),
    ParamSpec('arm.friction_extension_nm', 1.5, 'dry friction compensated in extension [N*m]', 0.0, 10.0),
    ParamSpec('arm.friction_flexion_nm', 1.0, 'dry friction compensated in flexion [N*m]', 0.0, 10.0),
    ParamSpec('wearer.mass_kg', 4.0, 'shank+foot mass m, report eq. (3.7) [kg]', 0.1, 20.0),
    ParamSpec('wearer.com_m', 0.25, 'shank COM distance l, eq. (3.7) [m]', 0.01, 1.0),
    ParamSpec('wearer.inertia_kgm2', 4.0 * 0.5 ** 2 / 3.0, 'shank inertia I about the knee, eq. (3.7) [kg*m^2]',
              1e-3, 5.0),
    ParamSpec('wearer.damping_nms_rad', 0.2, 'knee damping b, eq. (3.7) [N*m*s/rad]', 0.0, 10.0),
)


def controller_config(v: Dict[str, Any]) -> KneeAssistanceConfig:
    """Parameters → core config (raises ValueError naming the field)."""
    return KneeAssistanceConfig(
        torque_limit_nm=v['torque_limit_nm'], torque_rate_limit_nm_s=v['torque_rate_limit_nm_s'],
        cuff_lever_arm_m=v['cuff_lever_arm_m'], force_kp=v['force_kp'], force_ki_1_s=v['force_ki_1_s'],
        integrator_limit_nm=v['integrator_limit_nm'], arm_mass_kg=v['arm.mass_kg'], arm_com_m=v['arm.com_m'],
        friction_extension_nm=v['arm.friction_extension_nm'], friction_flexion_nm=v['arm.friction_flexion_nm'],
        wearer_mass_kg=v['wearer.mass_kg'], wearer_com_m=v['wearer.com_m'],
        wearer_inertia_kgm2=v['wearer.inertia_kgm2'], wearer_damping_nms_rad=v['wearer.damping_nms_rad'],
        assist_gain=v['assist_gain'], mode=v['mode'])



class KneeAssistanceNode(Node):
    """Thin adapter: synchronised samples → KneeAssistance.step → ActuatorCommand."""

    def __init__(self) -> None:
        super().__init__('knee_assistance')
        self.params = ParameterTable(self, PARAMETERS, validate=refused_by(controller_config), apply=self._apply)
        p = self.params
        self.core = KneeAssistance(controller_config(p.values))
        self.joint = p['joint_name']
        self.sync = TickSync(('force', 'oscillator'), exact=p['sync'] == 'exact',
                             timeout_ns=int(p['input_timeout_s'] * 1e9))
        self._apply(p.values)
        self.diag = DiagnosticsReporter(self)
        self.intake = JointStateIntake([self.joint], self.diag)
        self.pub_cmd = self.create_publisher(ActuatorCommand, '/knee/command', STREAM_QOS)
        self.pub_terms = self.create_publisher(KneeAssistanceTerms, '/knee_assistance/terms', STREAM_QOS)
        self.create_subscription(JointState, '/joint_states', self._on_joint_state, STREAM_QOS)
        self.create_subscription(WrenchStamped, '/knee/interaction_force', self._on_force, STREAM_QOS)
        self.create_subscription(OscillatorState, '/oscillator/state', self._on_oscillator, STREAM_QOS)

    def _apply(self, v: Dict[str, Any]) -> None:
        if v['mode'] != self.core.mode:
            self.core.set_mode(v['mode'])
        self.core.set_assist_gain(v['assist_gain'])
        self.core.config = controller_config(v)
        self.sync.timeout_ns = int(v['input_timeout_s'] * 1e9)
        self.sync.required = {'force', 'oscillator'} if v['mode'] == 'assist' else {'force'}

    def _on_joint_state(self, msg: JointState) -> None:
        stamp = self.intake.accept(msg)
        if stamp is None:
            return
        state = (float(self.intake.position[0]), float(self.intake.velocity[0]))
        self._compute(self.sync.push_state(stamp, state))

    def _on_force(self, msg: WrenchStamped) -> None:
        force = msg.wrench.force.x
        if first_non_finite([force]) is not None:
            self.diag.drop('force', 'non-finite force')
            return
        self._compute(self.sync.push_input('force', stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec),
                                           force))

    def _on_oscillator(self, msg: OscillatorState) -> None:
        est = (msg.estimated_angle_rad, msg.estimated_velocity_rad_s, msg.estimated_acceleration_rad_s2)
        if msg.joint_name != self.joint or first_non_finite(est) is not None:
            self.diag.drop('oscillator', f'joint {msg.joint_name!r} or non-finite estimate')
            return
        self._compute(self.sync.push_input(
            'oscillator', stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec), est))

    def _compute(self, ticks: list) -> None:
        for tick in ticks:
            self._command(tick)

    def _command(self, tick: Tick) -> None:
        force, estimate = tick.inputs.get('force'), tick.inputs.get('oscillator')
        terms = KneeAssistanceTerms(mode=self.core.mode)
        terms.oscillator_stale = self.core.mode == 'assist' and estimate is None
        cmd = ActuatorCommand(name=[self.joint], mode=[ActuatorCommand.MODE_OFF], value=[0.0])
        if force is None:
            self.diag.set_safe_state('interaction force stale: zero torque')
            self.core.reset()
        else:
            self.diag.set_safe_state('')
            out = self.core.step(tick.stamp_ns * 1e-9, tick.state[0], tick.state[1], force, estimate)
            if out.clamped or out.rate_limited:
                self.diag.count('clamped_torque' if out.clamped else 'clamped_torque_rate')
            if self.core.mode != 'off':
                cmd.mode, cmd.value = [ActuatorCommand.MODE_TORQUE], [out.torque_nm]
            terms.compensation_torque_nm, terms.force_loop_torque_nm = out.compensation_torque_nm, \
                out.force_loop_torque_nm
            terms.assist_torque_nm, terms.total_torque_nm = out.assist_torque_nm, cmd.value[0]
            terms.clamped, terms.rate_limited = out.clamped, out.rate_limited
        if terms.oscillator_stale:
            self.diag.count('oscillator_stale_ticks')
        stamp = self.get_clock().now().to_msg()
        stamp.sec, stamp.nanosec = divmod(tick.stamp_ns, 1_000_000_000)
        cmd.header.stamp = terms.header.stamp = stamp
        self.intake.answer(tick.stamp_ns, (self.pub_terms, terms), (self.pub_cmd, cmd))


def main(args=None) -> int:
    """Entry point (`ros2 run` executable)."""
    return spin(KneeAssistanceNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
