"""lopes_sim: the LOPES exoskeleton (8 SEAs, thesis eq. (2.3), App. A) and a walking wearer, as a driver.

Publishes each control tick: /clock, /joint_states (9 joints; effort = SEA spring torque, 0 for
the passive pelvis_vertical), /lopes/sea_state (rehab_msgs/SeaState), /lopes/interaction_torques
(JointState of the 6 leg joints, effort = cuff torque the wearer applies, Nm; no position or
velocity), /sim/lopes/ground_truth (JointState, leg joints: position = wearer's desired angle,
velocity = desired velocity, effort = voluntary torque; plus the entry 'gait_phase': position =
left-leg gait phase [rad, 0 = left heel strike], velocity = phase rate [rad/s]) and
/sim/lopes/wearer_joint_states (JointState 'wearer_<joint>': the wearer's own joint angles).
Subscribes /lopes/command (rehab_msgs/ActuatorCommand, MODE_MOTOR_VELOCITY or MODE_OFF for all
8 actuated joints, see rehab_sim.core.lopes_command). Lockstep or real time as knee_sim
(rehab_sim.core.step_gate). Physics: rehab_sim.core.lopes_simulator.
"""
from __future__ import annotations

from typing import Any, Dict

from sensor_msgs.msg import JointState

from rehab_common.core.boundary import stamp_to_ns
from rehab_common.ros.main import spin
from rehab_common.ros.params import ParameterTable, ParamSpec, refused_by
from rehab_common.ros.qos import STREAM_QOS
from rehab_msgs.msg import ActuatorCommand, SeaState
from rehab_sim.core.lopes_command import off_command, parse_command
from rehab_sim.core.lopes_sim_config import LopesSimConfig
from rehab_sim.core.lopes_simulator import (
    ACTUATED_JOINT_NAMES,
    EXO_JOINT_NAMES,
    LEG_JOINT_NAMES,
    LopesSimulator,
    wearer_joint,
)
from rehab_sim.nodes.stepping import SteppedSimulatorNode, stepping_parameters

PARAMETERS = (
    ParamSpec('urdf_path', '', "LOPES URDF; '' = rehab_description's lopes.urdf", read_only=True),
    *stepping_parameters('MODE_OFF, zero spring torque'),
    ParamSpec('seed', 1, "seed of the wearer's stride-time variability [-]", 0, 2**31 - 1, read_only=True),
    ParamSpec('restrained', False, 'exoskeleton joints locked at 0 (SEA bandwidth test, thesis §2.4.1)',
              read_only=True),
    ParamSpec('sea.viscous_friction_nms_rad', 4.0, 'motor viscous friction v, thesis §2.4.1 [Nm/(rad/s)]',
              0.0, 100.0, read_only=True),
    ParamSpec('sea.hip_knee_stiffness_nm_rad', 155.07, 'hip/knee spring K = 2 k_s r_d^2, App. A [Nm/rad]',
              1.0, 2000.0, read_only=True),
    ParamSpec('sea.motor_torque_limit_nm', 40.0, 'drive torque saturation, ASSUMED (sea_params) [Nm]',
              0.1, 1000.0, read_only=True),
    ParamSpec('sea.motor_velocity_limit_rad_s', 14.0, 'motor velocity reference limit, ASSUMED [rad/s]',
              0.1, 200.0, read_only=True),
    ParamSpec('sea.drive_p_gain_nms_rad', 5.0, "drive's inner P_i, eq. (2.5), thesis §2.4.1; pelvis x m_A/J_A "
              '[Nm/(rad/s)]', 0.01, 100.0, read_only=True),
    ParamSpec('sea.drive_i_gain_nm_rad', 5.0 / 3.0, "drive's inner I_i, eq. (2.5), §2.4.1: P_i/3; pelvis x m_A/J_A "
              '[Nm/rad]', 0.0, 100.0, read_only=True),
    ParamSpec('sea.drive_velocity_filter_s', 0.0, "drive's motor-velocity filter T_d, eq. (2.7), thesis §2.4.1: "
              '0 = off (LOPES), all 8 SEAs [s]', 0.0, 0.1, read_only=True),
    ParamSpec('sea.coulomb_friction_nm', 0.0, 'SEA-P4 motor-side Coulomb friction, leg SEAs, NOT from the source, '
              '0 = off [Nm]', 0.0, 20.0, read_only=True),
    ParamSpec('sea.static_friction_nm', 0.0, 'SEA-P4 breakaway (stick-slip) level, 0 = the Coulomb level [Nm]',
              0.0, 20.0, read_only=True),
    ParamSpec('sea.backlash_rad', 0.0, 'SEA-P4 total play width motor-spring, leg SEAs, 0 = off [rad]', 0.0, 0.2,
              read_only=True),
    ParamSpec('sea.cable_stiffness_nm_rad', 0.0, 'SEA-P4 Bowden cable in series, leg SEAs, 0 = rigid [Nm/rad]',
              0.0, 1e5, read_only=True),
    ParamSpec('sea.spring_preload_torque_nm', 0.0, 'SEA-P4 spring-pair pretension (beyond: one spring slack, K/2), '
              '0 = never slack [Nm]', 0.0, 1000.0, read_only=True),
    ParamSpec('wearer.enabled', True, 'simulate the wearer (torso, legs, cuffs)', read_only=True),
    ParamSpec('wearer.mass_kg', 75.0, 'wearer body mass [kg]', 30.0, 150.0, read_only=True),
    ParamSpec('wearer.walking_speed_m_s', 0.8333, 'treadmill walking speed, 0 = standing [m/s]', 0.0, 2.0),
    ParamSpec('wearer.weakness_left', 0.0, 'left-leg weakness, 0 healthy .. 1 paralysed [-]', 0.0, 1.0),
    ParamSpec('wearer.weakness_right', 0.0, 'right-leg weakness, 0 healthy .. 1 paralysed [-]', 0.0, 1.0),
    ParamSpec('wearer.stride_time_cv', 0.02, 'stride-time coefficient of variation [-]', 0.0, 0.2, read_only=True),
    ParamSpec('wearer.body_weight_support', 1.0, 'share of the vertically moving weight carried [-]',
              0.0, 1.0, read_only=True),
)


#: parameter -> LopesSimConfig field
CONFIG_FIELDS = {
    'restrained': 'restrained', 'sea.viscous_friction_nms_rad': 'viscous_friction_nms_rad',
    'sea.hip_knee_stiffness_nm_rad': 'hip_knee_stiffness_nm_rad', 'sea.motor_torque_limit_nm': 'motor_torque_limit_nm',
    'sea.motor_velocity_limit_rad_s': 'motor_velocity_limit_rad_s', 'sea.drive_p_gain_nms_rad': 'drive_p_nms_rad',
    'sea.drive_i_gain_nm_rad': 'drive_i_nm_rad', 'sea.drive_velocity_filter_s': 'drive_velocity_filter_s',
    'sea.coulomb_friction_nm': 'coulomb_friction_nm',
    'sea.static_friction_nm': 'static_friction_nm', 'sea.backlash_rad': 'backlash_rad',
    'sea.cable_stiffness_nm_rad': 'cable_stiffness_nm_rad', 'sea.spring_preload_torque_nm': 'spring_preload_torque_nm',
    'wearer.enabled': 'wearer_enabled', 'wearer.mass_kg': 'wearer_mass_kg',
    'wearer.walking_speed_m_s': 'walking_speed_m_s', 'wearer.weakness_left': 'weakness_left',
    'wearer.weakness_right': 'weakness_right', 'wearer.stride_time_cv': 'stride_time_cv',
    'wearer.body_weight_support': 'bws_fraction'}


def build_config(v: Dict[str, Any]) -> LopesSimConfig:
    """Parameters -> simulator config; raises ValueError '<parameter>: <why>'."""
    try:
        return LopesSimConfig(**{f: v[name] for name, f in CONFIG_FIELDS.items()})
    except ValueError as err:
        text = str(err)
        name = next((n for n, f in CONFIG_FIELDS.items() if text.startswith(f + ' ')), None)
        raise ValueError(f'{name}: {text[len(CONFIG_FIELDS[name]) + 1:]}' if name else text) from None


def resolve_urdf(path: str) -> str:
    """'' -> rehab_description's URDF; a missing description is a start-up error (ValueError)."""
    if path:
        return path
    try:
        from rehab_description import urdf_path
        return urdf_path()
    except (ImportError, FileNotFoundError) as err:
        raise ValueError(f'urdf_path: not set and rehab_description has none ({err})') from None


class LopesSimNode(SteppedSimulatorNode):
    """Thin adapter: parameters -> LopesSimulator, commands -> drive references, state -> messages."""

    safe_state_text = 'command stream stale: MODE_OFF (zero spring torque)'

    def __init__(self) -> None:
        super().__init__('lopes_sim')
        self.params = ParameterTable(self, PARAMETERS, validate=refused_by(build_config), apply=self._apply)
        p = self.params
        self.sim = LopesSimulator(build_config(p.values), resolve_urdf(p['urdf_path']), seed=p['seed'])
        self.command = off_command(8)
        self.pub_joint = self.create_publisher(JointState, '/joint_states', STREAM_QOS)
        self.pub_sea = self.create_publisher(SeaState, '/lopes/sea_state', STREAM_QOS)
        self.pub_cuff = self.create_publisher(JointState, '/lopes/interaction_torques', STREAM_QOS)
        self.pub_truth = self.create_publisher(JointState, '/sim/lopes/ground_truth', STREAM_QOS)
        self.pub_wearer = self.create_publisher(JointState, '/sim/lopes/wearer_joint_states', STREAM_QOS)
        self.create_subscription(ActuatorCommand, '/lopes/command', self._on_command, STREAM_QOS)
        self.start_stepping(self.sim.config.timestep_s)

    def _apply(self, v: Dict[str, Any]) -> None:
        self.sim.set_wearer(v['wearer.walking_speed_m_s'], v['wearer.weakness_left'], v['wearer.weakness_right'])
        self.apply_stepping(v)

    def _on_command(self, msg: ActuatorCommand) -> None:
        command, reason = parse_command(msg.name, msg.mode, msg.value, ACTUATED_JOINT_NAMES,
                                        self.sim.velocity_limit_rad_s)
        if reason:
            self.diag.drop('command', reason)
            return
        if command.clamped:
            self.diag.count('clamped_motor_velocity')
        self.command = command
        self.command_received(stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec))

    def sim_time_s(self) -> float:
        """Simulated time of the current state [s]."""
        return self.sim.state.time_s

    def step_physics(self, safe: bool) -> None:
        """One control tick with the last drive references (MODE_OFF in the safe state)."""
        self.sim.step(off_command(8) if safe else self.command, self.params['control_period_steps'])
        if self.sim.state.saturated_ticks:
            self.diag.count('clamped_motor_torque', self.sim.state.saturated_ticks)

    def publish_sample(self, stamp) -> None:
        """SEA state, cuff torques, ground truth, wearer joints, then the joint state (the trigger)."""
        s = self.sim.state
        sea = SeaState(name=list(ACTUATED_JOINT_NAMES), motor_angle_rad=s.motor_angle_rad.tolist(),
                       motor_velocity_rad_s=s.motor_velocity_rad_s.tolist(),
                       spring_deflection_rad=s.spring_deflection_rad.tolist(),
                       spring_torque_nm=s.spring_torque_nm.tolist(), motor_torque_nm=s.motor_torque_nm.tolist(),
                       motor_velocity_ref_rad_s=s.motor_velocity_ref_rad_s.tolist())
        cuff = JointState(name=list(LEG_JOINT_NAMES), effort=s.cuff_torque_nm.tolist())
        truth = JointState(name=list(LEG_JOINT_NAMES) + ['gait_phase'],
                           position=s.desired_position_rad.tolist() + [s.gait_phase_rad],
                           velocity=s.desired_velocity_rad_s.tolist() + [s.gait_frequency_rad_s],
                           effort=s.voluntary_torque_nm.tolist() + [0.0])
        wearer = JointState(name=[wearer_joint(j) for j in LEG_JOINT_NAMES],
                            position=s.wearer_position_rad.tolist(), velocity=s.wearer_velocity_rad_s.tolist())
        for msg, pub in ((sea, self.pub_sea), (cuff, self.pub_cuff), (truth, self.pub_truth),
                         (wearer, self.pub_wearer)):
            msg.header.stamp = stamp
            pub.publish(msg)
        js = JointState(name=list(EXO_JOINT_NAMES), position=s.joint_position.tolist(),
                        velocity=s.joint_velocity.tolist(), effort=s.joint_effort.tolist())
        js.header.stamp = stamp
        self.pub_joint.publish(js)


def main(args=None) -> int:
    """Entry point (`ros2 run` executable)."""
    return spin(LopesSimNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
