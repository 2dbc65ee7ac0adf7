"""Pure helper laws of the knee assistance controller (report §3.2.2, §4.1.2, §4.1.3).

Sign convention (shared with rehab_sim.core.knee_simulator): theta = 0 shank hanging down,
theta > 0 knee extension; velocity > 0 is extension, < 0 is flexion; torques > 0 act
towards +theta.
"""
from __future__ import annotations

import math


def friction_compensation_nm(velocity_rad_s: float, gamma_minus_nm: float,
                             gamma_plus_nm: float, band_rad_s: float) -> float:
    """Dry-friction compensation torque with the velocity-band rule of report Fig. 4.8.

    Implements report §4.1.3 "Algorithm": Gamma = Gamma- for w <= w-, Gamma+ for w >= w+.
    The report's middle branch, (Gamma+ - Gamma-)/(w+ - w-), is the slope of the line
    between the two points, not a torque; we interpolate linearly along that slope:
    Gamma = Gamma- + (Gamma+ - Gamma-) (w - w-) / (w+ - w-), with w- = -w+.

    Args:
        velocity_rad_s: joint velocity w_current, rad/s.
        gamma_minus_nm: torque for w <= -band (flexion side), N m.
        gamma_plus_nm: torque for w >= +band (extension side), N m.
        band_rad_s: w+ = -w- > 0, rad/s.
    Returns:
        Compensation torque, N m.
    """
    if velocity_rad_s <= -band_rad_s:
        return gamma_minus_nm
    if velocity_rad_s >= band_rad_s:
        return gamma_plus_nm
    slope = (gamma_plus_nm - gamma_minus_nm) / (2.0 * band_rad_s)
    return gamma_minus_nm + slope * (velocity_rad_s + band_rad_s)


def gravity_torque_nm(angle_rad: float, mass_kg: float, com_m: float, gravity_m_s2: float) -> float:
    """Gravity torque m g l sin(theta) to hold a pendulum at theta, N m (report §3.1)."""
    return mass_kg * gravity_m_s2 * com_m * math.sin(angle_rad)


def low_pass_coefficients(sample_time_s: float, tau_s: float) -> tuple:
    """Coefficients (a, b) of y_f = a y_f^- + b y, report §4.1.2.

    Implements y_f = tau/(Te + tau) y_f^- + Te/(Te + tau) y (backward Euler of 1/(1 + tau s)).

    Args:
        sample_time_s: Te, s.
        tau_s: filter time constant, s.
    Returns:
        (a, b), dimensionless, a + b = 1.
    """
    return tau_s / (sample_time_s + tau_s), sample_time_s / (sample_time_s + tau_s)


def estimated_total_torque_nm(angle_rad: float, velocity_rad_s: float,
                              acceleration_rad_s2: float, inertia_kgm2: float, mass_kg: float,
                              com_m: float, damping_nms_rad: float, gravity_m_s2: float) -> float:
    """Estimated movement torque u_hat = m g l sin th + b th' + I th'', report eq. (3.7).

    Args:
        angle_rad, velocity_rad_s, acceleration_rad_s2: estimated theta, theta', theta''.
        inertia_kgm2: I about the knee; mass_kg: m; com_m: l; damping_nms_rad: b;
        gravity_m_s2: g.
    Returns:
        u_hat, N m.
    """
    return (mass_kg * gravity_m_s2 * com_m * math.sin(angle_rad)
            + damping_nms_rad * velocity_rad_s + inertia_kgm2 * acceleration_rad_s2)


def augmentation_torque_nm(u_hat_nm: float, gain: float) -> float:
    """Augmentation u_aug solving u_aug = K (u_hat - u_aug), report eq. (3.8).

    The fixed point of eq. (3.8) is u_aug = K / (1 + K) u_hat, so the wearer's share
    u_hat_human = u_hat - u_aug = u_hat / (1 + K) and u_aug = K u_hat_human.

    Args:
        u_hat_nm: report eq. (3.7) torque, N m.
        gain: K in [0, 1).
    Returns:
        u_aug, N m.
    """
    return gain / (1.0 + gain) * u_hat_nm
