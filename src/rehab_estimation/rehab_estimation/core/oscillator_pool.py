"""Pool of coupled adaptive Hopf oscillators that learns a periodic signal.

Implements the equations of report Fig. 2.5 (Righetti & Ijspeert 2006; Buchli,
Righetti & Ijspeert 2008, report ref. [2]), for i = 0 .. n-1:

    x_i' = gamma (mu - r_i^2) x_i - omega_i y_i + epsilon F~ + tau sin(R_i - phi_i)
    y_i' = gamma (mu - r_i^2) y_i + omega_i x_i
    omega_i' = -epsilon F~ y_i / r_i
    alpha_i' = eta x_i F
    phi_i' = sin(R_i - phi_i),   R_i = (omega_i / omega_0) theta_0 - theta_i
    theta_i = sgn(x_i) acos(-y_i / r_i)
    F = P_teach - Q_learned,   Q_learned = alpha_off + sum_i alpha_i x_i

Interpretations and extensions (documented choices):

* Phase coupling: the report prints tau sin(theta_i - phi_i) in x_i'. Read literally it
  is a forcing at omega_i that does not depend on the other oscillators; we follow
  Righetti & Ijspeert 2006, where the argument is the phase difference
  R_i = (omega_i / omega_0) theta_0 - theta_i, the same quantity phi_i' tracks.
  Oscillator 0 is the reference: phi_0 = 0 and it gets no tau term. tau defaults
  to 0: frequency and amplitude learning do not need it; it only fixes the relative
  phases for playback of harmonic signals.
* Offset (report eq. (3.2)): with ``learn_offset`` an offset alpha_off is learned with
  alpha_off' = (eta / 2) F and added to Q_learned (the report writes tau/2; the
  learning rate is called eta here, as in eq. (3.3) alpha' = eta x F).
* Amplitude normalisation (``normalise_by_amplitude``): F~ = F / max(sum |alpha_i|,
  amplitude_floor) in the x and omega equations (Ronsse et al. 2011), so that the
  frequency-learning speed does not scale with the movement amplitude. Without it
  F~ = F (report eqs. (2.1), (2.3)). alpha_i' always uses the raw F.
* Harmonic pool (``harmonic``, used by the movement estimator for n > 1): omega_i is
  tied to (i + 1) omega_0 and only omega_0 learns (as in Ronsse et al. 2011); the
  free Fig. 2.5 pool can let two oscillators settle on the same dominant component
  of a gait-like signal. Harmonics are not clamped to frequency_max_rad_s.
* Integration: RK4 on all 5 n + 1 states at once, input interpolated linearly over
  the last interval, sub-stepping above ``max_step_s``, dt <= 0 ignored, omega_i
  clamped to the frequency range after each RK4 step, y/r guarded at r -> 0,
  non-finite input raises ValueError (see hopf_oscillator for the reasons).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from rehab_estimation.core.hopf_oscillator import R_FLOOR, check_frequency_range, check_positive


@dataclass(frozen=True)
class OscillatorPoolConfig:
    """Parameters of the report Fig. 2.5 pool."""

    initial_frequencies_rad_s: tuple[float, ...] = (10.0, 20.0, 30.0)  # omega_i(0), rad/s
    epsilon: float = 0.9  # coupling constant epsilon (1/s per unit of F~)
    mu: float = 1.0  # squared limit-cycle radius (dimensionless)
    gamma: float = 8.0  # radial relaxation rate (1/s)
    eta: float = 0.5  # amplitude learning rate eta (1/s)
    coupling_tau: float = 0.0  # phase coupling strength tau (1/s)
    learn_offset: bool = False  # learn alpha_off, report eq. (3.2)
    harmonic: bool = False  # omega_i = (i + 1) omega_0, only omega_0 learns
    normalise_by_amplitude: bool = False  # F~ = F / max(sum|alpha_i|, floor)
    amplitude_floor: float = 0.1  # floor of the normaliser (unit of P_teach)
    frequency_min_rad_s: float = 0.1  # lower clamp on omega_i (rad/s)
    frequency_max_rad_s: float = 100.0  # upper clamp on omega_i (rad/s)
    max_step_s: float = 0.005  # longest single RK4 step (s)

    def __post_init__(self) -> None:
        """Validate every field, raising ValueError naming it."""
        if len(self.initial_frequencies_rad_s) < 1:
            raise ValueError('initial_frequencies_rad_s must hold >= 1 frequency, got '
                             f'{self.initial_frequencies_rad_s!r}')
        for name in ('epsilon', 'mu', 'gamma', 'eta', 'amplitude_floor', 'max_step_s'):
            check_positive(name, getattr(self, name))
        if not (math.isfinite(self.coupling_tau) and self.coupling_tau >= 0.0):
            raise ValueError(f'coupling_tau must be finite and >= 0, got {self.coupling_tau!r}')
        check_frequency_range(self.frequency_min_rad_s, self.frequency_max_rad_s,
                              tuple(self.initial_frequencies_rad_s), 'initial_frequencies_rad_s')


def hopf_phase(x: float, y: float) -> float:
    """Phase theta = sgn(x) acos(-y / r) of report Fig. 2.5 (rad, in [-pi, pi])."""
    r = max(math.sqrt(x * x + y * y), R_FLOOR)
    c = min(1.0, max(-1.0, -y / r))
    return math.copysign(math.acos(c), x)


class AdaptiveOscillatorPool:
    """Coupled adaptive oscillators learning P_teach as alpha_off + sum alpha_i x_i.

    State layout (flat list, preallocated): x[0:n], y[n:2n], omega[2n:3n],
    alpha[3n:4n], phi[4n:5n], alpha_off[5n].
    """

    def __init__(self, config: OscillatorPoolConfig) -> None:
        """Allocate state and RK4 buffers, then reset()."""
        self.config = config
        self.n = len(config.initial_frequencies_rad_s)
        size = 5 * self.n + 1
        self.state = [0.0] * size
        self._k = [[0.0] * size for _ in range(4)]
        self._tmp = [0.0] * size
        self._prev_input: float | None = None
        self.reset()

    def reset(self) -> None:
        """Return to x_i = sqrt(mu), y_i = 0, omega_i(0), alpha = phi = 0."""
        n, s = self.n, self.state
        for i in range(n):
            s[i] = math.sqrt(self.config.mu)
            s[n + i] = 0.0
            w0 = self.config.initial_frequencies_rad_s[0]
            s[2 * n + i] = (i + 1) * w0 if self.config.harmonic \
                else float(self.config.initial_frequencies_rad_s[i])
            s[3 * n + i] = 0.0
            s[4 * n + i] = 0.0
        s[5 * n] = 0.0
        self._prev_input = None

    def learned(self, s: list[float] | None = None) -> float:
        """Q_learned = alpha_off + sum alpha_i x_i (unit of P_teach), report Fig. 2.5."""
        s = self.state if s is None else s
        n = self.n
        q = s[5 * n]
        for i in range(n):
            q += s[3 * n + i] * s[i]
        return q

    def _derivatives(self, s: list[float], p_teach: float, out: list[float]) -> None:
        """Fill ``out`` with d(state)/dt, report Fig. 2.5 and eq. (3.2)."""
        c, n = self.config, self.n
        f = p_teach - self.learned(s)
        if c.normalise_by_amplitude:
            norm = 0.0
            for i in range(n):
                norm += abs(s[3 * n + i])
            f_tilde = f / max(norm, c.amplitude_floor)
        else:
            f_tilde = f
        ef = c.epsilon * f_tilde
        use_phase = n > 1
        theta0 = hopf_phase(s[0], s[n]) if use_phase else 0.0
        w0 = s[2 * n]
        harmonic = c.harmonic
        for i in range(n):
            x, y = s[i], s[n + i]
            w = (i + 1) * w0 if harmonic else s[2 * n + i]
            r2 = x * x + y * y
            radial = c.gamma * (c.mu - r2)
            r = max(math.sqrt(r2), R_FLOOR)
            dx = radial * x - w * y + ef
            dphi = 0.0
            if use_phase and i > 0:
                big_r = w / w0 * theta0 - hopf_phase(x, y)
                diff = math.sin(big_r - s[4 * n + i])
                dx += c.coupling_tau * diff
                dphi = diff
            out[i] = dx
            out[n + i] = radial * y + w * x
            out[2 * n + i] = (i + 1) * out[2 * n] if harmonic and i else -ef * y / r
            out[3 * n + i] = c.eta * x * f
            out[4 * n + i] = dphi
        out[5 * n] = 0.5 * c.eta * f if c.learn_offset else 0.0

    def _rk4(self, h: float, p0: float, pm: float, p1: float) -> None:
        """One RK4 step of length h (s) with inputs at start, middle and end."""
        s, tmp, (k1, k2, k3, k4) = self.state, self._tmp, self._k
        m = len(s)
        self._derivatives(s, p0, k1)
        for j in range(m):
            tmp[j] = s[j] + 0.5 * h * k1[j]
        self._derivatives(tmp, pm, k2)
        for j in range(m):
            tmp[j] = s[j] + 0.5 * h * k2[j]
        self._derivatives(tmp, pm, k3)
        for j in range(m):
            tmp[j] = s[j] + h * k3[j]
        self._derivatives(tmp, p1, k4)
        for j in range(m):
            s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        lo, hi, n = self.config.frequency_min_rad_s, self.config.frequency_max_rad_s, self.n
        if self.config.harmonic:
            s[2 * n] = min(max(s[2 * n], lo), hi)
            for i in range(1, n):
                s[2 * n + i] = (i + 1) * s[2 * n]
        else:
            for i in range(2 * n, 3 * n):
                s[i] = min(max(s[i], lo), hi)

    def step(self, p_teach: float, dt_s: float) -> None:
        """Advance by dt_s towards the teaching sample p_teach.

        Implements report Fig. 2.5 (+ eq. (3.2) when learn_offset), RK4.

        Args:
            p_teach: teaching signal at the end of the interval (any unit).
            dt_s: time since the previous sample (s); ignored if <= 0.
        """
        if not (math.isfinite(p_teach) and math.isfinite(dt_s)):
            raise ValueError(f'p_teach and dt_s must be finite, got {p_teach!r}, {dt_s!r}')
        if dt_s <= 0.0:
            return
        prev = p_teach if self._prev_input is None else self._prev_input
        n_sub = max(1, math.ceil(dt_s / self.config.max_step_s - 1e-9))
        h = dt_s / n_sub
        dp = (p_teach - prev) / n_sub
        for k in range(n_sub):
            p0 = prev + dp * k
            self._rk4(h, p0, p0 + 0.5 * dp, p0 + dp)
        self._prev_input = p_teach

    def frequencies_rad_s(self) -> tuple[float, ...]:
        """Current omega_i (rad/s)."""
        return tuple(self.state[2 * self.n:3 * self.n])

    def amplitudes(self) -> tuple[float, ...]:
        """Current alpha_i (unit of P_teach per unit of x)."""
        return tuple(self.state[3 * self.n:4 * self.n])

    def offset(self) -> float:
        """Current alpha_off (unit of P_teach); 0 unless learn_offset."""
        return self.state[5 * self.n]
