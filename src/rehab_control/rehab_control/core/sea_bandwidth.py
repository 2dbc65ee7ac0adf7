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
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
import math

import numpy as np

from rehab_control.core import exact_poly as ep
from rehab_control.core.sea_linear import CascadeGains, SeaPlant, force_tf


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
