"""Accept or refuse a set of SEA gains (and a virtual stiffness) by the passivity analysis.

Used by the sea_torque_controller and joint_impedance nodes when parameters are set.
Implements the verdict of thesis §2.2.2 (force loop, eq. (2.8)-(2.10)) and §2.3.2
(impedance loop, eq. (2.12), (2.20)-(2.22)) through rehab_control.core.passivity, for every
distinct spring stiffness the gains will drive (LOPES: 155 Nm/rad hip/knee and 252.7 Nm/rad
hip ab/ad, thesis Table A.2).

Policy (thesis §2.5: do not rely on a healthy subject's stabilising effect with patients):
a non-passive set is refused with the violation's frequency and size, unless the caller
passes allow_non_passive=True; then it is accepted and `warning` says what was overridden.
The virtual damping D of the impedance mode is not part of the linear model of
rehab_control.core.sea_linear (pure stiffness P, thesis Fig. 2.4); it is not checked here.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

from rehab_control.core.passivity import PassivityReport, validate_gains
from rehab_control.core.sea_linear import CascadeGains, SeaPlant


@dataclass(frozen=True)
class GainCheck:
    """Outcome of check_gains: accepted?, refusal reason or override warning, evidence."""

    accepted: bool
    passive: bool
    reason: str                      # '' when passive; else what is not passive
    reports: Tuple[PassivityReport, ...]

    @property
    def stiffness_bound_nm_rad(self) -> Optional[float]:
        """Smallest exact passive-stiffness bound over the checked plants, Nm/rad."""
        bounds = [r.stiffness_bound_nm_rad for r in self.reports if r.stiffness_bound_nm_rad is not None]
        return min(bounds) if bounds else None


def describe(report: PassivityReport, stiffness_nm_rad: float) -> str:
    """'K = .. Nm/rad: not passive, violation .. |Z| at .. rad/s (.. Hz); ..' for one plant."""
    text = f'K = {stiffness_nm_rad:g} Nm/rad: '
    if report.violation_frequency_rad_s is not None and report.violation_size is not None:
        w = report.violation_frequency_rad_s
        text += (f'Re Z(jw) < 0, worst {report.violation_size:.3g}|Z| at {w:.4g} rad/s '
                 f'({w / 6.283185307179586:.4g} Hz); ')
    text += report.reason
    if report.stiffness_bound_nm_rad is not None and report.loop == 'impedance':
        text += f'; passive stiffness bound {report.stiffness_bound_nm_rad:.4g} Nm/rad'
    return text


def check_gains(gains: CascadeGains, spring_stiffnesses_nm_rad: Sequence[float],
                motor_inertia_kg_m2: float, friction_nm_s_rad: float,
                stiffness_p_nm_rad: Optional[float] = None,
                allow_non_passive: bool = False) -> GainCheck:
    """Passivity verdict of the cascade (2.5)-(2.7) for each spring stiffness K.

    Args:
        gains: cascade gains (P_i, I_i of the drive; P_o, I_o, D_o, T; T_d).
        spring_stiffnesses_nm_rad: the K values to check, Nm/rad.
        motor_inertia_kg_m2: J_A, kg m^2. friction_nm_s_rad: v assumed in the check, Nm s/rad.
        stiffness_p_nm_rad: None for the force loop, else the virtual stiffness P, Nm/rad.
        allow_non_passive: accept a non-passive set (explicit override).
    Returns:
        GainCheck; reason names the violation frequency (rad/s and Hz) and size (|Re Z|/|Z|).
    Raises:
        ValueError: a gain or plant value is out of range (from SeaPlant/CascadeGains).
    """
    reports, problems = [], []
    for k in sorted(set(float(x) for x in spring_stiffnesses_nm_rad)):
        report = validate_gains(SeaPlant(k, motor_inertia_kg_m2, friction_nm_s_rad), gains,
                                stiffness_p_nm_rad)
        reports.append(report)
        if not report.passive:
            problems.append(describe(report, k))
    passive = not problems
    return GainCheck(accepted=passive or allow_non_passive, passive=passive,
                     reason='; '.join(problems), reports=tuple(reports))
