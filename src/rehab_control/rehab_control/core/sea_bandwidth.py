"""Force-tracking bandwidth of the linear cascaded SEA loop (joint restrained).

Implements the model behind thesis §2.4.1 / Fig. 2.7: H(s) = tau_L/tau_L,ref with
phi_L = 0, plant (2.3) (+ viscous friction v) and control law (2.7).

Design choices (documented here, thesis silent):
- Bandwidth is the lowest frequency at which |H(jw)| falls through 1/sqrt(2)
  (absolute -3 dB w.r.t. ideal tracking tau_L = tau_L,ref, as spec SEA-T7), found
  exactly as the first sign change of 2|num|^2 - |den|^2 (a polynomial in w^2).
  None if |H(0)| < 1/sqrt(2) or the loop is unstable.
- Phase is the continuous (unwrapped from w = 0) phase: the sum of the arguments
  of (jw - zero) minus those of (jw - pole); exact continuity for a stable loop.

Discrete 1 kHz loop (spec SEA-C4, our model of what rehab_sim/rehab_control execute):
- discrete_force_frf: the plant (2.3) with the drive's continuous inner PI of (2.7)
  (run at 10 kHz in the simulator, i.e. quasi-continuous) is discretised exactly with a
  zero-order hold on w_A,ref over one period T (matrix exponential); the outer G_PID,o is the
  difference equation of SeaTorqueController (forward-Euler integrator I_o T/(z - 1),
  backward-Euler filtered D term D_o (1 - z^-1)/((T_D + T) - T_D z^-1)); tau_L is sampled at the
  tick start and the command applies at once (no computation delay). H(e^{jwT}) = PC/(1 + PC).
- delayed_force_frf: the continuous (2.7) loop with e^{-s tau} in series with G_PID,o. The ZOH
  acts like a half-sample delay, tau = T/2 (e^{-sT/2} times a sinc gain ~ 1 below 50 Hz), so
  tau = T/2 approximates the discrete loop; tau = 0 gives force_tf.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
import math

import numpy as np

from rehab_control.core import exact_poly as ep
from rehab_control.core.sea_linear import CascadeGains, SeaPlant, force_tf

try:        # scipy is an exec_depend of rehab_control; the import stays local to this use
    from scipy.linalg import expm as _expm
except ImportError:  # pragma: no cover
    _expm = None


@dataclass(frozen=True)
class ForceBandwidth:
    """Summary of the closed-loop torque-tracking response."""

    bandwidth_hz: float | None            # first |H| = 1/sqrt(2) crossing, Hz
    phase_at_bandwidth_deg: float | None  # unwrapped phase there, deg (negative = lag)
    peak_gain_db: float                   # max |H| over the scanned band, dB
    peak_frequency_hz: float              # where the peak occurs, Hz
    dc_gain: float                        # H(0), dimensionless


def force_phase_deg(plant: SeaPlant, gains: CascadeGains, w_rad_s: np.ndarray) -> np.ndarray:
    """Unwrapped phase of H(jw) in degrees (continuous from w = 0)."""
    tf = force_tf(plant, gains).reduced()
    num, den = ep.to_float(tf.num), ep.to_float(tf.den)
    jw = 1j * np.asarray(w_rad_s, dtype=float)[..., None]
    zeros, poles = np.roots(num[::-1]), np.roots(den[::-1])
    ph = np.angle(num[-1] / den[-1]) + np.zeros(jw.shape[:-1])
    if zeros.size:
        ph = ph + np.angle(jw - zeros).sum(axis=-1)
    ph = ph - np.angle(jw - poles).sum(axis=-1)
    return np.degrees(ph)


def force_gain(plant: SeaPlant, gains: CascadeGains, w_rad_s: np.ndarray) -> np.ndarray:
    """|H(jw)| (dimensionless)."""
    return np.abs(force_tf(plant, gains)(1j * np.asarray(w_rad_s, dtype=float)))


def force_bandwidth(plant: SeaPlant, gains: CascadeGains) -> ForceBandwidth:
    """Bandwidth, phase at bandwidth and resonance peak of H(s).

    Args:
        plant: SEA plant (J_e is irrelevant: the joint is restrained).
        gains: cascade gains of eq. (2.5).
    Returns:
        ForceBandwidth with frequencies in Hz and phase in degrees.
    """
    tf = force_tf(plant, gains).reduced()
    dc = float(tf.num[0] / tf.den[0]) if tf.num else 0.0
    nn = ep.even_part_in_x(ep.mul(tf.num, ep.reflect(tf.num)))
    hh = ep.even_part_in_x(ep.mul(tf.den, ep.reflect(tf.den)))
    q = ep.sub(ep.scale(nn, 2), hh)              # > 0 where |H| > 1/sqrt(2)
    w_bw = None
    if ep.is_hurwitz(tf.den) and q and q[0] > 0:
        for x in ep.positive_roots(ep.odd_multiplicity_part(q)):
            xr = Fraction(x) * (1 + Fraction(1, 10**9))
            if ep.evaluate(q, xr) < 0:
                w_bw = math.sqrt(x)
                break
    w_hi = 10 * (w_bw or 1e3)
    w = np.geomspace(w_hi * 1e-5, w_hi, 20000)
    g = force_gain(plant, gains, w)
    k = int(np.argmax(g))
    phase = float(force_phase_deg(plant, gains, np.array([w_bw]))[0]) if w_bw else None
    return ForceBandwidth(None if w_bw is None else w_bw / (2 * math.pi), phase,
                          float(20 * np.log10(g[k])), float(w[k] / (2 * math.pi)), dc)


def _drive_state_space(plant: SeaPlant, gains: CascadeGains) -> tuple[np.ndarray, np.ndarray]:
    """Continuous (A, B) of plant (2.3) + v with the inner PI of (2.7), input w_A,ref.

    State [phi_A, w_A, z] (z: drive integrator, Nm), plus the T_d velocity filter state
    when td_s > 0; joint restrained (phi_L = 0), output tau_L = K phi_A.
    """
    k, ja, v = plant.stiffness_nm_rad, plant.motor_inertia_kg_m2, plant.friction_nm_s_rad
    pi, ii, td = gains.p_i, gains.i_i, gains.td_s
    if td > 0.0:   # measured velocity w_f: T_d dw_f/dt = w_A - w_f
        a = np.array([[0.0, 1.0, 0.0, 0.0],
                      [-k / ja, -v / ja, 1.0 / ja, -pi / ja],
                      [0.0, 0.0, 0.0, -ii],
                      [0.0, 1.0 / td, 0.0, -1.0 / td]])
        b = np.array([0.0, pi / ja, ii, 0.0])
    else:
        a = np.array([[0.0, 1.0, 0.0], [-k / ja, -(v + pi) / ja, 1.0 / ja], [0.0, -ii, 0.0]])
        b = np.array([0.0, pi / ja, ii])
    return a, b


def discrete_force_frf(plant: SeaPlant, gains: CascadeGains, freqs_hz: np.ndarray,
                       period_s: float = 0.001) -> np.ndarray:
    """FRF tau_L/tau_L,ref of the sampled loop at z = e^{j 2 pi f T} (spec SEA-C4).

    Implements thesis eq. (2.3) + (2.7) with the outer G_PID,o of (2.5) as the difference
    equation of SeaTorqueController and a ZOH on w_A,ref (module doc).
    Args:
        plant: linear SEA plant (K, J_A, v; J_e irrelevant, joint restrained).
        gains: cascade gains (d_o with t_s = T of the D filter).
        freqs_hz: frequencies, Hz, below the Nyquist frequency 1/(2T).
        period_s: controller period T, s.
    Returns:
        Complex FRF (dimensionless), same shape as freqs_hz.
    """
    if not (math.isfinite(period_s) and period_s > 0.0):
        raise ValueError(f"period_s must be finite and > 0, got {period_s!r}")
    if _expm is None:  # pragma: no cover
        raise RuntimeError("discrete_force_frf needs scipy")
    f = np.asarray(freqs_hz, dtype=float)
    if np.any(f < 0.0) or np.any(f >= 0.5 / period_s):
        raise ValueError(f"freqs_hz must be in [0, {0.5 / period_s}) Hz")
    a, b = _drive_state_space(plant, gains)
    n = a.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n] = a, b
    m = _expm(aug * period_s)                       # exact ZOH discretisation
    ad, bd = m[:n, :n], m[:n, n]
    c = np.zeros(n)
    c[0] = plant.stiffness_nm_rad                   # tau_L = K phi_A
    z = np.exp(2j * np.pi * f * period_s)
    eye = np.eye(n)
    p = np.array([c @ np.linalg.solve(zk * eye - ad, bd) for zk in z.ravel()]).reshape(z.shape)
    t = period_s
    ctl = gains.p_o + gains.i_o * t / (z - 1.0) if gains.i_o else gains.p_o + 0.0 * z
    if gains.d_o:
        ctl = ctl + gains.d_o * (1.0 - 1.0 / z) / ((gains.t_s + t) - gains.t_s / z)
    loop = p * ctl
    return loop / (1.0 + loop)


def delayed_force_frf(plant: SeaPlant, gains: CascadeGains, freqs_hz: np.ndarray,
                      delay_s: float) -> np.ndarray:
    """Continuous (2.7) loop with a delay e^{-s tau} after G_PID,o, at s = j 2 pi f.

    Implements thesis eq. (2.3) + (2.7): H = K G_i G_o D / (J_A s^2 + v s + K + G_i s F
    + K G_i G_o D), F = 1/(T_d s + 1), D = e^{-s tau}; tau = T/2 models the ZOH (SEA-C4),
    tau = 0 is force_tf.
    Args:
        plant, gains: as force_tf. freqs_hz: frequencies, Hz. delay_s: tau, s (>= 0).
    Returns:
        Complex FRF (dimensionless).
    """
    if not (math.isfinite(delay_s) and delay_s >= 0.0):
        raise ValueError(f"delay_s must be finite and >= 0, got {delay_s!r}")
    s = 2j * np.pi * np.asarray(freqs_hz, dtype=float)
    g = gains
    with np.errstate(divide="ignore", invalid="ignore"):
        gi = g.p_i + g.i_i / s
        go = g.p_o + g.i_o / s + g.d_o * s / (g.t_s * s + 1.0)
    k, ja, v = plant.stiffness_nm_rad, plant.motor_inertia_kg_m2, plant.friction_nm_s_rad
    loop = k * gi * go * np.exp(-s * delay_s)
    return loop / (ja * s ** 2 + v * s + k + gi * s / (g.td_s * s + 1.0) + loop)
