"""Knee movement estimator: adaptive oscillator + signal estimator of report §3.2.1.

Implements report eqs. (3.2)-(3.6) on top of the adaptive Hopf oscillator
(eqs. (2.1)-(2.3)): teaching signal F = theta - theta_hat, offset learning
alpha_0' = (eta / 2) F (3.2), amplitude learning alpha_1' = eta x F (3.3),
estimate theta_hat = alpha_0 + alpha_1 x (3.4).

Documented choices and deviations:

* Velocity and acceleration signs: on the limit cycle x' = -omega y and
  x'' = -omega^2 x, so theta_hat' = -alpha_1 omega y and
  theta_hat'' = -alpha_1 omega^2 x. Report eqs. (3.5)-(3.6) drop the minus signs;
  the report's own C code (Appendix [6], Learned_Signal) keeps them. We implement
  the correct derivatives (limit-cycle form, ignoring the slow alpha'/omega' terms).
* n_oscillators > 1: the Fig. 2.5 pool in its harmonic form, theta_hat =
  alpha_0 + sum_i alpha_i x_i with omega_i = i omega_1 (only omega_1 learns; the free
  pool let both oscillators settle on the dominant component of a 2-harmonic knee
  signal in our tests). Velocity/acceleration are summed in the same limit-cycle
  form. Oscillator 1 (index 0) gives ``frequency_rad_s`` and ``phase_rad``.
* Amplitude normalisation (default ON): the forcing of x and omega uses
  F / max(sum |alpha_i|, amplitude_floor_rad) (Ronsse et al. 2011), so that
  frequency learning is as fast for a +/-20 deg movement as for a +/-90 deg one.
* Phase: phase_rad = atan2(y, x) wrapped to [0, 2 pi), so that on the limit cycle
  theta_hat = alpha_0 + alpha_1 cos(phase_rad).
* Defaults: epsilon = 4, gamma = 8, mu = 1, eta = 2 1/s, chosen so that report
  Simulation 1 (pi/2 sin 2 pi t, omega(0) = 7) converges well within the report's
  25 s and knee movements of +/-20..90 deg at 0.3-1.5 Hz converge within 30 s.
  The report's code uses gamma = 1 and does not state eta.
* Bad input: a non-finite angle or dt raises ValueError and leaves the state
  unchanged (the ROS node validates first, drops and counts). dt <= 0 is ignored
  (the last estimate is returned); dt > max_step_s is sub-stepped.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from rehab_estimation.core.hopf_oscillator import check_frequency_range, check_positive
from rehab_estimation.core.oscillator_pool import AdaptiveOscillatorPool, OscillatorPoolConfig

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class MovementEstimatorConfig:
    """Parameters of the report §3.2.1 learning block."""

    n_oscillators: int = 1  # number of oscillators (1 = report's estimator)
    epsilon: float = 4.0  # coupling constant epsilon, eqs. (2.1), (2.3) (1/s)
    mu: float = 1.0  # squared limit-cycle radius (dimensionless)
    gamma: float = 8.0  # radial relaxation rate (1/s)
    eta: float = 2.0  # offset/amplitude learning rate, eqs. (3.2)-(3.3) (1/s)
    initial_frequency_rad_s: float = 2.0 * math.pi  # omega(0) of oscillator 1 (rad/s)
    frequency_min_rad_s: float = 0.5  # lower clamp on every omega_i (rad/s)
    frequency_max_rad_s: float = 60.0  # upper clamp on every omega_i (rad/s)
    normalise_by_amplitude: bool = True  # F~ = F / max(sum|alpha_i|, floor)
    amplitude_floor_rad: float = 0.1  # floor of the normaliser (rad)
    coupling_tau: float = 0.0  # pool phase coupling tau, only n > 1 (1/s)
    max_step_s: float = 0.005  # longest single RK4 step (s)

    def __post_init__(self) -> None:
        """Validate every field, raising ValueError naming it."""
        if isinstance(self.n_oscillators, bool) or not isinstance(self.n_oscillators, int) \
                or self.n_oscillators < 1:
            raise ValueError(f'n_oscillators must be an int >= 1, got {self.n_oscillators!r}')
        for name in ('epsilon', 'mu', 'gamma', 'eta', 'amplitude_floor_rad', 'max_step_s'):
            check_positive(name, getattr(self, name))
        if not (math.isfinite(self.coupling_tau) and self.coupling_tau >= 0.0):
            raise ValueError(f'coupling_tau must be finite and >= 0, got {self.coupling_tau!r}')
        check_frequency_range(self.frequency_min_rad_s, self.frequency_max_rad_s,
                              (self.initial_frequency_rad_s,))
        top = self.n_oscillators * self.initial_frequency_rad_s
        if top > self.frequency_max_rad_s:
            raise ValueError('frequency_max_rad_s must be >= n_oscillators * initial_frequency'
                             f'_rad_s = {top!r}, got {self.frequency_max_rad_s!r}')

    def pool_config(self) -> OscillatorPoolConfig:
        """The equivalent OscillatorPoolConfig (offset learning on)."""
        w0 = self.initial_frequency_rad_s
        return OscillatorPoolConfig(
            initial_frequencies_rad_s=tuple(w0 * (i + 1) for i in range(self.n_oscillators)),
            epsilon=self.epsilon, mu=self.mu, gamma=self.gamma, eta=self.eta,
            coupling_tau=self.coupling_tau, learn_offset=True, harmonic=True,
            normalise_by_amplitude=self.normalise_by_amplitude,
            amplitude_floor=self.amplitude_floor_rad,
            frequency_min_rad_s=self.frequency_min_rad_s,
            frequency_max_rad_s=self.frequency_max_rad_s, max_step_s=self.max_step_s)


@dataclass(frozen=True)
class MovementEstimate:
    """Estimator output after one sample (report eqs. (3.4)-(3.6))."""

    frequency_rad_s: float  # omega of the main oscillator (rad/s)
    frequencies_rad_s: tuple[float, ...]  # omega_i of all oscillators (rad/s)
    phase_rad: float  # atan2(y, x) of the main oscillator, in [0, 2 pi) (rad)
    offset_rad: float  # alpha_0 (rad)
    amplitudes_rad: tuple[float, ...]  # alpha_i (rad)
    angle_rad: float  # theta_hat, eq. (3.4) (rad)
    velocity_rad_s: float  # theta_hat', eq. (3.5) with sign fixed (rad/s)
    acceleration_rad_s2: float  # theta_hat'', eq. (3.6) with sign fixed (rad/s^2)
    error_rad: float  # teaching signal F = theta - theta_hat at this sample (rad)


class MovementEstimator:
    """Learns frequency, offset and amplitude of a joint angle online (report §3.2.1)."""

    def __init__(self, config: MovementEstimatorConfig) -> None:
        """Build the oscillator pool from the config and reset."""
        self.config = config
        self._pool = AdaptiveOscillatorPool(config.pool_config())
        self._last_angle_rad = 0.0
        self._last: MovementEstimate = self._estimate()

    def reset(self) -> None:
        """Forget everything learned: back to omega(0), alpha = 0."""
        self._pool.reset()
        self._last_angle_rad = 0.0
        self._last = self._estimate()

    @property
    def last(self) -> MovementEstimate:
        """The most recent estimate."""
        return self._last

    def step(self, angle_rad: float, dt_s: float) -> MovementEstimate:
        """Feed one joint-angle sample taken dt_s after the previous one.

        Implements report eqs. (2.1)-(2.3), (3.2)-(3.6).

        Args:
            angle_rad: measured joint angle theta (rad).
            dt_s: time since the previous sample (s); <= 0 is ignored.
        Returns:
            The MovementEstimate at the time of this sample.
        """
        if not (math.isfinite(angle_rad) and math.isfinite(dt_s)):
            raise ValueError(f'angle_rad and dt_s must be finite, got {angle_rad!r}, {dt_s!r}')
        if dt_s <= 0.0:
            return self._last
        self._pool.step(angle_rad, dt_s)
        self._last_angle_rad = angle_rad
        self._last = self._estimate()
        return self._last

    def _estimate(self) -> MovementEstimate:
        """Evaluate eqs. (3.4)-(3.6) on the current pool state."""
        s, n = self._pool.state, self._pool.n
        angle = s[5 * n]
        vel = 0.0
        acc = 0.0
        for i in range(n):
            x, y, w, a = s[i], s[n + i], s[2 * n + i], s[3 * n + i]
            angle += a * x
            vel -= a * w * y
            acc -= a * w * w * x
        phase = math.atan2(s[n], s[0]) % TWO_PI
        if phase >= TWO_PI:
            phase = 0.0
        return MovementEstimate(
            frequency_rad_s=s[2 * n], frequencies_rad_s=self._pool.frequencies_rad_s(),
            phase_rad=phase, offset_rad=s[5 * n], amplitudes_rad=self._pool.amplitudes(),
            angle_rad=angle, velocity_rad_s=vel, acceleration_rad_s2=acc,
            error_rad=self._last_angle_rad - angle)
