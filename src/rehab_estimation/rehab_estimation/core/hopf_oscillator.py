"""Adaptive-frequency Hopf oscillator (single unit).

Implements report eqs. (2.1)-(2.3) (Righetti, Buchli & Ijspeert 2006, report ref. [3]):

    x' = gamma (mu - r^2) x - omega y + epsilon F
    y' = gamma (mu - r^2) y + omega x
    omega' = -epsilon F y / r

Design choices (the report is silent or its code is not good enough):

* Integration: classical RK4 over each control period, with the input F interpolated
  linearly between the previous and the current sample (first-order hold over the
  interval that just ended), so the returned state belongs to the time of the
  current sample. The report's C code (Appendix [6]) uses forward Euler; for the
  rotation part Euler multiplies the radius by sqrt(1 + (omega dt)^2) per step, which the
  radial term can only balance at r^2 ~ mu + omega^2 dt / (2 gamma): at 1 kHz,
  omega = 30 rad/s and the code's gamma = 1 that is a ~20 % amplitude bias that
  also biases the learned alpha. RK4's local error is O((omega dt)^5), i.e. ~1e-8 per
  step at omega dt = 0.03, for 4 scalar evaluations per step.
* Long periods are sub-stepped so that no RK4 step exceeds ``max_step_s``;
  dt <= 0 (duplicate or out-of-order stamps) is ignored.
* Frequency safety: after every RK4 step omega is clamped to
  [frequency_min_rad_s, frequency_max_rad_s]. The report's code instead resets
  omega to 10 rad/s when omega <= 0.1, which jumps the estimate; clamping is
  continuous and keeps the oscillator learning from the boundary.
* r -> 0 guard: y / r uses max(r, R_FLOOR); at r = 0 the Hopf term re-excites the
  oscillator, so no reset is needed.
* Non-finite input or dt raises ValueError and leaves the state unchanged.
* gamma = 8, mu = 1 as in Righetti et al. 2006; epsilon defaults to 1 (report §2.3.1).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

R_FLOOR = 1e-9  # smallest radius used in divisions (dimensionless state units)


def check_positive(name: str, value: float) -> None:
    """Raise ValueError unless ``value`` is finite and > 0."""
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f'{name} must be finite and > 0, got {value!r}')


def check_frequency_range(f_min: float, f_max: float, initial: tuple[float, ...],
                          initial_name: str = 'initial_frequency_rad_s') -> None:
    """Validate a frequency range and the initial frequencies in it, all rad/s."""
    check_positive('frequency_min_rad_s', f_min)
    check_positive('frequency_max_rad_s', f_max)
    if f_max <= f_min:
        raise ValueError(f'frequency_max_rad_s must be > frequency_min_rad_s, got {f_max!r}')
    for w in initial:
        if not (math.isfinite(w) and f_min <= w <= f_max):
            raise ValueError(f'{initial_name} must lie in [frequency_min_rad_s, '
                             f'frequency_max_rad_s], got {w!r}')


@dataclass(frozen=True)
class HopfOscillatorConfig:
    """Parameters of report eqs. (2.1)-(2.3)."""

    epsilon: float = 1.0  # coupling constant epsilon (1/s per unit of F)
    mu: float = 1.0  # squared limit-cycle radius mu (dimensionless)
    gamma: float = 8.0  # radial relaxation rate gamma (1/s)
    initial_frequency_rad_s: float = 10.0  # omega(0) (rad/s)
    frequency_min_rad_s: float = 0.1  # lower clamp on omega (rad/s)
    frequency_max_rad_s: float = 100.0  # upper clamp on omega (rad/s)
    max_step_s: float = 0.005  # longest single RK4 step (s)

    def __post_init__(self) -> None:
        """Validate every field, raising ValueError naming it."""
        for name in ('epsilon', 'mu', 'gamma', 'max_step_s'):
            check_positive(name, getattr(self, name))
        check_frequency_range(self.frequency_min_rad_s, self.frequency_max_rad_s,
                              (self.initial_frequency_rad_s,))


def hopf_derivatives(x: float, y: float, omega_rad_s: float, forcing: float,
                     epsilon: float, mu: float, gamma: float) -> tuple[float, float, float]:
    """Right-hand side of the adaptive Hopf oscillator.

    Implements report eqs. (2.1)-(2.3).

    Args:
        x, y: oscillator state (dimensionless).
        omega_rad_s: intrinsic frequency (rad/s).
        forcing: teaching input F(t) (any unit; epsilon carries 1/unit).
        epsilon, mu, gamma: see HopfOscillatorConfig.
    Returns:
        (dx/dt, dy/dt, domega/dt) in 1/s, 1/s, rad/s^2.
    """
    r2 = x * x + y * y
    radial = gamma * (mu - r2)
    r = max(math.sqrt(r2), R_FLOOR)
    return (radial * x - omega_rad_s * y + epsilon * forcing,
            radial * y + omega_rad_s * x,
            -epsilon * forcing * y / r)


class AdaptiveHopfOscillator:
    """One adaptive Hopf oscillator driven by an external input F (report §2.2.1)."""

    def __init__(self, config: HopfOscillatorConfig) -> None:
        """Store the config and reset the state to (sqrt(mu), 0, omega(0))."""
        self.config = config
        self.x = 0.0
        self.y = 0.0
        self.omega_rad_s = 0.0
        self._prev_forcing: float | None = None
        self.reset()

    def reset(self) -> None:
        """Return to x = sqrt(mu), y = 0, omega = omega(0); forget the last input."""
        self.x = math.sqrt(self.config.mu)
        self.y = 0.0
        self.omega_rad_s = self.config.initial_frequency_rad_s
        self._prev_forcing = None

    def step(self, forcing: float, dt_s: float) -> float:
        """Advance by dt_s with F interpolated from the previous to this sample.

        Implements report eqs. (2.1)-(2.3), RK4 (see module docstring).

        Args:
            forcing: F at the end of the interval.
            dt_s: time since the previous sample (s); ignored if <= 0.
        Returns:
            omega after the step (rad/s).
        """
        if not (math.isfinite(forcing) and math.isfinite(dt_s)):
            raise ValueError(f'forcing and dt_s must be finite, got {forcing!r}, {dt_s!r}')
        if dt_s <= 0.0:
            return self.omega_rad_s
        c = self.config
        f_prev = forcing if self._prev_forcing is None else self._prev_forcing
        n_sub = max(1, math.ceil(dt_s / c.max_step_s - 1e-9))
        h = dt_s / n_sub
        x, y, w = self.x, self.y, self.omega_rad_s
        eps, mu, gam = c.epsilon, c.mu, c.gamma
        for k in range(n_sub):
            f0 = f_prev + (forcing - f_prev) * k / n_sub
            f1 = f_prev + (forcing - f_prev) * (k + 1) / n_sub
            fm = 0.5 * (f0 + f1)
            a1, b1, c1 = hopf_derivatives(x, y, w, f0, eps, mu, gam)
            a2, b2, c2 = hopf_derivatives(x + 0.5 * h * a1, y + 0.5 * h * b1,
                                          w + 0.5 * h * c1, fm, eps, mu, gam)
            a3, b3, c3 = hopf_derivatives(x + 0.5 * h * a2, y + 0.5 * h * b2,
                                          w + 0.5 * h * c2, fm, eps, mu, gam)
            a4, b4, c4 = hopf_derivatives(x + h * a3, y + h * b3, w + h * c3, f1, eps, mu, gam)
            x += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            y += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
            w += h / 6.0 * (c1 + 2.0 * c2 + 2.0 * c3 + c4)
            w = min(max(w, c.frequency_min_rad_s), c.frequency_max_rad_s)
        self.x, self.y, self.omega_rad_s = x, y, w
        self._prev_forcing = forcing
        return w
