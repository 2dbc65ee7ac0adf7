"""Time-domain SEA plant with the drive's inner PI motor-velocity loop, vectorised over joints.

Implements thesis eq. (2.3) with motor viscous friction (J_A s^2 -> J_A s^2 + v s, §2.2.2):
    J_A dw_A/dt = tau_A - v w_A - K (phi_A - phi_L),   tau_L = K (phi_A - phi_L)
and the inner loop of thesis eq. (2.5)/(2.7), which on LOPES runs in the drive ("inner
velocity loop in the PWM", §2.4.1), so it lives here and not in the controller:
    tau_A = sat(P_i (w_ref - w_m) + I_i int(w_ref - w_m) dt),  |w_ref| <= w_max,
with the measured velocity w_m = w_A (T_d = 0, the LOPES default) or, for T_d > 0, the
filtered derivative of eq. (2.7), T_d dw_m/dt = w_A - w_m (drive_velocity_filter_s).

Design choices (the seed is silent; see also sea_params.py):
- The drive receives a motor-velocity reference once per tick (1 kHz, zero-order hold) and
  runs its PI at the substep rate (10 kHz default). Velocity is measured ideally (Hall
  sensors, T_d = 0) unless drive_velocity_filter_s > 0; then w_m follows w_A through the
  exact first-order step w_m += (1 - exp(-h/T_d)) (w_A - w_m) per substep, on the
  per-joint substep path below (the linear tick map is skipped, as for SEA-P4).
- Saturation: |tau_A| <= motor_torque_limit_nm with conditional-integration anti-windup;
  the drive clamps |w_ref| to motor_velocity_limit_rad_s.
- Load side per joint: "prescribed" -- phi_L(t) = phi_L0 + w_L0 (t - t0) inside the tick
  from the angle/velocity given to step() (w_L0 = 0 locks the joint, as in the bandwidth
  test); or "inertia" -- a mass J_e with damping b_e and an external torque,
  J_e dw_L/dt = tau_L - b_e w_L + tau_ext (thesis §2.3.1).
- Integration: fixed-step semi-implicit Euler, deterministic, no wall clock.
- Non-ideal transmission (spec SEA-P4, NOT from the source, off by default; parameters in
  sea_params.SeaJointParams): if any joint enables one, every tick takes the substep path
  _substeps_nonideal (the linear tick map is skipped), with
  * tau_L = transmission_torque(phi_A - phi_L): play, cable and spring pair in series
    (massless), so the measured spring torque still equals the load torque;
  * motor-side Coulomb friction with breakaway level, integrated implicitly per substep
    (w* = w + h/J_A (tau_A - v w - tau_L); |w*| <= h F/J_A -> w = 0 (stick), else
    w = w* - sign(w*) h F/J_A; F = static level while stuck, Coulomb level while sliding).
  With every effect off the code path and the results are bit-for-bit those of the ideal plant.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Dict, Optional, Tuple, Union

import numpy as np

from .sea_params import LOAD_INERTIA, SeaPlantConfig

ArrayLike = Union[float, np.ndarray]


def transmission_torque(deflection_rad: ArrayLike, stiffness_nm_per_rad: ArrayLike,
                        backlash_rad: ArrayLike = 0.0,
                        cable_stiffness_nm_per_rad: ArrayLike = math.inf,
                        preload_deflection_rad: ArrayLike = math.inf
                        ) -> Tuple[np.ndarray, np.ndarray]:
    """Static torque of play + Bowden cable + pre-tensioned spring pair in series (SEA-P4).

    Not from the source (spec SEA-P4). With all effects off it is tau_L = K d of eq. (2.3).
    Massless series elements: the play b takes up |d| <= b/2 without torque; then the cable
    (K_c) and the spring pair (K while |spring deflection| <= d_0, K/2 beyond, one spring
    slack) share the torque. Args (broadcastable):
        deflection_rad: d = phi_A - phi_L, rad. stiffness_nm_per_rad: K, Nm/rad.
        backlash_rad: total play width b, rad. cable_stiffness_nm_per_rad: K_c (inf = rigid).
        preload_deflection_rad: d_0, spring deflection where one spring goes slack (inf = never).
    Returns:
        (tau_L in Nm, spring deflection in rad as the spring sensor sees it).
    """
    d = np.asarray(deflection_rad, dtype=float)
    k = np.asarray(stiffness_nm_per_rad, dtype=float)
    a = np.maximum(np.abs(d) - 0.5 * np.asarray(backlash_rad, dtype=float), 0.0)
    inv_kc = 1.0 / np.asarray(cable_stiffness_nm_per_rad, dtype=float)
    c1, c2 = 1.0 / k + inv_kc, 2.0 / k + inv_kc        # series compliances, rad/Nm
    tk = k * np.asarray(preload_deflection_rad, dtype=float)    # torque at the knee, Nm
    a_k = tk * c1                                       # total deflection at the knee, rad
    mag = np.minimum(a, a_k) / c1 + np.maximum(a - a_k, 0.0) / c2
    spring = np.minimum(mag, tk) / k + np.maximum(mag - tk, 0.0) * (2.0 / k)
    sgn = np.sign(d)
    return sgn * mag, sgn * spring


@dataclass
class SeaPlantOutput:
    """Plant outputs after a step, shape (N,); buffers are overwritten by the next step."""

    motor_angle_rad: np.ndarray
    motor_velocity_rad_s: np.ndarray
    spring_deflection_rad: np.ndarray
    spring_torque_nm: np.ndarray
    joint_angle_rad: np.ndarray
    joint_velocity_rad_s: np.ndarray
    motor_torque_nm: np.ndarray          # tau_A at the last substep
    torque_saturated: np.ndarray         # bool, saturated at any substep of the tick
    velocity_ref_clamped: np.ndarray     # bool, drive clamped w_ref this tick


class SeaPlant:
    """N independent SEA joints with drive PI loops, stepped once per controller tick.

    Implements thesis eq. (2.3) and the inner PI of eq. (2.5)/(2.7) with T_d = 0.
    """

    def __init__(self, config: SeaPlantConfig) -> None:
        """Build the plant. Args: config: per-joint parameters and the substep in s."""
        self.config = config
        js = config.joints
        self.n_joints = len(js)

        def arr(field: str) -> np.ndarray:
            return np.array([getattr(j, field) for j in js], dtype=float)

        self._inv_ja = 1.0 / arr("motor_inertia_kg_m2")
        self._k = arr("spring_stiffness_nm_per_rad")
        self._v = arr("motor_viscous_nm_s_per_rad")
        self._pi = arr("drive_p_nm_s_per_rad")
        self._ii = arr("drive_i_nm_per_rad")
        self._tmax = arr("motor_torque_limit_nm")
        self._wmax = arr("motor_velocity_limit_rad_s")
        self._inertia = np.array([j.load_model == LOAD_INERTIA for j in js])
        je = arr("load_inertia_kg_m2")
        self._inv_je = np.where(self._inertia, 1.0 / np.where(je > 0, je, 1.0), 0.0)
        self._be = arr("load_viscous_nm_s_per_rad")
        # SEA-P4 non-ideal transmission (off by default, see module doc)
        self._td = arr("drive_velocity_filter_s")
        self._nonideal = any(j.has_transmission_effects for j in js) or bool(np.any(self._td > 0))
        self._w_m = np.zeros(len(js))                       # drive's measured velocity, T_d > 0
        self._fc = arr("coulomb_friction_nm")
        self._fs = np.maximum(arr("static_friction_nm"), self._fc)
        self._backlash = arr("backlash_rad")
        self._kc = arr("cable_stiffness_nm_per_rad")
        self._d0 = arr("spring_preload_deflection_rad")
        self._stuck = np.zeros(len(js), dtype=bool)
        inv_kc = 1.0 / self._kc
        self._half_b = 0.5 * self._backlash
        self._k1 = 1.0 / (1.0 / self._k + inv_kc)          # series stiffness below the knee
        self._k2 = 1.0 / (2.0 / self._k + inv_kc)          # ... with one spring slack
        self._a_knee = self._k * self._d0 / self._k1        # total deflection at the knee, rad
        self._ft = np.where(self._fc > 0, self._fc, 0.0)    # friction level buffer, Nm
        n = self.n_joints
        # augmented vector [phi_A, w_A, z, phi_L, w_L, w_ref, tau_ext]; states are views
        self._xaug = np.zeros(7 * n)
        self._xnew = np.zeros(5 * n)
        self._phi_a = self._xaug[0:n]
        self._w_a = self._xaug[n:2 * n]
        self._z = self._xaug[2 * n:3 * n]          # drive integrator state, Nm
        self._phi_l = self._xaug[3 * n:4 * n]
        self._w_l = self._xaug[4 * n:5 * n]
        self._wref = self._xaug[5 * n:6 * n]
        self._text = self._xaug[6 * n:7 * n]
        self._e = np.zeros(n)
        self._tau = np.zeros(n)
        self._tmp = np.zeros(n)
        self._tau_l = np.zeros(n)
        self._hold = np.zeros(n, dtype=bool)
        self._maps: Dict[Tuple[int, int], np.ndarray] = {}
        self.output = SeaPlantOutput(
            motor_angle_rad=np.zeros(n), motor_velocity_rad_s=np.zeros(n),
            spring_deflection_rad=np.zeros(n), spring_torque_nm=np.zeros(n),
            joint_angle_rad=np.zeros(n), joint_velocity_rad_s=np.zeros(n),
            motor_torque_nm=np.zeros(n), torque_saturated=np.zeros(n, dtype=bool),
            velocity_ref_clamped=np.zeros(n, dtype=bool))
        self.reset()

    def reset(self, joint_angle_rad: Optional[np.ndarray] = None) -> None:
        """Put every joint at rest with a relaxed spring.

        Args:
            joint_angle_rad: initial joint (and motor) angle, rad, shape (N,); default 0.
        """
        q0 = np.zeros(self.n_joints) if joint_angle_rad is None else self._vec(
            joint_angle_rad, "joint_angle_rad")
        self._phi_a[:] = q0
        self._phi_l[:] = q0
        self._w_a[:] = 0.0
        self._w_l[:] = 0.0
        self._z[:] = 0.0
        self._tau[:] = 0.0
        self._w_m[:] = 0.0
        self._stuck[:] = self._fs > 0.0           # at rest: breakaway needed first
        self._publish(np.zeros(self.n_joints, dtype=bool), np.zeros(self.n_joints, dtype=bool))

    def _vec(self, x: np.ndarray, name: str) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        if a.shape != (self.n_joints,):
            raise ValueError(f"{name} must have shape ({self.n_joints},), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite, got {a}")
        return a

    def step(self, dt_s: float, motor_velocity_ref_rad_s: np.ndarray,
             joint_angle_rad: Optional[np.ndarray] = None,
             joint_velocity_rad_s: Optional[np.ndarray] = None,
             external_torque_nm: Optional[np.ndarray] = None) -> SeaPlantOutput:
        """Advance all joints by dt_s with the velocity reference held (ZOH).

        Implements thesis eq. (2.3) and the drive PI of eq. (2.5).
        Args:
            dt_s: tick length, s (typically 0.001); split into ceil(dt_s/substep_s) substeps.
            motor_velocity_ref_rad_s: drive reference w_A,ref, rad/s, shape (N,).
            joint_angle_rad: load angle at the tick start for "prescribed" joints, rad;
                None keeps the previous value (ignored for "inertia" joints).
            joint_velocity_rad_s: load velocity for "prescribed" joints, rad/s, used to
                ramp phi_L inside the tick; None means 0 (locked over the tick).
            external_torque_nm: torque on "inertia" loads, Nm; None means 0.
        Returns:
            The output buffers (overwritten by the next call).
        Raises:
            ValueError: wrong shape, non-finite input or dt_s not in (0, 1] s.
        """
        if not (math.isfinite(dt_s) and 0.0 < dt_s <= 1.0):
            raise ValueError(f"dt_s must be in (0, 1] s, got {dt_s!r}")
        wref = self._vec(motor_velocity_ref_rad_s, "motor_velocity_ref_rad_s")
        pres = ~self._inertia
        if joint_angle_rad is not None:
            np.copyto(self._phi_l, self._vec(joint_angle_rad, "joint_angle_rad"), where=pres)
        if joint_velocity_rad_s is None:
            self._w_l[pres] = 0.0
        else:
            np.copyto(self._w_l, self._vec(joint_velocity_rad_s, "joint_velocity_rad_s"),
                      where=pres)
        text = self._text
        if external_torque_nm is None:
            text[:] = 0.0
        else:
            text[:] = self._vec(external_torque_nm, "external_torque_nm")
        np.clip(wref, -self._wmax, self._wmax, out=self._wref)
        vclamp = self._wref != wref
        n_sub = max(1, int(math.ceil(dt_s / self.config.substep_s - 1e-9)))
        h = dt_s / n_sub
        if self._nonideal:
            self._publish(self._substeps_nonideal(n_sub, h, text), vclamp)
            return self.output
        # fast path: the tick map of n_sub linear substeps, exact while unsaturated
        phi_map = self._tick_map(n_sub, h)
        n = self.n_joints
        np.dot(phi_map, self._xaug, out=self._xnew)
        xn = self._xnew
        tau0 = self._pi * (self._wref - self._w_a) + self._z
        tau1 = self._pi * (self._wref - xn[n:2 * n]) + xn[2 * n:3 * n]
        if np.all(np.abs(tau0) <= self._tmax) and np.all(np.abs(tau1) <= self._tmax):
            self._xaug[:5 * n] = xn
            self._tau[:] = tau1
            self._publish(np.zeros(n, dtype=bool), vclamp)
            return self.output
        sat_any = self._substeps(n_sub, h, text)
        self._publish(sat_any, vclamp)
        return self.output

    def _substeps(self, n_sub: int, h: float, text: np.ndarray) -> np.ndarray:
        """Saturating path: n_sub semi-implicit Euler substeps with drive anti-windup."""
        sat_any = np.zeros(self.n_joints, dtype=bool)
        phi_a, w_a, z, phi_l, w_l = self._phi_a, self._w_a, self._z, self._phi_l, self._w_l
        e, tau, tmp, tau_l, hold = self._e, self._tau, self._tmp, self._tau_l, self._hold
        hii = h * self._ii
        load_acc_gain = h * self._inv_je      # 0 for prescribed joints
        for _ in range(n_sub):
            np.subtract(self._wref, w_a, out=e)
            np.multiply(self._pi, e, out=tmp)
            tmp += z                                          # unsaturated tau_A
            np.clip(tmp, -self._tmax, self._tmax, out=tau)
            # conditional integration: freeze when saturated and e drives further out
            np.not_equal(tau, tmp, out=hold)
            sat_any |= hold
            hold &= (tmp * e) > 0.0
            z += np.where(hold, 0.0, hii * e)
            np.subtract(phi_a, phi_l, out=tau_l)
            tau_l *= self._k
            # motor: J_A dw = tau_A - v w - tau_L (semi-implicit Euler)
            tmp[:] = tau
            tmp -= self._v * w_a
            tmp -= tau_l
            tmp *= h * self._inv_ja
            w_a += tmp
            phi_a += h * w_a
            # load: inertia joints integrate, prescribed joints ramp with w_L
            w_l += load_acc_gain * (tau_l - self._be * w_l + text)
            phi_l += h * w_l
        return sat_any

    def _transmission(self, deflection_rad: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        return transmission_torque(deflection_rad, self._k, self._backlash, self._kc, self._d0)

    def _substeps_nonideal(self, n_sub: int, h: float, text: np.ndarray) -> np.ndarray:
        """Substeps with SEA-P4 effects and T_d: _substeps plus play/cable/preload, friction
        and the drive's filtered velocity w_m (eq. (2.7); w_m = w_A when T_d = 0).

        Scalar Python per joint (our choice): for N <= 8 joints this is ~10x faster than
        ~35 small numpy operations per substep. Same recursion and anti-windup as _substeps.
        """
        sat_any = np.zeros(self.n_joints, dtype=bool)
        for j in range(self.n_joints):
            phi_a, w_a, z = float(self._phi_a[j]), float(self._w_a[j]), float(self._z[j])
            phi_l, w_l = float(self._phi_l[j]), float(self._w_l[j])
            wref, pi, hii, tmax = float(self._wref[j]), self._pi[j], h * self._ii[j], self._tmax[j]
            hb, ak, k1, k2 = self._half_b[j], self._a_knee[j], self._k1[j], self._k2[j]
            hj, v, fc, fs = h * self._inv_ja[j], self._v[j], self._fc[j], self._fs[j]
            g, be, te = h * self._inv_je[j], self._be[j], float(text[j])
            stuck, sat, tau = bool(self._stuck[j]), False, 0.0
            filt = self._td[j] > 0.0
            alpha = -math.expm1(-h / self._td[j]) if filt else 1.0
            w_m = float(self._w_m[j]) if filt else w_a
            for _ in range(n_sub):
                e = wref - w_m
                raw = pi * e + z                              # unsaturated tau_A
                tau = min(max(raw, -tmax), tmax)
                if tau != raw:
                    sat = True
                    if raw * e <= 0.0:
                        z += hii * e
                else:
                    z += hii * e
                d = phi_a - phi_l                             # play + cable + spring pair
                a = max(abs(d) - hb, 0.0)
                mag = min(a, ak) * k1 + max(a - ak, 0.0) * k2
                tau_l = math.copysign(mag, d) if a > 0.0 else 0.0
                w_star = w_a + hj * (tau - v * w_a - tau_l)    # friction-free update
                thr = hj * (fs if stuck else fc)              # implicit Coulomb friction
                stuck = thr > 0.0 and abs(w_star) <= thr
                w_a = 0.0 if stuck else w_star - math.copysign(thr, w_star)
                phi_a += h * w_a
                w_m = w_m + alpha * (w_a - w_m) if filt else w_a
                w_l += g * (tau_l - be * w_l + te)
                phi_l += h * w_l
            self._phi_a[j], self._w_a[j], self._z[j], self._w_m[j] = phi_a, w_a, z, w_m
            self._phi_l[j], self._w_l[j] = phi_l, w_l
            self._tau[j], self._stuck[j], sat_any[j] = tau, stuck, sat
        return sat_any

    def _tick_map(self, n_sub: int, h: float) -> np.ndarray:
        """Matrix (5N x 7N) of n_sub unsaturated substeps: exactly the _substeps recursion.

        Augmented vector [phi_A, w_A, z, phi_L, w_L, w_ref, tau_ext], each block (N,).
        """
        key = (n_sub, round(h * 1e12))
        cached = self._maps.get(key)
        if cached is not None:
            return cached
        n = self.n_joints
        cols = np.eye(7 * n)                    # propagate every basis vector at once
        x = [cols[i * n:(i + 1) * n] for i in range(7)]
        phi_a, w_a, z, phi_l, w_l, wref, text = (b.copy() for b in x)
        k, v, pi, ii = (a[:, None] for a in (self._k, self._v, self._pi, self._ii))
        inv_ja, g, be = self._inv_ja[:, None], (h * self._inv_je)[:, None], self._be[:, None]
        for _ in range(n_sub):
            e = wref - w_a
            tau = pi * e + z
            z = z + h * ii * e
            tau_l = k * (phi_a - phi_l)
            w_a = w_a + h * inv_ja * (tau - v * w_a - tau_l)
            phi_a = phi_a + h * w_a
            w_l = w_l + g * (tau_l - be * w_l + text)
            phi_l = phi_l + h * w_l
        m = np.vstack([phi_a, w_a, z, phi_l, w_l])
        self._maps[key] = m
        return m

    def _publish(self, sat: np.ndarray, vclamp: np.ndarray) -> None:
        o = self.output
        o.motor_angle_rad[:] = self._phi_a
        o.motor_velocity_rad_s[:] = self._w_a
        if self._nonideal:
            o.spring_torque_nm[:], o.spring_deflection_rad[:] = self._transmission(
                self._phi_a - self._phi_l)
        else:
            np.subtract(self._phi_a, self._phi_l, out=o.spring_deflection_rad)
            np.multiply(self._k, o.spring_deflection_rad, out=o.spring_torque_nm)
        o.joint_angle_rad[:] = self._phi_l
        o.joint_velocity_rad_s[:] = self._w_l
        o.motor_torque_nm[:] = self._tau
        o.torque_saturated[:] = sat
        o.velocity_ref_clamped[:] = vclamp
