"""Metrics of a knee_assist session, from time series (pure numpy; no ROS, no bag I/O).

The definitions are the contract of `metrics.json` (docs/interfaces.md):
- oscillator_convergence_time_s: first time after which |omega - omega_true| <= 5 % of omega_true
  holds until the end of the run (null if it does not hold at the end);
- angle_estimate_rms_error_rad, human_torque_rms_nm, interaction_force_rms_n: RMS over the
  last 20 % of the run (the learning transient is excluded from all three).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np

CONVERGENCE_BAND = 0.05
STEADY_FRACTION = 0.2


@dataclass
class KneeSeries:
    """Time series of one session; times in s on the simulation clock."""

    t_state: np.ndarray              # joint-state stamps
    angle_rad: np.ndarray            # orthosis angle
    force_n: np.ndarray              # measured interaction force, same stamps as t_state
    t_truth: np.ndarray              # ground-truth stamps
    human_torque_nm: np.ndarray
    true_frequency_rad_s: np.ndarray
    t_osc: np.ndarray                # oscillator-state stamps
    frequency_rad_s: np.ndarray      # learned omega of the first oscillator
    estimated_angle_rad: np.ndarray
    t_terms: np.ndarray              # knee_assistance terms stamps
    assist_torque_nm: np.ndarray
    total_torque_nm: np.ndarray


def rms(values: np.ndarray) -> Optional[float]:
    """Root mean square, or None for no samples."""
    return float(np.sqrt(np.mean(np.square(values)))) if len(values) else None


def steady_mask(t: np.ndarray, t_end: float, t_start: float) -> np.ndarray:
    """Samples in the last STEADY_FRACTION of [t_start, t_end]."""
    return t >= t_end - STEADY_FRACTION * (t_end - t_start)


def aligned(t_from: np.ndarray, values: np.ndarray, t_to: np.ndarray) -> np.ndarray:
    """values sampled at t_from, looked up at t_to (previous sample: zero-order hold)."""
    idx = np.clip(np.searchsorted(t_from, t_to, side='right') - 1, 0, len(t_from) - 1)
    return values[idx]


def convergence_time(t: np.ndarray, value: np.ndarray, target: np.ndarray,
                     band: float = CONVERGENCE_BAND) -> Optional[float]:
    """First time after which |value - target| <= band*|target| holds to the end."""
    outside = np.abs(value - target) > band * np.abs(target)
    if not len(t) or outside[-1]:
        return None
    last_out = np.flatnonzero(outside)
    return float(t[0] if not len(last_out) else t[last_out[-1] + 1])


def knee_metrics(s: KneeSeries) -> Dict[str, Optional[float]]:
    """The knee_assist metrics (without the simulator's deadline misses / real-time factor)."""
    if not len(s.t_state):
        raise ValueError('no joint states in the session')
    t0, t1 = float(s.t_state[0]), float(s.t_state[-1])
    out: Dict[str, Optional[float]] = {
        'duration_s': t1 - t0,
        'oscillator_final_frequency_rad_s': float(s.frequency_rad_s[-1]) if len(s.t_osc) else None,
        'oscillator_convergence_time_s': None,
        'angle_estimate_rms_error_rad': None,
        'human_torque_rms_nm': rms(s.human_torque_nm[steady_mask(s.t_truth, t1, t0)]),
        'interaction_force_rms_n': rms(s.force_n[steady_mask(s.t_state, t1, t0)]),
    }
    if len(s.t_osc) and len(s.t_truth):
        truth = aligned(s.t_truth, s.true_frequency_rad_s, s.t_osc)
        out['oscillator_convergence_time_s'] = convergence_time(s.t_osc, s.frequency_rad_s, truth)
        angle = aligned(s.t_state, s.angle_rad, s.t_osc)
        mask = steady_mask(s.t_osc, t1, t0)
        out['angle_estimate_rms_error_rad'] = rms((s.estimated_angle_rad - angle)[mask])
    if len(s.t_terms):
        out['assist_torque_rms_nm'] = rms(s.assist_torque_nm[steady_mask(s.t_terms, t1, t0)])
    return out
