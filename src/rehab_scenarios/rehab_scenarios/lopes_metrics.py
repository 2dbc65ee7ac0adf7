"""Metrics of the LOPES scenarios from arrays (no bag, no ROS): FRF bandwidth, torques, envelopes.

- sea_bandwidth (spec SEA-T7): FRF tau_L/tau_L,ref by least-squares sine fits at the multisine
  lines over whole periods after a settling time (rehab_control.core.frequency_response); the
  input is the reference the controller applied at each stamp, the output the spring torque
  stamped at the same tick. Linear-model expectation 14.6 Hz, -111 deg (thesis: 16 Hz, 112 deg).
- lopes_zero_torque (thesis §2.4.1, E5): peak and RMS spring (interaction) torque per joint.
- lopes_vmc (thesis §2.3.3, App. B): step height of one ankle = its highest point above the
  fully extended leg (z + L_thigh + L_shank, relative to the hip) in each complete stride
  after a start time, averaged, against the same quantity of the wearer's normal pattern.
- lopes_impedance (spec SEA-T9): envelope of the deviation from the reference after the step:
  ratio of the largest |deviation| in the last third to the largest in the first 0.1 s right
  after the step (< 1 decay, > 1 growth), and exponential rate from a log-linear fit of
  per-window maxima (> 0: growth; it saturates once the torque reference is clamped).
- every scenario (spec SEA-C3, controller at exactly 1 kHz of simulated time): the commands
  recorded on /lopes/command against the states on /joint_states, matched by header stamp (a
  command carries the stamp of the state it answers): command_rate_hz = (n - 1) / (last - first
  answered stamp) on the simulation clock, commands_missing = states never answered,
  commands_unmatched = command stamps no state had, commands_duplicated = conflicting repeated answers,
  commands_per_simulated_second = answered states in each whole second from the first state.
"""
from __future__ import annotations

from typing import Dict, Optional, Sequence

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


def command_rate_metrics(state_stamps_ns: np.ndarray, command_stamps_ns: np.ndarray,
                         command_payloads: Optional[Sequence[bytes]] = None) -> Dict:
    """Controller rate on the simulation clock from recorded header stamps (ns), spec SEA-C3.

    Args:
        state_stamps_ns: /joint_states stamps, ns (repeats allowed: one tick counts once).
        command_stamps_ns: /lopes/command stamps, ns (= the stamp of the state each answers).
        command_payloads: the commands' raw CDR, same order; an extra answer to a stamp that is
            byte-identical to the first is a re-sent answer (a re-sent state answered again).
    Returns:
        command_rate_hz (Hz; None with fewer than 2 answered states), commands_missing,
        commands_unmatched, commands_duplicated (extra answers that differ from the first; all
        extras without payloads), commands_resent, commands_per_simulated_second (counts).
    """
    states = np.unique(np.asarray(state_stamps_ns, dtype=np.int64))
    commands = np.asarray(command_stamps_ns, dtype=np.int64)
    unique = np.unique(commands)
    answered = np.intersect1d(states, unique)
    span_s = (answered[-1] - answered[0]) * 1e-9 if answered.size > 1 else 0.0
    per_second = []
    if states.size:
        n_seconds = int((states[-1] - states[0]) // 1_000_000_000)
        edges = states[0] + np.arange(n_seconds + 1, dtype=np.int64) * 1_000_000_000
        per_second = np.diff(np.searchsorted(answered, edges)).tolist()
    extra = int(commands.size - unique.size)
    resent = 0
    if command_payloads is not None:
        first: Dict[int, bytes] = {}
        for stamp, payload in zip(commands.tolist(), command_payloads):
            if stamp in first:
                resent += first[stamp] == payload
            else:
                first[stamp] = payload
    return {'command_rate_hz': float((answered.size - 1) / span_s) if span_s > 0 else None,
            'commands_missing': int(states.size - answered.size),
            'commands_unmatched': int(np.setdiff1d(unique, states).size),
            'commands_duplicated': extra - resent, 'commands_resent': resent,
            'commands_per_simulated_second': [int(n) for n in per_second]}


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


def step_height_metrics(t_s: np.ndarray, ankle_z_m: np.ndarray, normal_z_m: np.ndarray, phase_rad: np.ndarray,
                        start_s: float, leg_length_m: float) -> Dict:
    """Step height per complete stride (highest ankle point above full extension, m), leg vs normal pattern.

    A stride runs from one left heel strike (gait phase wrapping 2 pi -> 0) to the next; only strides
    starting at or after start_s count. Returns the mean over those strides and each stride's value.

    Args:
        t_s: stamps, s; ankle_z_m / normal_z_m: ankle height relative to the hip, m (same stamps).
        phase_rad: the wearer's gait phase, rad (0 = left heel strike).
        start_s: strides starting before this are skipped (start-up), s.
        leg_length_m: thigh + shank, m (z = -leg_length_m at full extension).
    """
    wraps = np.flatnonzero(np.diff(phase_rad) < -np.pi) + 1
    bounds = [(a, b) for a, b in zip(wraps[:-1], wraps[1:]) if t_s[a] >= start_s]
    if not bounds:
        raise ValueError(f'no complete stride after {start_s:.3g} s (run longer)')
    peaks = np.array([[ankle_z_m[a:b].max(), normal_z_m[a:b].max()] for a, b in bounds]) + leg_length_m
    sel = np.concatenate([np.arange(a, b) for a, b in bounds])
    height, normal = float(np.mean(peaks[:, 0])), float(np.mean(peaks[:, 1]))
    return {'step_height_m': height, 'normal_step_height_m': normal, 'step_height_error_m': normal - height,
            'stride_step_heights_m': peaks[:, 0].tolist(), 'strides_analysed': len(bounds),
            'ankle_height_rms_error_m': float(np.sqrt(np.mean((ankle_z_m[sel] - normal_z_m[sel]) ** 2)))}
