"""Joint impedance law around the SEA torque loop, and the (2.17) stiffness mapping.

Implements thesis Fig. 2.4 (tau_L,ref = P (phi_ref - phi_L)), extended with a damping term
and a feedforward torque (our choice, documented):
    tau_L,ref = tau_ff + P (phi_ref - phi) + D (dphi_ref - dphi).
"""

from __future__ import annotations

import math

import numpy as np


def impedance_torque(stiffness_nm_per_rad: np.ndarray, damping_nm_s_per_rad: np.ndarray,
                     angle_ref_rad: np.ndarray, angle_rad: np.ndarray,
                     velocity_ref_rad_s: np.ndarray, velocity_rad_s: np.ndarray,
                     feedforward_nm: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Write tau_ref = tau_ff + P (phi_ref - phi) + D (dphi_ref - dphi) into out.

    Implements thesis Fig. 2.4 (virtual stiffness P) with an added damper D.
    Args:
        stiffness_nm_per_rad: P, Nm/rad. damping_nm_s_per_rad: D, Nm s/rad.
        angle_ref_rad, angle_rad: reference and measured joint angle, rad.
        velocity_ref_rad_s, velocity_rad_s: reference and measured joint velocity, rad/s.
        feedforward_nm: added torque, Nm. out: preallocated result buffer, shape (N,).
    Returns:
        out, the spring-torque reference in Nm.
    """
    np.subtract(angle_ref_rad, angle_rad, out=out)
    out *= stiffness_nm_per_rad
    out += damping_nm_s_per_rad * (velocity_ref_rad_s - velocity_rad_s)
    out += feedforward_nm
    return out


def displayed_stiffness(p_nm_per_rad: float, p_o_rad_s_per_nm: float,
                        p_i_nm_s_per_rad: float) -> float:
    """Static stiffness rendered without integrators, thesis eq. (2.17).

    K_disp = P P_o P_i / (1 + P_o P_i).
    Args:
        p_nm_per_rad: programmed stiffness P, Nm/rad.
        p_o_rad_s_per_nm: outer gain P_o, (rad/s)/Nm. p_i_nm_s_per_rad: inner gain P_i.
    Returns:
        K_disp in Nm/rad.
    """
    g = p_o_rad_s_per_nm * p_i_nm_s_per_rad
    return p_nm_per_rad * g / (1.0 + g)


def stiffness_gain_for_display(k_ref_nm_per_rad: float, p_o_rad_s_per_nm: float,
                               p_i_nm_s_per_rad: float) -> float:
    """P that renders K_ref when the integrators are off: inverse of thesis eq. (2.17).

    P = K_ref (1 + P_o P_i) / (P_o P_i)  (spec SEA-C6). With integrators on, P = K_ref.
    Args:
        k_ref_nm_per_rad: desired static stiffness, Nm/rad (>= 0).
        p_o_rad_s_per_nm: P_o, (rad/s)/Nm (> 0). p_i_nm_s_per_rad: P_i, Nm s/rad (> 0).
    Returns:
        P in Nm/rad.
    Raises:
        ValueError: non-finite or out-of-range arguments.
    """
    for name, val, lo in (("k_ref_nm_per_rad", k_ref_nm_per_rad, None),
                          ("p_o_rad_s_per_nm", p_o_rad_s_per_nm, 0.0),
                          ("p_i_nm_s_per_rad", p_i_nm_s_per_rad, 0.0)):
        if not math.isfinite(val) or val < 0.0 or (lo is not None and val <= lo):
            raise ValueError(f"{name} must be finite and {'>' if lo is not None else '>='} 0,"
                             f" got {val!r}")
    g = p_o_rad_s_per_nm * p_i_nm_s_per_rad
    return k_ref_nm_per_rad * (1.0 + g) / g
