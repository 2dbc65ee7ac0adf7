"""Reference signals for the SEA joints: impedance trajectories and a torque multisine.

Pure functions of time (s) with the joint_impedance node's parameters:
- impedance trajectory about a hold posture phi_0 (thesis Fig. 2.4 with phi_L,ref):
  'hold' phi_ref = phi_0 + offset; 'sine' phi_ref = phi_0 + offset + A sin(2 pi f t);
  'step' phi_ref = phi_0 + offset + A for t >= t_step (excites the SEA-T9 test);
- torque multisine for the force-loop frequency response (thesis §2.4.1, spec SEA-T7):
  equal amplitudes with Schroeder phases at the multiples of 1/period in [f_min, f_max]
  (same phases as rehab_control.core.frequency_response.multisine).
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Tuple

import numpy as np

TRAJECTORIES = ('hold', 'sine', 'step')


@dataclass(frozen=True)
class TrajectoryConfig:
    """Impedance reference trajectory about the posture held at the first sample."""

    kind: str = 'hold'
    offset_rad: float = 0.0          # added to the held posture, rad
    amplitude_rad: float = 0.0       # sine amplitude or step size, rad
    frequency_hz: float = 0.5        # sine frequency, Hz
    step_time_s: float = 0.5         # step time, s

    def __post_init__(self) -> None:
        if self.kind not in TRAJECTORIES:
            raise ValueError(f'kind must be one of {TRAJECTORIES}, got {self.kind!r}')
        for name in ('offset_rad', 'amplitude_rad', 'frequency_hz', 'step_time_s'):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f'{name} must be finite, got {getattr(self, name)!r}')
        if self.frequency_hz <= 0.0:
            raise ValueError(f'frequency_hz must be > 0, got {self.frequency_hz!r}')


def trajectory(config: TrajectoryConfig, t_s: float) -> Tuple[float, float]:
    """(angle offset from the held posture in rad, velocity in rad/s) at time t_s."""
    c = config
    if c.kind == 'sine':
        w = 2.0 * math.pi * c.frequency_hz
        return c.offset_rad + c.amplitude_rad * math.sin(w * t_s), c.amplitude_rad * w * math.cos(w * t_s)
    if c.kind == 'step' and t_s >= c.step_time_s:
        return c.offset_rad + c.amplitude_rad, 0.0
    return c.offset_rad, 0.0


@dataclass(frozen=True)
class MultisineConfig:
    """Periodic torque excitation (Schroeder phases), Nm per component."""

    amplitude_nm: float = 0.3
    f_min_hz: float = 1.0
    f_max_hz: float = 30.0
    period_s: float = 1.0

    def __post_init__(self) -> None:
        if not (self.amplitude_nm >= 0.0 and self.period_s > 0.0 and 0.0 < self.f_min_hz <= self.f_max_hz):
            raise ValueError('multisine needs amplitude_nm >= 0, period_s > 0 and 0 < f_min_hz <= f_max_hz, '
                             f'got {self}')
        if self.frequencies_hz().size == 0:
            raise ValueError(f'no multiple of 1/period_s lies in [f_min_hz, f_max_hz], got {self}')


    def frequencies_hz(self) -> np.ndarray:
        """Excited frequencies: k/period_s within [f_min_hz, f_max_hz], Hz."""
        k = np.arange(math.ceil(self.f_min_hz * self.period_s - 1e-9),
                      math.floor(self.f_max_hz * self.period_s + 1e-9) + 1)
        return k[k > 0] / self.period_s


def multisine_torque(config: MultisineConfig, t_s: float) -> float:
    """Torque reference at t_s, Nm (thesis §2.4.1 identification input, spec SEA-T7)."""
    f = config.frequencies_hz()
    k = np.arange(1, f.size + 1)
    phase = -math.pi * k * (k - 1) / f.size
    return float(config.amplitude_nm * np.sin(2.0 * math.pi * f * t_s + phase).sum())
