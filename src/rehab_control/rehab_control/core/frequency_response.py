"""Frequency-response estimation from time series and the -3 dB bandwidth (thesis §2.4.1).

The thesis identified the LOPES torque loop with Matlab `pem` (16 Hz, 112 deg lag). We use a
non-parametric method instead (our choice): a periodic multisine reference with
Schroeder phases, and a per-frequency linear least-squares sine fit of input and output
over an integer number of periods, H(f_k) = Y(f_k) / U(f_k). With exactly periodic data the
fit is leakage-free. The bandwidth is the frequency where |H| = 1/sqrt(2) (-3 dB of the
ideal tau_L = tau_L,ref), taken as the LAST downward crossing on the grid, so a low-frequency
dip or a resonance does not fool it, interpolated linearly in log-frequency.
"""

from __future__ import annotations

import math
from typing import Tuple

import numpy as np


def multisine(freqs_hz: np.ndarray, amplitude: float, dt_s: float,
              n_samples: int) -> np.ndarray:
    """Sum of equal-amplitude sines with Schroeder phases (low crest factor).

    Args:
        freqs_hz: component frequencies, Hz (use multiples of 1/period for periodicity).
        amplitude: amplitude of each component (e.g. Nm).
        dt_s: sample time, s. n_samples: number of samples.
    Returns:
        Signal of shape (n_samples,), sample i at time i*dt_s.
    """
    f = np.asarray(freqs_hz, dtype=float)
    if f.ndim != 1 or f.size == 0 or not np.all(f > 0):
        raise ValueError(f"freqs_hz must be a non-empty 1-D array of positive values, got {f}")
    if not (dt_s > 0 and n_samples > 0):
        raise ValueError(f"dt_s and n_samples must be > 0, got {dt_s!r}, {n_samples!r}")
    k = np.arange(1, f.size + 1)
    phase = -math.pi * k * (k - 1) / f.size
    t = np.arange(n_samples) * dt_s
    return amplitude * np.sin(2.0 * math.pi * np.outer(t, f) + phase).sum(axis=1)


def sine_fit(signal: np.ndarray, freqs_hz: np.ndarray, dt_s: float,
             t0_s: float = 0.0) -> np.ndarray:
    """Complex amplitudes c_k with signal ~ sum_k Re(c_k exp(j 2 pi f_k t)) + offset.

    Args:
        signal: samples, shape (M,). freqs_hz: fit frequencies, Hz, shape (K,).
        dt_s: sample time, s. t0_s: time of the first sample, s.
    Returns:
        Complex amplitudes, shape (K,) (same unit as the signal).
    """
    y = np.asarray(signal, dtype=float)
    f = np.asarray(freqs_hz, dtype=float)
    t = t0_s + np.arange(y.size) * dt_s
    arg = 2.0 * math.pi * np.outer(t, f)
    a = np.hstack([np.cos(arg), np.sin(arg), np.ones((y.size, 1))])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    return coef[:f.size] - 1j * coef[f.size:2 * f.size]


def estimate_frf(u: np.ndarray, y: np.ndarray, freqs_hz: np.ndarray, dt_s: float,
                 t0_s: float = 0.0) -> np.ndarray:
    """FRF H(f_k) = Y(f_k)/U(f_k) from input u and output y by least-squares sine fits.

    Args:
        u: input samples (e.g. tau_L,ref, Nm). y: output samples (e.g. tau_L, Nm).
        freqs_hz: excited frequencies, Hz. dt_s: sample time, s. t0_s: first sample time, s.
    Returns:
        Complex FRF, shape (K,).
    """
    uu, yy = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    if uu.shape != yy.shape or uu.ndim != 1:
        raise ValueError(f"u and y must be 1-D of equal length, got {uu.shape}, {yy.shape}")
    return sine_fit(yy, freqs_hz, dt_s, t0_s) / sine_fit(uu, freqs_hz, dt_s, t0_s)


def bandwidth_from_frf(freqs_hz: np.ndarray, frf: np.ndarray,
                       level_db: float = -3.0103) -> Tuple[float, float]:
    """-3 dB bandwidth and the phase there, from the last downward crossing of |H|.

    Args:
        freqs_hz: ascending frequencies, Hz. frf: complex FRF at those frequencies.
        level_db: crossing level in dB (default 20 log10(1/sqrt(2))).
    Returns:
        (bandwidth_hz, phase_at_bandwidth_deg), phase unwrapped from the lowest frequency
        and interpolated in log-frequency.
    Raises:
        ValueError: no downward crossing of the level inside the grid.
    """
    f = np.asarray(freqs_hz, dtype=float)
    h = np.asarray(frf, dtype=complex)
    if f.shape != h.shape or f.size < 2 or np.any(np.diff(f) <= 0) or np.any(f <= 0):
        raise ValueError("freqs_hz must be ascending positive and match frf in shape")
    mag_db = 20.0 * np.log10(np.abs(h))
    ph = np.degrees(np.unwrap(np.angle(h)))
    above = mag_db >= level_db
    idx = np.nonzero(above[:-1] & ~above[1:])[0]
    if idx.size == 0:
        raise ValueError(f"frf does not cross {level_db} dB downward inside the grid")
    i = int(idx[-1])
    lf = np.log10(f[i:i + 2])
    w = (level_db - mag_db[i]) / (mag_db[i + 1] - mag_db[i])
    f_bw = 10.0 ** (lf[0] + w * (lf[1] - lf[0]))
    return float(f_bw), float(ph[i] + w * (ph[i + 1] - ph[i]))
