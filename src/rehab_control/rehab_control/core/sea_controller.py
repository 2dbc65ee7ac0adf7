"""Cascaded SEA torque controller (outer loop), discrete at 1 kHz, vectorised over joints.

Implements thesis eq. (2.5)-(2.6): w_A,ref = G_PID,o (tau_L,ref - tau_L), with
G_PID,o = P_o + I_o/s + D_o s/(T s + 1). The inner PI velocity loop G_PI,i of eq. (2.7)
runs in the drive (thesis §2.4.1, "inner velocity loop in the PWM"); it is modelled in
rehab_sim.core.sea_plant, so this controller outputs a motor-velocity reference.
Defaults follow thesis §2.4.1: P_o = 0.8 (rad/s)/Nm, I_o = P_o/3, D_o = 0, 1000 Hz.

Discretisation and safety choices (seed silent, ours):
- Integrator: forward Euler; D term: backward-Euler filtered derivative of the error.
  The output is held by the drive for one tick (ZOH, ~half-sample delay: 2.6 deg at 14.6 Hz).
- Anti-windup: conditional integration -- the integrator freezes while the velocity command
  is clamped and the error pushes further into the clamp; the state is bounded by the clamp.
- Modes per joint (SeaMode): ZERO_TORQUE (tau_ref = 0, transparent, thesis SEA-C5), TORQUE,
  IMPEDANCE (tau_ref = tau_ff + P (phi_ref - phi) + D (dphi_ref - dphi), thesis Fig. 2.4).
- Limits: P and D are clamped to [0, max]; tau_ref to +-torque_ref_limit_nm; the command to
  +-motor_velocity_limit_rad_s. Each clamp sets a flag and increments a per-joint counter.
- Range of motion: a joint angle outside [lower, upper] latches a fault. By default
  (fault_all_joints=True) every joint then goes to the zero-torque safe state, because a
  partly assisting exoskeleton is unpredictable; False confines it to the offending joint.
  Faults stay latched until clear_faults() or reset().
- Non-finite measurement of a joint latches a fault too. Its safe state is zero torque if its
  spring torque is finite, otherwise the command is w_ref = 0 (motor held, the spring stays
  passive). A non-finite reference (torque, angle, gains) makes that joint zero-torque for
  that tick only. Wrong shapes, unknown modes or bad dt raise ValueError.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
import math
from typing import Optional

import numpy as np

from .sea_controller_config import PerJoint, SeaControllerConfig, lopes_controller_config
from .sea_impedance import impedance_torque

__all__ = ["SeaMode", "SeaControllerConfig", "SeaControllerOutput", "SeaControllerCounters",
           "SeaTorqueController", "lopes_controller_config"]


class SeaMode(IntEnum):
    """Per-joint control mode."""

    ZERO_TORQUE = 0
    TORQUE = 1
    IMPEDANCE = 2


@dataclass
class SeaControllerOutput:
    """Result of one step, shape (N,); buffers are overwritten by the next step."""

    motor_velocity_ref_rad_s: np.ndarray
    torque_ref_nm: np.ndarray             # tau_L,ref after clamping
    torque_error_nm: np.ndarray           # tau_L,ref - tau_L (0 where non-finite)
    effective_mode: np.ndarray            # int, SeaMode actually applied
    torque_ref_clamped: np.ndarray        # bool
    velocity_clamped: np.ndarray          # bool
    gain_clamped: np.ndarray              # bool, P or D clamped (impedance mode)
    fault: np.ndarray                     # bool, latched safe state
    rom_violation: np.ndarray             # bool, this tick
    nonfinite_input: np.ndarray           # bool, this tick (measurement or reference)


@dataclass
class SeaControllerCounters:
    """Per-joint event counters since the last reset()."""

    n_updates: int = 0
    torque_ref_clamped: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    velocity_clamped: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    gain_clamped: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    rom_violation: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    nonfinite_input: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))


class SeaTorqueController:
    """Outer PID spring-torque loop with modes, limits and safe state for N joints.

    Implements thesis eq. (2.5)-(2.6); impedance mode per thesis Fig. 2.4.
    """

    def __init__(self, config: SeaControllerConfig, n_joints: int) -> None:
        """Allocate buffers. Args: config: gains/limits; n_joints: N >= 1."""
        if not isinstance(n_joints, int) or n_joints < 1:
            raise ValueError(f"n_joints must be an int >= 1, got {n_joints!r}")
        self.config = config
        self.n_joints = n = n_joints
        c = config
        self._p_o = self._bcast(c.p_o_rad_s_per_nm, "p_o_rad_s_per_nm")
        self._i_o = self._bcast(c.i_o_rad_s_per_nm_s, "i_o_rad_s_per_nm_s")
        self._d_o = self._bcast(c.d_o_rad_per_nm, "d_o_rad_per_nm")
        self._tlim = self._bcast(c.torque_ref_limit_nm, "torque_ref_limit_nm")
        self._wlim = self._bcast(c.motor_velocity_limit_rad_s, "motor_velocity_limit_rad_s")
        self._pmax = self._bcast(c.max_stiffness_nm_per_rad, "max_stiffness_nm_per_rad")
        self._dmax = self._bcast(c.max_damping_nm_s_per_rad, "max_damping_nm_s_per_rad")
        self._lo = self._bcast(c.joint_lower_limit_rad, "joint_lower_limit_rad")
        self._hi = self._bcast(c.joint_upper_limit_rad, "joint_upper_limit_rad")
        if np.any(self._lo >= self._hi):
            raise ValueError("joint_upper_limit_rad must be > joint_lower_limit_rad per joint")
        self._zeros = np.zeros(n)
        self._x_i = np.zeros(n)        # outer integrator state, rad/s
        self._d = np.zeros(n)          # filtered D-term state, rad/s
        self._e_prev = np.zeros(n)
        self._fault = np.zeros(n, dtype=bool)
        self._p = np.zeros(n)
        self._dd = np.zeros(n)
        self._imp = np.zeros(n)
        self._w = np.zeros(n)
        self._gclamp = np.zeros(n, dtype=bool)
        self._has_d = bool(np.any(self._d_o > 0.0))
        self.output = SeaControllerOutput(
            motor_velocity_ref_rad_s=np.zeros(n), torque_ref_nm=np.zeros(n),
            torque_error_nm=np.zeros(n), effective_mode=np.zeros(n, dtype=int),
            torque_ref_clamped=np.zeros(n, dtype=bool), velocity_clamped=np.zeros(n, dtype=bool),
            gain_clamped=np.zeros(n, dtype=bool), fault=np.zeros(n, dtype=bool),
            rom_violation=np.zeros(n, dtype=bool), nonfinite_input=np.zeros(n, dtype=bool))
        self.counters = SeaControllerCounters()
        self.reset()

    def _bcast(self, value: PerJoint, name: str) -> np.ndarray:
        a = np.asarray(value, dtype=float)
        if a.ndim == 0:
            return np.full(self.n_joints, float(a))
        if a.shape != (self.n_joints,):
            raise ValueError(f"{name} must be a float or have {self.n_joints} entries, "
                             f"got {len(a)}")
        return a.copy()

    def reset(self) -> None:
        """Zero all controller states, latched faults and counters."""
        n = self.n_joints
        self._x_i[:] = 0.0
        self._d[:] = 0.0
        self._e_prev[:] = 0.0
        self._fault[:] = False
        self.counters = SeaControllerCounters(
            0, np.zeros(n, dtype=int), np.zeros(n, dtype=int), np.zeros(n, dtype=int),
            np.zeros(n, dtype=int), np.zeros(n, dtype=int))

    def clear_faults(self) -> None:
        """Clear latched faults (and the states of the faulted joints)."""
        f = self._fault
        self._x_i[f] = 0.0
        self._d[f] = 0.0
        self._e_prev[f] = 0.0
        f[:] = False

    def _arr(self, x: Optional[np.ndarray], name: str) -> np.ndarray:
        if x is None:
            return self._zeros
        a = np.asarray(x, dtype=float)
        if a.shape != (self.n_joints,):
            raise ValueError(f"{name} must have shape ({self.n_joints},), got {a.shape}")
        return a

    def step(self, dt_s: float, spring_torque_nm: np.ndarray, joint_angle_rad: np.ndarray,
             joint_velocity_rad_s: np.ndarray, modes: np.ndarray,
             torque_ref_nm: Optional[np.ndarray] = None,
             angle_ref_rad: Optional[np.ndarray] = None,
             velocity_ref_rad_s: Optional[np.ndarray] = None,
             stiffness_nm_per_rad: Optional[np.ndarray] = None,
             damping_nm_s_per_rad: Optional[np.ndarray] = None) -> SeaControllerOutput:
        """Compute the motor-velocity references for one tick.

        Implements thesis eq. (2.6) with G_PID,o of eq. (2.5); tau_ref per mode (module doc).
        Args:
            dt_s: time since the previous step, s, in (0, max_dt_s].
            spring_torque_nm: measured tau_L, Nm. joint_angle_rad: phi_L, rad.
            joint_velocity_rad_s: dphi_L, rad/s. modes: SeaMode per joint (ints).
            torque_ref_nm: TORQUE-mode reference, and feedforward in IMPEDANCE mode, Nm.
            angle_ref_rad, velocity_ref_rad_s: impedance reference, rad and rad/s.
            stiffness_nm_per_rad, damping_nm_s_per_rad: impedance P and D.
            All arrays shape (N,); None means zeros.
        Returns:
            The output buffers (overwritten by the next call).
        Raises:
            ValueError: bad dt_s, wrong shape, or a mode not in SeaMode.
        """
        c = self.config
        if not (math.isfinite(dt_s) and 0.0 < dt_s <= c.max_dt_s):
            raise ValueError(f"dt_s must be in (0, {c.max_dt_s}] s, got {dt_s!r}")
        tau_l = self._arr(spring_torque_nm, "spring_torque_nm")
        q = self._arr(joint_angle_rad, "joint_angle_rad")
        qd = self._arr(joint_velocity_rad_s, "joint_velocity_rad_s")
        m = np.asarray(modes)
        if m.shape != (self.n_joints,) or m.dtype.kind not in "iu" or m.min() < 0 or m.max() > 2:
            raise ValueError(f"modes must be {self.n_joints} SeaMode values, got {modes!r}")
        tref = self._arr(torque_ref_nm, "torque_ref_nm")
        qref = self._arr(angle_ref_rad, "angle_ref_rad")
        qdref = self._arr(velocity_ref_rad_s, "velocity_ref_rad_s")
        p_in = self._arr(stiffness_nm_per_rad, "stiffness_nm_per_rad")
        d_in = self._arr(damping_nm_s_per_rad, "damping_nm_s_per_rad")
        o, cnt = self.output, self.counters
        zero = int(SeaMode.ZERO_TORQUE)

        # measurement checks -> latched faults (slow path only when something is wrong)
        finite = np.isfinite(tau_l) & np.isfinite(q) & np.isfinite(qd)
        rom = (q < self._lo) | (q > self._hi)          # NaN compares False
        all_ok = bool(finite.all())
        if not all_ok or rom.any():
            new_fault = (~finite | rom) & ~self._fault
            self._fault |= ~finite | rom
            if c.fault_all_joints:
                new_fault |= ~self._fault
                self._fault[:] = True
            self._x_i[new_fault] = 0.0
            self._d[new_fault] = 0.0
            self._e_prev[new_fault] = 0.0
        any_fault = bool(self._fault.any())
        mode = np.where(self._fault, zero, m) if any_fault else m

        # reference per mode; non-finite reference -> zero torque this tick
        imp = mode == SeaMode.IMPEDANCE
        gclamp = self._gclamp
        if imp.any():
            np.clip(p_in, 0.0, self._pmax, out=self._p)
            np.clip(d_in, 0.0, self._dmax, out=self._dd)
            gclamp[:] = imp & ((self._p != p_in) | (self._dd != d_in))
            with np.errstate(invalid="ignore", over="ignore"):
                impedance_torque(self._p, self._dd, qref, q, qdref, qd, tref, out=self._imp)
            ref = np.where(imp, self._imp, np.where(mode == SeaMode.TORQUE, tref, 0.0))
        else:
            gclamp[:] = False
            ref = np.where(mode == SeaMode.TORQUE, tref, 0.0)
        ref_ok = np.isfinite(ref)
        if not ref_ok.all():
            ref[~ref_ok] = 0.0
            gclamp &= ref_ok
            mode = np.where(ref_ok, mode, zero)
        np.clip(ref, -self._tlim, self._tlim, out=o.torque_ref_nm)
        np.not_equal(o.torque_ref_nm, ref, out=o.torque_ref_clamped)

        # outer PID, eq. (2.5)-(2.6)
        e = o.torque_error_nm
        if all_ok:
            np.subtract(o.torque_ref_nm, tau_l, out=e)
        else:
            tau_ok = np.isfinite(tau_l)
            e[:] = np.where(tau_ok, o.torque_ref_nm - np.where(tau_ok, tau_l, 0.0), 0.0)
        if self._has_d:   # backward-Euler D_o s/(T s + 1)
            self._d *= c.d_filter_s
            self._d += self._d_o * (e - self._e_prev)
            self._d /= c.d_filter_s + dt_s
            self._e_prev[:] = e
        w = self._w
        np.multiply(self._p_o, e, out=w)
        w += self._x_i
        w += self._d
        np.clip(w, -self._wlim, self._wlim, out=o.motor_velocity_ref_rad_s)
        vclamp = o.velocity_clamped
        np.not_equal(o.motor_velocity_ref_rad_s, w, out=vclamp)
        # conditional integration: freeze while clamped and e pushes further out
        self._x_i += np.where(vclamp & (w * e > 0.0), 0.0, (self._i_o * dt_s) * e)
        np.clip(self._x_i, -self._wlim, self._wlim, out=self._x_i)
        if not all_ok:
            # joints without a usable measurement: hold the motor if tau_L is unknown
            hold = ~np.isfinite(tau_l)
            o.motor_velocity_ref_rad_s[hold] = 0.0
            self._x_i[hold] = 0.0
            self._d[hold] = 0.0
            vclamp &= ~hold
        o.effective_mode[:] = mode
        o.gain_clamped[:] = gclamp
        o.fault[:] = self._fault
        o.rom_violation[:] = rom
        np.logical_or(~finite, ~ref_ok, out=o.nonfinite_input)
        cnt.n_updates += 1
        cnt.torque_ref_clamped += o.torque_ref_clamped
        cnt.velocity_clamped += vclamp
        cnt.gain_clamped += gclamp
        cnt.rom_violation += rom
        cnt.nonfinite_input += o.nonfinite_input
        return o
