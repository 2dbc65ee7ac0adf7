"""Normal walking pattern of the simulated LOPES wearer: joint angles versus gait phase.

The seeds give no gait data, so the pattern is an ASSUMPTION built from textbook normal-gait
curves (Winter, "Biomechanics and Motor Control of Human Movement", 4th ed. 2009, sagittal hip
and knee angles of natural-cadence walking; frontal hip angle from the same source, read
approximately). Key points (percent of the gait cycle, degrees) are listed below and fitted once,
at import, by least squares with N_HARMONICS Fourier harmonics, so the pattern and its phase
derivative are smooth and periodic:

    theta(phi) = a_0 + sum_k [a_k cos(k phi) + b_k sin(k phi)],  phi in [0, 2 pi), 0 = heel strike.

Signs follow the LOPES URDF: hip_flexion > 0 flexes (foot forward), knee_flexion > 0 flexes,
hip_abduction > 0 abducts. The right leg runs half a cycle behind the left one.

Speed dependence (ASSUMED, Grieve-type relation stride length ~ sqrt(speed)): stride length
L = 1.25 m * sqrt(v / 1 m/s), so stride frequency f = v / L = 0.8 Hz * sqrt(v), i.e. 0.88 Hz
(105 steps/min) at 1.2 m/s and 0.57 Hz at 0.5 m/s. The excursion about each joint's mean
scales with 0.6 + 0.4 min(v, 1.2)/1.2 (slow walking has smaller ranges). v = 0 means standing:
all desired angles 0 and the phase frozen.

Peak joint velocities of the pattern at 3 km/h (0.8333 m/s): knee 4.2 rad/s (terminal swing, 87 %
of the cycle; at most 3.6 rad/s in stance), hip flexion 2.4 rad/s. They set the zero-torque
interaction peaks: the SEA loop's residual there is tau_L = -b phi_L' with b = (P_i + v)/(1 + P_i P_o)
= 1.8 Nm s/rad (thesis gains, v = 4), i.e. ~7.9 Nm at the knee (docs/interfaces.md, lopes_sim notes;
test_lopes_zero_torque_peaks.py). Kept: the thesis's ~5 Nm (Fig. 2.8) is a joint moved by hand at
unstated velocities, not walking, so it gives no reason to change this pattern.

Stride-to-stride variability (ASSUMED, healthy stride-time CV of about 2 %): at every left heel
strike the stride time is redrawn as T (1 + cv N(0, 1)), clipped to +-20 %, from a seeded
generator, so runs with the same seed are identical.
"""
from __future__ import annotations

import math
from typing import Dict, Tuple

import numpy as np

N_HARMONICS = 4

#: (percent of the gait cycle, angle in degrees) key points, left leg, heel strike at 0 %.
KEY_POINTS_DEG: Dict[str, Tuple[Tuple[float, float], ...]] = {
    'hip_flexion': ((0, 30), (10, 27), (20, 20), (30, 11), (40, 3), (50, -6), (55, -9), (60, -6),
                    (65, 3), (70, 13), (75, 21), (80, 27), (85, 31), (90, 32), (95, 31)),
    'knee_flexion': ((0, 4), (5, 10), (10, 16), (15, 18), (20, 16), (30, 9), (40, 5), (45, 5),
                     (50, 8), (55, 15), (60, 28), (65, 45), (70, 57), (73, 60), (80, 53), (85, 39),
                     (90, 21), (95, 8)),
    'hip_abduction': ((0, 0), (10, -4), (20, -5), (30, -4), (40, -2), (50, 0), (60, 3), (70, 5),
                      (80, 4), (90, 2)),
}
#: joint kinds in the order of one leg's wearer DoFs (the exoskeleton's order: ab/ad, flex, knee).
LEG_KINDS: Tuple[str, ...] = ('hip_abduction', 'hip_flexion', 'knee_flexion')


def fit_fourier(points: Tuple[Tuple[float, float], ...], n_harmonics: int = N_HARMONICS) -> np.ndarray:
    """Least-squares Fourier coefficients [a_0, a_1, b_1, ..., a_n, b_n] in rad of key points.

    Args:
        points: (percent of cycle, angle in degrees) pairs.
        n_harmonics: number of harmonics n (needs len(points) >= 2 n + 1).
    """
    pct, deg = np.array(points, dtype=float).T
    if len(pct) < 2 * n_harmonics + 1:
        raise ValueError(f'need at least {2 * n_harmonics + 1} key points, got {len(pct)}')
    phi = 2.0 * math.pi * pct / 100.0
    cols = [np.ones_like(phi)]
    for k in range(1, n_harmonics + 1):
        cols += [np.cos(k * phi), np.sin(k * phi)]
    coef, *_ = np.linalg.lstsq(np.column_stack(cols), np.radians(deg), rcond=None)
    return coef


_COEF = {kind: fit_fourier(pts) for kind, pts in KEY_POINTS_DEG.items()}


def stride_frequency_hz(speed_m_s: float) -> float:
    """Stride frequency of normal walking at treadmill speed v: f = 0.8 Hz sqrt(v) (ASSUMED)."""
    if not (math.isfinite(speed_m_s) and speed_m_s >= 0.0):
        raise ValueError(f'walking speed must be finite and >= 0 m/s, got {speed_m_s!r}')
    return 0.8 * math.sqrt(speed_m_s)


def amplitude_scale(speed_m_s: float) -> float:
    """Scale of the joint excursions about their mean: 0.6 + 0.4 min(v, 1.2)/1.2 (ASSUMED)."""
    return 0.6 + 0.4 * min(speed_m_s, 1.2) / 1.2


class NormalGait:
    """Phase integrator and desired joint angles of both legs (see the module docstring).

    Desired vectors are ordered left (ab/ad, hip flexion, knee), right (the same), in rad.
    """

    def __init__(self, speed_m_s: float, stride_time_cv: float = 0.02, seed: int = 0) -> None:
        if not (math.isfinite(stride_time_cv) and 0.0 <= stride_time_cv <= 0.2):
            raise ValueError(f'stride_time_cv must be in [0, 0.2], got {stride_time_cv!r}')
        self.stride_time_cv = float(stride_time_cv)
        self._rng = np.random.default_rng(int(seed))
        self.phase_rad = 0.0
        self.strides = 0
        self._factor = 1.0
        self.set_speed(speed_m_s)
        self._k = np.arange(1, N_HARMONICS + 1, dtype=float)
        self._a0 = np.array([_COEF[kind][0] for kind in LEG_KINDS])
        self._ab = np.array([_COEF[kind][1:] for kind in LEG_KINDS])      # (3, 2n)
        self._basis = np.zeros((2 * N_HARMONICS, 4))   # columns: left, right, d/dphi left, right
        self._alt = np.repeat((-1.0) ** self._k, 2)
        self.desired_rad = np.zeros(6)
        self.desired_velocity_rad_s = np.zeros(6)
        self._evaluate()

    def set_speed(self, speed_m_s: float) -> None:
        """Change the walking speed; the phase stays continuous."""
        self.speed_m_s = float(speed_m_s)
        self.nominal_frequency_hz = stride_frequency_hz(speed_m_s)
        self.scale = amplitude_scale(speed_m_s) if speed_m_s > 0.0 else 0.0

    @property
    def frequency_rad_s(self) -> float:
        """Current phase rate d phi/dt of this stride, rad/s."""
        return 2.0 * math.pi * self.nominal_frequency_hz / self._factor

    def step(self, dt_s: float) -> None:
        """Advance the phase by dt_s; redraw the stride time at each left heel strike."""
        self.phase_rad += self.frequency_rad_s * dt_s
        if self.phase_rad >= 2.0 * math.pi:
            self.phase_rad -= 2.0 * math.pi
            self.strides += 1
            noise = self.stride_time_cv * float(self._rng.standard_normal()) if self.stride_time_cv else 0.0
            self._factor = min(max(1.0 + noise, 0.8), 1.2)
        self._evaluate()

    def leg_angles(self, phase_rad: float) -> Tuple[np.ndarray, np.ndarray]:
        """Desired (angles rad, d angle / d phase rad/rad) of one leg at its own phase."""
        kp = self._k * phase_rad
        basis = np.empty(2 * N_HARMONICS)
        dbasis = np.empty(2 * N_HARMONICS)
        basis[0::2], basis[1::2] = np.cos(kp), np.sin(kp)
        dbasis[0::2], dbasis[1::2] = -self._k * basis[1::2], self._k * basis[0::2]
        return self._a0 + self.scale * (self._ab @ basis), self.scale * (self._ab @ dbasis)

    def _evaluate(self) -> None:
        if self.speed_m_s <= 0.0:
            self.desired_rad[:] = 0.0
            self.desired_velocity_rad_s[:] = 0.0
            return
        # both legs at once: the right leg's harmonic k at phi + pi is (-1)^k times the left's
        kp = self._k * self.phase_rad
        b = self._basis
        b[0::2, 0], b[1::2, 0] = np.cos(kp), np.sin(kp)
        b[0::2, 2], b[1::2, 2] = -self._k * b[1::2, 0], self._k * b[0::2, 0]
        b[:, 1] = self._alt * b[:, 0]
        b[:, 3] = self._alt * b[:, 2]
        out = self._ab @ b                                        # (3, 4)
        self.desired_rad[:3] = self._a0 + self.scale * out[:, 0]
        self.desired_rad[3:] = self._a0 + self.scale * out[:, 1]
        w = self.scale * self.frequency_rad_s
        self.desired_velocity_rad_s[:3] = w * out[:, 2]
        self.desired_velocity_rad_s[3:] = w * out[:, 3]
