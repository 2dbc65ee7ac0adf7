"""adaptive_oscillator: learns the frequency, offset and amplitude of one joint's movement.

Report eqs. (2.1)-(2.3) and (3.2)-(3.6), in rehab_estimation.core.movement_estimator. Reacts to
each sensor_msgs/JointState on /joint_states and publishes one rehab_msgs/OscillatorState on
/oscillator/state with the same stamp; a re-sent state (lockstep start-up) gets the same message
again (rehab_common.ros.intake). Changing an estimator parameter at run time restarts
learning, as ~/reset does.
"""
from __future__ import annotations

from typing import Any, Dict, Optional

from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from rehab_common.ros.diagnostics import DiagnosticsReporter
from rehab_common.ros.intake import JointStateIntake
from rehab_common.ros.main import spin
from rehab_common.ros.params import ParameterTable, ParamSpec, refused_by
from rehab_common.ros.qos import STREAM_QOS
from rehab_estimation.core.movement_estimator import MovementEstimator, MovementEstimatorConfig
from rehab_msgs.msg import OscillatorState

PARAMETERS = (
    ParamSpec('joint_name', 'knee', 'joint whose angle is the teaching signal', read_only=True),
    ParamSpec('n_oscillators', 1, 'oscillators in the pool (1 = report §3.2.1) [-]', 1, 8, read_only=True),
    ParamSpec('epsilon', 4.0, 'coupling constant epsilon, report eqs. (2.1), (2.3) [1/s]', 0.01, 100.0),
    ParamSpec('mu', 1.0, 'squared limit-cycle radius mu, report eq. (2.1) [-]', 0.01, 100.0),
    ParamSpec('gamma', 8.0, 'radial relaxation gamma, report eq. (2.1) [1/s]', 0.1, 1000.0),
    ParamSpec('eta', 2.0, 'offset/amplitude learning rate, report eqs. (3.2)-(3.3) [1/s]', 0.01, 100.0),
    ParamSpec('initial_frequency_rad_s', 6.283185307179586, 'omega(0) [rad/s]', 0.5, 60.0),
    ParamSpec('frequency_min_rad_s', 0.5, 'lower bound of the learned frequency [rad/s]', 0.01, 60.0),
    ParamSpec('frequency_max_rad_s', 60.0, 'upper bound of the learned frequency [rad/s]', 0.5, 500.0),
    ParamSpec('normalise_by_amplitude', True, 'divide the teaching signal by the learned amplitude'),
    ParamSpec('amplitude_floor_rad', 0.1, 'floor of that normaliser [rad]', 1e-3, 10.0),
)


def estimator_config(v: Dict[str, Any]) -> MovementEstimatorConfig:
    """Parameters → core config (raises ValueError naming the field)."""
    return MovementEstimatorConfig(
        n_oscillators=v['n_oscillators'], epsilon=v['epsilon'], mu=v['mu'], gamma=v['gamma'],
        eta=v['eta'], initial_frequency_rad_s=v['initial_frequency_rad_s'],
        frequency_min_rad_s=v['frequency_min_rad_s'], frequency_max_rad_s=v['frequency_max_rad_s'],
        normalise_by_amplitude=v['normalise_by_amplitude'], amplitude_floor_rad=v['amplitude_floor_rad'])



class AdaptiveOscillatorNode(Node):
    """Thin adapter: JointState → MovementEstimator.step → OscillatorState."""

    def __init__(self) -> None:
        super().__init__('adaptive_oscillator')
        self.params = ParameterTable(self, PARAMETERS, validate=refused_by(estimator_config), apply=self._apply)
        self.estimator = MovementEstimator(estimator_config(self.params.values))
        self.diag = DiagnosticsReporter(self)
        self.intake = JointStateIntake([self.params['joint_name']], self.diag, need_velocity=False)
        self.last_ns: Optional[int] = None   # stamp of the previous estimator step (None: restart)
        self.pub = self.create_publisher(OscillatorState, '/oscillator/state', STREAM_QOS)
        self.create_subscription(JointState, '/joint_states', self._on_joint_state, STREAM_QOS)
        self.create_service(Trigger, '~/reset', self._on_reset)

    def _apply(self, v: Dict[str, Any]) -> None:
        self.estimator = MovementEstimator(estimator_config(v))
        self.last_ns = None
        self.diag.count('restarts')

    def _on_reset(self, _request, response):
        self.estimator.reset()
        self.last_ns = None
        self.diag.count('restarts')
        response.success, response.message = True, 'learning restarted'
        return response

    def _on_joint_state(self, msg: JointState) -> None:
        stamp = self.intake.accept(msg)
        if stamp is None:
            return
        dt = 0.0 if self.last_ns is None else (stamp - self.last_ns) * 1e-9
        self.last_ns = stamp
        e = self.estimator.step(float(self.intake.position[0]), dt)
        out = OscillatorState(
            joint_name=self.params['joint_name'], frequency_rad_s=list(e.frequencies_rad_s),
            amplitude_rad=list(e.amplitudes_rad), offset_rad=e.offset_rad, phase_rad=e.phase_rad,
            estimated_angle_rad=e.angle_rad, estimated_velocity_rad_s=e.velocity_rad_s,
            estimated_acceleration_rad_s2=e.acceleration_rad_s2)
        out.header = msg.header
        self.intake.answer(stamp, (self.pub, out))


def main(args=None) -> int:
    """Entry point (`ros2 run` executable)."""
    return spin(AdaptiveOscillatorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
