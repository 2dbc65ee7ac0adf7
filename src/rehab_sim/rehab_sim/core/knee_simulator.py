"""MuJoCo simulator of the 1-DoF knee orthosis coupled to a wearer's shank.

Implements the shank pendulum of report §3.1, I th'' = -m g l sin th - b th' + u,
driven by the wearer PID of report eq. (3.1), coupled through a cuff to the orthosis
arm of report ch. 1.2 (reflected motor + harmonic-drive inertia, Appendix [6]).

Sign convention (shared with rehab_control.core.knee_assistance): theta = 0 with the
shank hanging down, theta > 0 is knee extension (forward swing); torques > 0 act towards
+theta. The interaction force F > 0 when the wearer pushes the orthosis towards +theta:
F = [k (th_s - th_a) + c (th_s' - th_a')] / l_cuff.

Model: two hinge joints on the same axis (arm and shank), one MjModel/MjData, timestep
1 ms, Euler integrator (semi-implicit; 'implicitfast' adds h*D of the cuff damper to the
mass matrix, which lengthened the free-pendulum period by 0.7 % at 1 ms). The cuff is a fixed
tendon (coef +1 arm, -1 shank) with stiffness and damping. Gravity acts on both bodies; the reflected inertia is the arm
joint's armature. Motor torque (saturated, speed-derated, see knee_sim_config) and the
direction-dependent dry friction go into qfrc_applied of the arm; the wearer torque into
qfrc_applied of the shank. Because the wearer PID and the friction depend on the state
at every millisecond, step() calls mj_step once per timestep (n_steps loop) instead of
mj_step(nstep=k) with a frozen input.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional

import mujoco
import numpy as np

from .knee_movement import DesiredMovement, MovementConfig
from .knee_sim_config import KneeSimConfig


@dataclass
class KneeSimState:
    """Simulator state, updated in place after every step (read it, copy to keep)."""

    time_s: float = 0.0                    # simulation time, s
    angle_rad: float = 0.0                 # orthosis joint angle (encoder), rad
    velocity_rad_s: float = 0.0            # orthosis joint velocity, rad/s
    shank_angle_rad: float = 0.0           # wearer shank angle, rad
    shank_velocity_rad_s: float = 0.0      # wearer shank velocity, rad/s
    interaction_force_n: float = 0.0       # measured cuff force (with noise), N
    interaction_force_true_n: float = 0.0  # true cuff force, N
    human_torque_nm: float = 0.0           # wearer voluntary torque applied last step, N m
    motor_torque_applied_nm: float = 0.0   # motor torque after saturation/derating, N m
    friction_torque_nm: float = 0.0        # dry friction torque on the arm last step, N m
    desired_angle_rad: float = 0.0         # wearer's desired angle theta_d, rad
    desired_velocity_rad_s: float = 0.0    # analytic theta_d', rad/s
    desired_acceleration_rad_s2: float = 0.0  # analytic theta_d'', rad/s^2
    movement_frequency_rad_s: float = 0.0  # true movement frequency, rad/s
    movement_phase_rad: float = 0.0        # true movement phase in [0, 2 pi), rad


def build_knee_mjcf(config: KneeSimConfig) -> str:
    """MJCF string of the orthosis arm + shank + cuff tendon for the given config."""
    c = config
    arm_ic = c.arm_inertia_kgm2 - c.arm_mass_kg * c.arm_com_m ** 2
    shank_ic = c.shank_inertia_kgm2 - c.shank_mass_kg * c.shank_com_m ** 2
    arm_mass = max(c.arm_mass_kg, 1e-6)  # MuJoCo needs mass > 0 with inertia > 0
    return f"""
<mujoco model="knee_orthosis">
  <option timestep="{c.timestep_s!r}" gravity="0 0 {-c.gravity_m_s2!r}" integrator="Euler"/>
  <worldbody>
    <body name="arm">
      <joint name="arm_joint" type="hinge" axis="0 -1 0" armature="{c.reflected_inertia_kgm2!r}"
             damping="{c.arm_viscous_nms_rad!r}"/>
      <inertial pos="0 0 {-c.arm_com_m!r}" mass="{arm_mass!r}" diaginertia="{arm_ic!r} {arm_ic!r} {arm_ic!r}"/>
    </body>
    <body name="shank">
      <joint name="shank_joint" type="hinge" axis="0 -1 0" damping="{c.shank_damping_nms_rad!r}"/>
      <inertial pos="0 0 {-c.shank_com_m!r}" mass="{c.shank_mass_kg!r}"
                diaginertia="{shank_ic!r} {shank_ic!r} {shank_ic!r}"/>
    </body>
  </worldbody>
  <tendon>
    <fixed name="cuff" stiffness="{c.cuff_stiffness_nm_rad!r}" damping="{c.cuff_damping_nms_rad!r}"
           springlength="0">
      <joint joint="arm_joint" coef="1"/>
      <joint joint="shank_joint" coef="-1"/>
    </fixed>
  </tendon>
</mujoco>
"""


class KneeSimulator:
    """Orthosis + wearer simulation stepped at config.timestep_s (report §3.1, ch. 1.2)."""

    def __init__(self, config: KneeSimConfig, movement: MovementConfig, seed: int = 0) -> None:
        self.config = config
        self.movement = DesiredMovement(movement)
        self._seed = int(seed)
        self.model = mujoco.MjModel.from_xml_string(build_knee_mjcf(config))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._qa = int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'arm_joint')])
        self._qs = int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'shank_joint')])
        self._va = int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'arm_joint')])
        self._vs = int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, 'shank_joint')])
        self._qpos = self.data.qpos
        self._qvel = self.data.qvel
        self._qfrc = self.data.qfrc_applied
        self._dt = float(config.timestep_s)
        self._derate_band = config.speed_derating_fraction * config.speed_limit_rad_s
        self.state = KneeSimState()
        self._rng = np.random.default_rng(self._seed)
        self._integral = 0.0
        self.reset()

    def reset(self, seed: Optional[int] = None) -> None:
        """Restart at t = 0 with both joints on theta_d(0), theta_d'(0); reseed the noise."""
        if seed is not None:
            self._seed = int(seed)
        self._rng = np.random.default_rng(self._seed)
        mujoco.mj_resetData(self.model, self.data)
        ang, vel, _, _, _ = self.movement.evaluate(0.0)
        self._qpos[self._qa] = ang
        self._qpos[self._qs] = ang
        self._qvel[self._va] = vel
        self._qvel[self._vs] = vel
        self._integral = 0.0
        mujoco.mj_forward(self.model, self.data)
        s = self.state
        s.human_torque_nm = 0.0
        s.motor_torque_applied_nm = 0.0
        s.friction_torque_nm = 0.0
        self._update_state()

    def friction_torque(self, velocity_rad_s: float) -> float:
        """Direction-dependent dry friction on the arm, N m (report §4.1.3, smoothed by tanh)."""
        c = self.config
        s = math.tanh(velocity_rad_s / c.friction_smoothing_rad_s)
        if s >= 0.0:
            return -c.friction_extension_nm * s
        return -c.friction_flexion_nm * s

    def limit_motor_torque(self, torque_nm: float, velocity_rad_s: float) -> float:
        """Saturate at +-torque_limit_nm and derate near the speed limit (see knee_sim_config)."""
        c = self.config
        tau = min(max(torque_nm, -c.torque_limit_nm), c.torque_limit_nm)
        if tau * velocity_rad_s > 0.0:
            scale = (c.speed_limit_rad_s - abs(velocity_rad_s)) / self._derate_band
            tau *= min(max(scale, 0.0), 1.0)
        return tau

    def step(self, motor_torque_nm: float, n_steps: int = 1) -> None:
        """Advance n_steps timesteps holding the commanded motor torque.

        Args:
            motor_torque_nm: commanded joint torque of the orthosis motor, N m.
            n_steps: number of timesteps of config.timestep_s.
        """
        if not math.isfinite(motor_torque_nm):
            raise ValueError(f'motor_torque_nm must be finite, got {motor_torque_nm}')
        c = self.config
        m, d = self.model, self.data
        qpos, qvel, qfrc = self._qpos, self._qvel, self._qfrc
        s = self.state
        dt = self._dt
        for _ in range(n_steps):
            t = d.time
            ang_d, vel_d, _, _, _ = self.movement.evaluate(t)
            va = qvel[self._va]
            tau_m = self.limit_motor_torque(motor_torque_nm, va)
            tau_f = self.friction_torque(va)
            if c.wearer_enabled:
                err = ang_d - qpos[self._qs]
                u_pid = (c.wearer_kp_nm_rad * err + c.wearer_ki_nm_rad_s * self._integral
                         + c.wearer_kd_nms_rad * (vel_d - qvel[self._vs]))
                lim = c.wearer_torque_limit_nm
                u_h = min(max(u_pid, -lim), lim)
                if u_h == u_pid:  # anti-windup: integrate only when not saturated
                    self._integral += err * dt
            else:
                u_h = 0.0
            qfrc[self._va] = tau_m + tau_f
            qfrc[self._vs] = u_h
            mujoco.mj_step(m, d)
        s.human_torque_nm = u_h if n_steps > 0 else s.human_torque_nm
        s.motor_torque_applied_nm = tau_m if n_steps > 0 else s.motor_torque_applied_nm
        s.friction_torque_nm = tau_f if n_steps > 0 else s.friction_torque_nm
        self._update_state()

    def cuff_torque_nm(self) -> float:
        """Cuff torque the wearer applies to the orthosis at the current state, N m."""
        c = self.config
        return (c.cuff_stiffness_nm_rad * (self._qpos[self._qs] - self._qpos[self._qa])
                + c.cuff_damping_nms_rad * (self._qvel[self._vs] - self._qvel[self._va]))

    def _update_state(self) -> None:
        c = self.config
        s = self.state
        s.time_s = float(self.data.time)
        s.angle_rad = float(self._qpos[self._qa])
        s.velocity_rad_s = float(self._qvel[self._va])
        s.shank_angle_rad = float(self._qpos[self._qs])
        s.shank_velocity_rad_s = float(self._qvel[self._vs])
        f_true = float(self.cuff_torque_nm()) / c.cuff_lever_arm_m
        s.interaction_force_true_n = f_true
        noise = c.force_noise_std_n * float(self._rng.standard_normal()) if c.force_noise_std_n > 0 else 0.0
        s.interaction_force_n = f_true + noise
        (s.desired_angle_rad, s.desired_velocity_rad_s, s.desired_acceleration_rad_s2,
         s.movement_frequency_rad_s, s.movement_phase_rad) = self.movement.evaluate(s.time_s)
