"""Desired knee movements of the simulated wearer, with ground truth.

Implements the reference movements of report §3.3: a sinusoid
theta_d(t) = offset + A sin(omega t) (simulation 1), a frequency step with
phase continuity (simulation 2: omega = 2 pi -> pi at 40 s) and a
multi-harmonic movement (report §4.2.3, "more than one frequency component").

Ground truth: the movement frequency is d(phase)/dt in rad/s and the phase is
wrapped to [0, 2 pi). For 'multi' both refer to the first harmonic listed
(our choice: the fundamental the oscillator is expected to lock onto).
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Tuple

_TWO_PI = 2.0 * math.pi
_KINDS = ('sine', 'step', 'multi')


@dataclass(frozen=True)
class MovementConfig:
    """Desired movement theta_d(t); angles in rad (0 = shank hanging down, + = extension)."""

    kind: str = 'sine'                     # 'sine' | 'step' | 'multi'
    amplitude_rad: float = 0.44            # sine/step amplitude, rad (25 deg)
    frequency_hz: float = 0.6              # sine/step initial frequency, Hz
    offset_rad: float = 0.0                # constant offset, rad (all kinds)
    phase_rad: float = 0.0                 # sine/step initial phase, rad
    step_time_s: float = 10.0              # 'step': time of the frequency step, s
    frequency_after_step_hz: float = 0.3   # 'step': frequency after the step, Hz
    # 'multi': ((amplitude_rad, frequency_hz, phase_rad), ...)
    harmonics: Tuple[Tuple[float, float, float], ...] = ((0.3, 0.5, 0.0), (0.1, 1.0, 0.0))

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f'kind must be one of {_KINDS}, got {self.kind!r}')
        for name in ('amplitude_rad', 'frequency_hz', 'offset_rad', 'phase_rad',
                     'step_time_s', 'frequency_after_step_hz'):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f'{name} must be finite, got {getattr(self, name)}')
        if self.amplitude_rad < 0.0:
            raise ValueError(f'amplitude_rad must be >= 0, got {self.amplitude_rad}')
        if self.frequency_hz <= 0.0:
            raise ValueError(f'frequency_hz must be > 0, got {self.frequency_hz}')
        if self.frequency_after_step_hz <= 0.0:
            raise ValueError('frequency_after_step_hz must be > 0, '
                             f'got {self.frequency_after_step_hz}')
        if self.step_time_s < 0.0:
            raise ValueError(f'step_time_s must be >= 0, got {self.step_time_s}')
        if len(self.harmonics) == 0:
            raise ValueError('harmonics must hold at least one (amplitude, frequency, phase)')
        for h in self.harmonics:
            if len(h) != 3 or not all(math.isfinite(v) for v in h):
                raise ValueError(f'harmonics must be finite (amp, freq, phase) triples, got {h}')
            if h[0] < 0.0 or h[1] <= 0.0:
                raise ValueError(f'harmonics must have amplitude >= 0 and frequency > 0, got {h}')


class DesiredMovement:
    """Evaluates theta_d(t) and its analytic derivatives (report §3.3)."""

    def __init__(self, config: MovementConfig) -> None:
        self.config = config
        self._w0 = _TWO_PI * config.frequency_hz
        self._w1 = _TWO_PI * config.frequency_after_step_hz
        self._harm = tuple((a, _TWO_PI * f, p) for a, f, p in config.harmonics)

    def phase_and_frequency(self, t_s: float) -> Tuple[float, float]:
        """Unwrapped phase (rad) and frequency (rad/s) of the (fundamental) movement at t_s."""
        c = self.config
        if c.kind == 'multi':
            _, w, p = self._harm[0]
            return w * t_s + p, w
        if c.kind == 'step' and t_s >= c.step_time_s:
            # Phase continuity: phi(t) = phi(ts) + w1 (t - ts).
            return c.phase_rad + self._w0 * c.step_time_s + self._w1 * (t_s - c.step_time_s), self._w1
        return c.phase_rad + self._w0 * t_s, self._w0

    def evaluate(self, t_s: float) -> Tuple[float, float, float, float, float]:
        """Desired movement at time t_s.

        Args:
            t_s: time, s.
        Returns:
            (angle_rad, velocity_rad_s, acceleration_rad_s2, frequency_rad_s, phase_rad),
            phase wrapped to [0, 2 pi).
        """
        c = self.config
        phi, w = self.phase_and_frequency(t_s)
        if c.kind == 'multi':
            ang, vel, acc = c.offset_rad, 0.0, 0.0
            for a, wi, p in self._harm:
                ph = wi * t_s + p
                s, co = math.sin(ph), math.cos(ph)
                ang += a * s
                vel += a * wi * co
                acc -= a * wi * wi * s
        else:
            a = c.amplitude_rad
            s, co = math.sin(phi), math.cos(phi)
            ang = c.offset_rad + a * s
            vel = a * w * co
            acc = -a * w * w * s
        return ang, vel, acc, w, phi % _TWO_PI
