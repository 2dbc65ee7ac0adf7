"""Configuration of the outer SEA torque loop (thesis eq. (2.5), §2.4.1), LOPES defaults.

Split from sea_controller.py for size; see that module for the design choices.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Tuple, Union

import numpy as np

PerJoint = Union[float, Tuple[float, ...]]


def _check(name: str, value: PerJoint, lo: float, strict: bool, allow_inf: bool = False) -> None:
    vals = value if isinstance(value, tuple) else (value,)
    if len(vals) == 0:
        raise ValueError(f"{name} must be a float or a non-empty tuple, got {value!r}")
    for v in vals:
        ok = isinstance(v, (int, float)) and not math.isnan(v) and (allow_inf or math.isfinite(v))
        if not ok or (v <= lo if strict else v < lo):
            raise ValueError(f"{name} must be {'>' if strict else '>='} {lo}, got {value!r}")


@dataclass(frozen=True)
class SeaControllerConfig:
    """Gains, limits and rate of the outer SEA torque loop (thesis eq. (2.5), §2.4.1).

    Per-joint fields take a float (all joints) or a tuple of length n_joints.
    """

    period_s: float = 0.001                   # nominal controller period (1000 Hz)
    max_dt_s: float = 0.01                    # larger dt_s in step() is rejected
    p_o_rad_s_per_nm: PerJoint = 0.8          # P_o
    i_o_rad_s_per_nm_s: PerJoint = 0.8 / 3.0  # I_o = P_o/3 (§2.4.1)
    d_o_rad_per_nm: PerJoint = 0.0            # D_o
    d_filter_s: float = 0.005                 # T of the D_o filter (used only if D_o > 0)
    torque_ref_limit_nm: PerJoint = 40.0      # |tau_L,ref| max (assumed, = motor limit)
    motor_velocity_limit_rad_s: PerJoint = 14.0  # |w_A,ref| max (assumed)
    max_stiffness_nm_per_rad: PerJoint = 155.0   # P max = K (passivity, thesis §2.3.2)
    max_damping_nm_s_per_rad: PerJoint = 10.0    # D max (assumed)
    joint_lower_limit_rad: PerJoint = -math.pi   # range of motion (assumed)
    joint_upper_limit_rad: PerJoint = math.pi
    fault_all_joints: bool = True             # ROM/NaN fault -> all joints safe state

    def __post_init__(self) -> None:
        _check("period_s", self.period_s, 0.0, True)
        _check("max_dt_s", self.max_dt_s, 0.0, True)
        if self.max_dt_s < self.period_s:
            raise ValueError(f"max_dt_s must be >= period_s, got {self.max_dt_s!r}")
        _check("p_o_rad_s_per_nm", self.p_o_rad_s_per_nm, 0.0, False)
        _check("i_o_rad_s_per_nm_s", self.i_o_rad_s_per_nm_s, 0.0, False)
        _check("d_o_rad_per_nm", self.d_o_rad_per_nm, 0.0, False)
        _check("d_filter_s", self.d_filter_s, 0.0, False)
        d_o = self.d_o_rad_per_nm if isinstance(self.d_o_rad_per_nm, tuple) else (
            self.d_o_rad_per_nm,)
        if any(d > 0 for d in d_o) and self.d_filter_s <= 0.0:
            raise ValueError(f"d_filter_s must be > 0 when D_o > 0, got {self.d_filter_s!r}")
        _check("torque_ref_limit_nm", self.torque_ref_limit_nm, 0.0, True)
        _check("motor_velocity_limit_rad_s", self.motor_velocity_limit_rad_s, 0.0, True)
        _check("max_stiffness_nm_per_rad", self.max_stiffness_nm_per_rad, 0.0, False)
        _check("max_damping_nm_s_per_rad", self.max_damping_nm_s_per_rad, 0.0, False)
        _check("joint_lower_limit_rad", self.joint_lower_limit_rad, -math.inf, False, True)
        _check("joint_upper_limit_rad", self.joint_upper_limit_rad, -math.inf, False, True)
        lo = np.atleast_1d(np.asarray(self.joint_lower_limit_rad, dtype=float))
        hi = np.atleast_1d(np.asarray(self.joint_upper_limit_rad, dtype=float))
        if (lo.size == hi.size or 1 in (lo.size, hi.size)) and np.any(lo >= hi):
            raise ValueError("joint_upper_limit_rad must be > joint_lower_limit_rad, got "
                             f"{self.joint_upper_limit_rad!r} <= {self.joint_lower_limit_rad!r}")


def lopes_controller_config(**overrides: object) -> SeaControllerConfig:
    """Controller config for the 8 LOPES DoFs (rehab_sim sea_params.LOPES_JOINT_NAMES order).

    Rotary joints: thesis §2.4.1 gains. Pelvis translations (assumed, not from the source):
    P_o scaled by 155/7960 so that K P_o P_i / J_A equals the rotary value, limits scaled by
    the mass ratio as in sea_params, ROM +-0.15 m. Joint ROM (assumed): ab/ad [-0.35, 0.35],
    hip f/e [-0.6, 1.2], knee [-0.1, 1.75] rad.
    Args:
        overrides: any SeaControllerConfig field.
    Returns:
        SeaControllerConfig with per-joint tuples of length 8.
    """
    po_p = 0.8 * 155.0 / 7960.0
    r_bf, r_lr = 2.3 / 0.13, 1.2 / 0.13
    leg_lo, leg_hi = (-0.35, -0.6, -0.1), (0.35, 1.2, 1.75)
    kw: dict = dict(
        p_o_rad_s_per_nm=(po_p, po_p) + (0.8,) * 6,
        i_o_rad_s_per_nm_s=(po_p / 3, po_p / 3) + (0.8 / 3,) * 6,
        torque_ref_limit_nm=(40.0 * r_bf, 40.0 * r_lr) + (40.0,) * 6,
        motor_velocity_limit_rad_s=(14.0 / r_bf, 14.0 / r_lr) + (14.0,) * 6,
        max_stiffness_nm_per_rad=(7960.0, 7960.0) + (252.7, 155.0, 155.0) * 2,
        max_damping_nm_s_per_rad=(10.0 * r_bf, 10.0 * r_lr) + (10.0,) * 6,
        joint_lower_limit_rad=(-0.15, -0.15) + leg_lo * 2,
        joint_upper_limit_rad=(0.15, 0.15) + leg_hi * 2)
    kw.update(overrides)
    return SeaControllerConfig(**kw)  # type: ignore[arg-type]
