"""Knee orthosis assistance controller: off, transparent and assist modes.

Implements report §4.1 (transparent mode) and §3.2.2 (augmentation, eqs. (3.7)-(3.8)).
Sign convention as in knee_compensation: theta > 0 extension; interaction force F > 0
when the wearer pushes the orthosis towards +theta; torques > 0 towards +theta.

- 'off': zero torque target.
- 'transparent': tau = Gamma(theta, theta') + tau_PI, where Gamma interpolates across the
  velocity band of Fig. 4.8 between Gamma-(theta) = m g l sin th - F_flex and
  Gamma+(theta) = m g l sin th + F_ext (the report's position tables replaced by the arm
  gravity model + direction-dependent friction), and tau_PI drives the §4.1.2-filtered force
  to zero: e = F_f - F_des, tau_PI = l_cuff (kp e + ki int e dt). The report writes
  U = Kp eps - Ki int eps with eps = F_des - F_meas for its sensor sign; with our sign
  (F > 0 = wearer pushes towards +theta) both terms must follow the wearer, hence e = F_f - F_des.
  kp is dimensionless like the report's Kp = 1, 2 (Kp = 1: orthosis adds the wearer's torque).
- 'assist': transparent + u_aug = K/(1+K) u_hat (eq. (3.8) fixed point) with u_hat of eq. (3.7)
  on the estimate (theta, theta', theta''). A zero force setpoint would make the integrator
  cancel u_aug, so the setpoint is the force that delivers u_aug to the wearer,
  F_des = -u_aug / l_cuff, and u_aug is added as feed-forward. With no estimate, u_aug = 0.

Safety: the target is clamped to +-torque_limit_nm, then rate limited to
torque_rate_limit_nm_s * dt from the previous output; flags and counters are reported.
set_mode() resets the integrator (bumpless: the rate limiter ramps the output).
Non-finite inputs do not raise: the sample is counted (invalid_input_count), the integrator
is reset and the output ramps to zero through the rate limiter (input_valid = False).
dt is t_s minus the previous t_s; on the first sample or a non-increasing time the nominal
sample_time_s is used. The force filter starts at the first measured force (the report's
code starts at 0; starting at the sample avoids a start-up transient).
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Sequence

from .knee_assistance_config import KneeAssistanceConfig, check_assist_gain, check_mode
from .knee_compensation import (
    augmentation_torque_nm,
    estimated_total_torque_nm,
    friction_compensation_nm,
    gravity_torque_nm,
    low_pass_coefficients,
)


@dataclass
class KneeCommand:
    """Controller output, updated in place by KneeAssistance.step (copy to keep)."""

    torque_nm: float = 0.0                 # motor torque command after clamp + rate limit, N m
    assist_torque_nm: float = 0.0          # u_aug of eq. (3.8), N m
    compensation_torque_nm: float = 0.0    # gravity + friction compensation, N m
    force_loop_torque_nm: float = 0.0      # PI force loop torque, N m
    filtered_force_n: float = 0.0          # §4.1.2 low-passed interaction force, N
    force_setpoint_n: float = 0.0          # F_des, N
    clamped: bool = False                  # target exceeded +-torque_limit_nm this step
    rate_limited: bool = False             # rate limit active this step
    input_valid: bool = True               # False: non-finite input, ramping to zero
    clamp_count: int = 0                   # steps with clamped = True since reset
    rate_limit_count: int = 0              # steps with rate_limited = True since reset
    invalid_input_count: int = 0           # non-finite samples since reset


class KneeAssistance:
    """One-sample-at-a-time knee assistance controller (report §3.2.2, §4.1)."""

    def __init__(self, config: KneeAssistanceConfig) -> None:
        self.config = config
        self.command = KneeCommand()
        self._mode = config.mode
        self._gain = config.assist_gain
        self.reset()

    @property
    def mode(self) -> str:
        """Current mode."""
        return self._mode

    @property
    def assist_gain(self) -> float:
        """Current K of report eq. (3.8)."""
        return self._gain

    def reset(self) -> None:
        """Clear filter, integrator, last output and counters (mode and gain are kept)."""
        self._last_t: Optional[float] = None
        self._filtered: Optional[float] = None
        self._integral_nm = 0.0
        self._last_out = 0.0
        c = self.command
        c.torque_nm = c.assist_torque_nm = c.compensation_torque_nm = 0.0
        c.force_loop_torque_nm = c.filtered_force_n = c.force_setpoint_n = 0.0
        c.clamped = c.rate_limited = False
        c.input_valid = True
        c.clamp_count = c.rate_limit_count = c.invalid_input_count = 0

    def set_mode(self, mode: str) -> None:
        """Switch mode ('off' | 'transparent' | 'assist'); resets the integrator."""
        self._mode = check_mode(mode)
        self._integral_nm = 0.0

    def set_assist_gain(self, gain: float) -> None:
        """Set K in [0, 1) (report eq. (3.8)); raises ValueError otherwise."""
        self._gain = check_assist_gain(gain)

    def step(self, t_s: float, angle_rad: float, velocity_rad_s: float,
             interaction_force_n: float,
             estimate: Optional[Sequence[float]] = None) -> KneeCommand:
        """Compute the motor torque for one sample.

        Args:
            t_s: sample time, s.
            angle_rad: orthosis joint angle, rad.
            velocity_rad_s: orthosis joint velocity, rad/s.
            interaction_force_n: measured cuff force (> 0: wearer pushes towards +theta), N.
            estimate: (angle_rad, velocity_rad_s, acceleration_rad_s2) of the movement
                estimator (adaptive oscillator, report eqs. (3.4)-(3.6)), or None.
        Returns:
            The (in-place updated) KneeCommand.
        """
        cfg = self.config
        cmd = self.command
        dt = cfg.sample_time_s
        if self._last_t is not None and math.isfinite(t_s) and t_s > self._last_t:
            dt = t_s - self._last_t
        valid = (math.isfinite(t_s) and math.isfinite(angle_rad)
                 and math.isfinite(velocity_rad_s) and math.isfinite(interaction_force_n))
        if valid and estimate is not None:
            valid = len(estimate) == 3 and all(math.isfinite(v) for v in estimate)
        cmd.input_valid = valid
        assist = comp = loop = f_des = 0.0
        if not valid:
            cmd.invalid_input_count += 1
            self._integral_nm = 0.0
            target = 0.0
        else:
            self._last_t = t_s
            if self._filtered is None:
                self._filtered = interaction_force_n
            else:
                a, b = low_pass_coefficients(dt, cfg.force_filter_tau_s)
                self._filtered = a * self._filtered + b * interaction_force_n
            if self._mode == 'off':
                self._integral_nm = 0.0
                target = 0.0
            else:
                grav = gravity_torque_nm(angle_rad, cfg.arm_mass_kg, cfg.arm_com_m, cfg.gravity_m_s2)
                comp = friction_compensation_nm(velocity_rad_s, grav - cfg.friction_flexion_nm,
                                                grav + cfg.friction_extension_nm,
                                                cfg.friction_band_rad_s)
                if self._mode == 'assist' and estimate is not None:
                    u_hat = estimated_total_torque_nm(
                        estimate[0], estimate[1], estimate[2], cfg.wearer_inertia_kgm2,
                        cfg.wearer_mass_kg, cfg.wearer_com_m, cfg.wearer_damping_nms_rad,
                        cfg.gravity_m_s2)
                    assist = augmentation_torque_nm(u_hat, self._gain)
                f_des = -assist / cfg.cuff_lever_arm_m
                err_n = self._filtered - f_des
                lim = cfg.integrator_limit_nm
                self._integral_nm += cfg.cuff_lever_arm_m * cfg.force_ki_1_s * err_n * dt
                self._integral_nm = min(max(self._integral_nm, -lim), lim)
                loop = cfg.cuff_lever_arm_m * cfg.force_kp * err_n + self._integral_nm
                target = comp + assist + loop
        lim = cfg.torque_limit_nm
        target_c = min(max(target, -lim), lim)
        max_delta = cfg.torque_rate_limit_nm_s * dt
        step_nm = target_c - self._last_out
        cmd.rate_limited = abs(step_nm) > max_delta
        out = self._last_out + min(max(step_nm, -max_delta), max_delta) if cmd.rate_limited else target_c
        cmd.clamped = target_c != target
        cmd.clamped = bool(cmd.clamped)
        cmd.rate_limited = bool(cmd.rate_limited)
        cmd.clamp_count += int(cmd.clamped)
        cmd.rate_limit_count += int(cmd.rate_limited)
        self._last_out = out
        cmd.torque_nm = float(out)
        cmd.assist_torque_nm = assist
        cmd.compensation_torque_nm = comp
        cmd.force_loop_torque_nm = loop
        cmd.filtered_force_n = self._filtered if self._filtered is not None else 0.0
        cmd.force_setpoint_n = f_des
        return cmd
