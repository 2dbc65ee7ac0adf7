"""Metrics of the LOPES scenarios from arrays (no bag, no ROS): FRF bandwidth, torques, envelopes.

- sea_bandwidth (spec SEA-T7): FRF tau_L/tau_L,ref by least-squares sine fits at the multisine
  lines over whole periods after a settling time (rehab_control.core.frequency_response); the
  input is the reference the controller applied at each stamp, the output the spring torque
  stamped at the same tick. Linear-model expectation 14.6 Hz, -111 deg (thesis: 16 Hz, 112 deg).
- lopes_zero_torque (thesis §2.4.1, E5): peak and RMS spring (interaction) torque per joint.
- lopes_impedance (spec SEA-T9): envelope of the deviation from the reference after the step:
  ratio of the largest |deviation| in the last third to the largest in the first 0.1 s right
  after the step (< 1 decay, > 1 growth), and exponential rate from a log-linear fit of
  per-window maxima (> 0: growth; it saturates once the torque reference is clamped).
"""
from __future__ import annotations

from typing import Dict, Sequence

import numpy as np

from rehab_control.core.frequency_response import bandwidth_from_frf, estimate_frf


def bandwidth_metrics(t_s: np.ndarray, torque_ref_nm: np.ndarray, spring_torque_nm: np.ndarray,
                      freqs_hz: Sequence[float], period_s: float, settle_s: float, dt_s: float = 1e-3) -> Dict:
    """bandwidth_hz and phase_at_bandwidth_deg from samples on a common 1 kHz stamp grid."""
    t0 = t_s[0] + settle_s
    n_periods = int((t_s[-1] + dt_s - t0) / period_s + 1e-6)   # whole periods of samples
    if n_periods < 1:
        raise ValueError(f'need at least {settle_s + period_s:.3g} s of data, got {t_s[-1] - t_s[0]:.3g} s')
    keep = (t_s >= t0 - dt_s / 2) & (t_s < t0 + n_periods * period_s - dt_s / 2)
    f = np.asarray(freqs_hz, dtype=float)
    frf = estimate_frf(torque_ref_nm[keep], spring_torque_nm[keep], f, dt_s, float(t_s[keep][0]))
    bw, phase = bandwidth_from_frf(f, frf)
    return {'bandwidth_hz': bw, 'phase_at_bandwidth_deg': phase, 'frf_periods': n_periods,
            'frf_freqs_hz': f.tolist(), 'frf_gain_db': (20 * np.log10(np.abs(frf))).tolist(),
            'frf_phase_deg': np.degrees(np.unwrap(np.angle(frf))).tolist()}


def torque_metrics(joints: Sequence[str], torque_nm: np.ndarray, prefix: str = 'interaction_torque',
                   unit: str = 'nm') -> Dict:
    """Peak |tau| and RMS tau per joint (columns of torque_nm), N*m (N for unit='n', the pelvis)."""
    out: Dict = {}
    for k, joint in enumerate(joints):
        x = torque_nm[:, k]
        out[f'{prefix}_peak_{unit}.{joint}'] = float(np.max(np.abs(x))) if x.size else None
        out[f'{prefix}_rms_{unit}.{joint}'] = float(np.sqrt(np.mean(x ** 2))) if x.size else None
    return out


def envelope_metrics(t_s: np.ndarray, deviation_rad: np.ndarray, start_s: float, window_s: float = 0.25,
                     first_window_s: float = 0.1) -> Dict:
    """Growth or decay of an oscillation: window maxima of |deviation| after start_s (rad)."""
    sel = t_s >= start_s
    t, e = t_s[sel] - start_s, np.abs(deviation_rad[sel])
    n_win = int(t[-1] // window_s) if t.size else 0
    if n_win < 4:
        raise ValueError(f'need at least {4 * window_s} s after the excitation, got {t[-1] if t.size else 0:.3g} s')
    peaks = np.array([e[(t >= i * window_s) & (t < (i + 1) * window_s)].max() for i in range(n_win)])
    rate = float(np.polyfit((np.arange(n_win) + 0.5) * window_s, np.log(np.maximum(peaks, 1e-12)), 1)[0])
    first = float(e[t < first_window_s].max())
    early, late = peaks[1:max(2, n_win // 3)].max(), peaks[-max(1, n_win // 3):].max()
    return {'oscillation_envelope_ratio': float(late / max(first, 1e-12)), 'oscillation_growth_rate_1_s': rate,
            'oscillation_peak_first_rad': first, 'oscillation_peak_early_rad': float(early),
            'oscillation_peak_late_rad': float(late), 'oscillation_grows': bool(late > first),
            'envelope_window_peaks_rad': peaks.tolist(), 'envelope_window_s': window_s}
