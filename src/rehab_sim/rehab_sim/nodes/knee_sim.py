"""knee_sim: the knee orthosis and its wearer (report ch. 3-4) in MuJoCo, as a driver would be.

Publishes /clock, /joint_states, /knee/interaction_force and sim/ ground truth each control
tick; applies rehab_msgs/ActuatorCommand from /knee/command. Lockstep or real time: see
rehab_sim.core.step_gate. The physics lives in rehab_sim.core.knee_simulator.
"""
from __future__ import annotations

from typing import Any, Dict, Optional

from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from rehab_common.core.boundary import stamp_to_ns
from rehab_common.ros.main import spin
from rehab_common.ros.params import ParameterTable, ParamSpec
from rehab_common.ros.qos import STREAM_QOS
from rehab_msgs.msg import ActuatorCommand, KneeGroundTruth
from rehab_sim.core.knee_command import command_torque
from rehab_sim.core.knee_movement import MovementConfig
from rehab_sim.core.knee_sim_config import KneeSimConfig
from rehab_sim.core.knee_simulator import KneeSimulator
from rehab_sim.nodes.stepping import SteppedSimulatorNode, stepping_parameters

PARAMETERS = (
    ParamSpec('joint_name', 'knee', 'joint name in JointState and ActuatorCommand', read_only=True),
    *stepping_parameters('zero torque'),
    ParamSpec('seed', 1, 'seed of the force-sensor noise [-]', 0, 2**31 - 1, read_only=True),
    ParamSpec('force_noise_std_n', 0.1, 'interaction-force sensor noise, standard deviation [N]', 0.0, 10.0,
              read_only=True),
    ParamSpec('human.movement', 'sine', 'wearer movement', choices=('sine', 'step', 'multi'), read_only=True),
    ParamSpec('human.frequency_hz', 0.6, 'movement frequency (before the step) [Hz]', 0.05, 3.0, read_only=True),
    ParamSpec('human.amplitude_rad', 0.44, 'movement amplitude [rad]', 0.0, 1.6, read_only=True),
    ParamSpec('human.offset_rad', 0.0, 'movement offset [rad]', -1.0, 1.0, read_only=True),
    ParamSpec('human.step_time_s', 30.0, "movement 'step': time of the frequency step [s]", 0.0, 1e6,
              read_only=True),
    ParamSpec('human.frequency_after_step_hz', 0.3, "movement 'step': frequency after the step [Hz]",
              0.05, 3.0, read_only=True),
    ParamSpec('human.harmonics', [0.3, 0.5, 0.0, 0.1, 1.0, 0.0],
              "movement 'multi': flat (amplitude rad, frequency Hz, phase rad) triples", read_only=True),
)


def build_simulator(v: Dict[str, Any]) -> KneeSimulator:
    """Parameters → simulator (raises ValueError naming the bad field)."""
    flat = list(v['human.harmonics'])
    if len(flat) % 3:
        raise ValueError(f'human.harmonics must hold triples, got {len(flat)} values')
    movement = MovementConfig(
        kind=v['human.movement'], amplitude_rad=v['human.amplitude_rad'],
        frequency_hz=v['human.frequency_hz'], offset_rad=v['human.offset_rad'],
        step_time_s=v['human.step_time_s'], frequency_after_step_hz=v['human.frequency_after_step_hz'],
        harmonics=tuple(tuple(flat[i:i + 3]) for i in range(0, len(flat), 3)))
    config = KneeSimConfig(force_noise_std_n=v['force_noise_std_n'])
    return KneeSimulator(config, movement, seed=v['seed'])


class KneeSimNode(SteppedSimulatorNode):
    """Thin adapter: parameters → KneeSimulator, commands → torque, state → messages."""

    def __init__(self) -> None:
        super().__init__('knee_sim')
        self.params = ParameterTable(self, PARAMETERS, validate=self._check, apply=self.apply_stepping)
        self.sim = build_simulator(self.params.values)
        self.joint = self.params['joint_name']
        self.torque_nm = 0.0
        self.pub_joint = self.create_publisher(JointState, '/joint_states', STREAM_QOS)
        self.pub_force = self.create_publisher(WrenchStamped, '/knee/interaction_force', STREAM_QOS)
        self.pub_truth = self.create_publisher(KneeGroundTruth, '/sim/knee/ground_truth', STREAM_QOS)
        self.create_subscription(ActuatorCommand, '/knee/command', self._on_command, STREAM_QOS)
        self.start_stepping(self.sim.config.timestep_s)

    def _check(self, v: Dict[str, Any]) -> Optional[str]:
        return None if v['command_timeout_s'] > 0 else 'command_timeout_s: must be > 0'

    def _on_command(self, msg: ActuatorCommand) -> None:
        torque, reason = command_torque(msg.name, msg.mode, msg.value, self.joint, self.sim.config.torque_limit_nm)
        if reason:
            self.diag.drop('command', reason)
            return
        if torque.clamped:
            self.diag.count('clamped_commands')
        self.torque_nm = torque.value_nm
        self.command_received(stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec))

    def sim_time_s(self) -> float:
        """Simulated time of the current state [s]."""
        return self.sim.state.time_s

    def step_physics(self, safe: bool) -> None:
        """One control tick holding the commanded torque (zero in the safe state)."""
        self.sim.step(0.0 if safe else self.torque_nm, self.params['control_period_steps'])

    def publish_sample(self, stamp) -> None:
        """Ground truth, interaction force, then the joint state (the controllers' trigger)."""
        s = self.sim.state
        truth = KneeGroundTruth(
            human_torque_nm=s.human_torque_nm, desired_angle_rad=s.desired_angle_rad,
            movement_frequency_rad_s=s.movement_frequency_rad_s, movement_phase_rad=s.movement_phase_rad,
            shank_angle_rad=s.shank_angle_rad, interaction_force_true_n=s.interaction_force_true_n,
            motor_torque_applied_nm=s.motor_torque_applied_nm)
        truth.header.stamp = stamp
        wrench = WrenchStamped()
        wrench.header.stamp, wrench.header.frame_id = stamp, f'{self.joint}_cuff'
        wrench.wrench.force.x = s.interaction_force_n
        js = JointState(name=[self.joint], position=[s.angle_rad], velocity=[s.velocity_rad_s],
                        effort=[s.motor_torque_applied_nm])
        js.header.stamp = stamp
        self.pub_truth.publish(truth)
        self.pub_force.publish(wrench)
        self.pub_joint.publish(js)


def main(args=None) -> int:
    """Entry point (`ros2 run` executable)."""
    return spin(KneeSimNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
