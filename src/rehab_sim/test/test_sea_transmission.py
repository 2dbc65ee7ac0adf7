"""SEA-P4 non-ideal transmission (friction, stick-slip, backlash, Bowden cable, preload).

Every effect is NOT from the source and OFF by default; the defaults must reproduce the ideal
plant bit for bit (golden trajectory recorded from the plant before SEA-P4 was added).
"""

import hashlib
import math

import numpy as np
import pytest

from rehab_control.core.frequency_response import bandwidth_from_frf, estimate_frf, multisine
from rehab_control.core.sea_bandwidth import force_bandwidth
from rehab_control.core.sea_controller import SeaControllerConfig, SeaMode, SeaTorqueController
from rehab_control.core.sea_linear import CascadeGains
from rehab_control.core.sea_linear import SeaPlant as LinearSeaPlant
from rehab_sim.core.sea_params import SeaJointParams, SeaPlantConfig, lopes_joint_params
from rehab_sim.core.sea_plant import SeaPlant, transmission_torque

DT = 1e-3
K = 155.0
# sha256 of _golden_run() with the plant of git bd10c32 (before SEA-P4), fast and saturating path
GOLDEN_SHA256 = "6c815a143919c0df8abc5ca60f3b3f89903299b65747ce93685c9f4ad0ce2115"
OFF = dict(coulomb_friction_nm=0.0, static_friction_nm=0.0, backlash_rad=0.0,
           cable_stiffness_nm_per_rad=math.inf, spring_preload_deflection_rad=math.inf)


def _golden_run(**extra):
    joints = (SeaJointParams(**extra), SeaJointParams(motor_torque_limit_nm=6.0, **extra),
              SeaJointParams(load_model="inertia", load_inertia_kg_m2=0.4,
                             load_viscous_nm_s_per_rad=0.5, **extra)) + lopes_joint_params()[:2]
    p = SeaPlant(SeaPlantConfig(joints=joints))
    n = len(joints)
    rows = []
    for k in range(600):
        t = k * 1e-3
        w = 3.0 * np.sin(2 * np.pi * 7.0 * t + np.arange(n))
        q = 0.2 * np.sin(2 * np.pi * 1.5 * t + np.arange(n))
        qd = 0.2 * 2 * np.pi * 1.5 * np.cos(2 * np.pi * 1.5 * t + np.arange(n))
        o = p.step(1e-3, w, joint_angle_rad=q, joint_velocity_rad_s=qd,
                   external_torque_nm=np.full(n, 0.3))
        rows.append(np.concatenate([o.motor_angle_rad, o.motor_velocity_rad_s,
                                    o.spring_deflection_rad, o.spring_torque_nm,
                                    o.joint_angle_rad, o.joint_velocity_rad_s,
                                    o.motor_torque_nm, o.torque_saturated,
                                    o.velocity_ref_clamped]))
    return np.array(rows)


def test_defaults_are_off_and_reproduce_the_ideal_plant_bit_for_bit():
    assert not SeaJointParams().has_transmission_effects
    assert not any(j.has_transmission_effects for j in lopes_joint_params())
    a = _golden_run()
    assert a[:, 35 + 1].sum() > 100          # joint 1 saturates: both plant paths are covered
    assert hashlib.sha256(a.tobytes()).hexdigest() == GOLDEN_SHA256
    b = _golden_run(**OFF)                   # explicit "off" values: same bits
    assert hashlib.sha256(b.tobytes()).hexdigest() == GOLDEN_SHA256


def test_nonideal_path_with_negligible_effects_matches_the_ideal_plant():
    # a (nearly) rigid cable switches to the non-ideal substep path; results must agree
    a = _golden_run()
    b = _golden_run(cable_stiffness_nm_per_rad=1e13)
    # motor_torque_nm (columns 30:35) is excluded: the ideal plant's fast path reports tau_A of
    # the post-tick state, every substep path (ideal or not) the tau_A of the last substep
    cols = np.r_[0:30, 35:45]
    np.testing.assert_allclose(b[:, cols], a[:, cols], rtol=1e-6, atol=1e-9)


def test_transmission_torque_static_characteristic():
    d = np.linspace(-0.1, 0.1, 2001)
    # ideal
    tau, ds = transmission_torque(d, K)
    np.testing.assert_allclose(tau, K * d, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ds, d, rtol=1e-12, atol=1e-15)
    # backlash b: zero-torque band of width b, then slope K
    b = 0.02
    tau, ds = transmission_torque(d, K, backlash_rad=b)
    assert np.all(tau[np.abs(d) <= b / 2] == 0.0)
    out = np.abs(d) > b / 2
    np.testing.assert_allclose(tau[out], K * np.sign(d[out]) * (np.abs(d[out]) - b / 2), atol=1e-12)
    # Bowden cable in series: K K_c / (K + K_c); the spring sensor sees tau/K
    tau, ds = transmission_torque(d, K, cable_stiffness_nm_per_rad=310.0)
    np.testing.assert_allclose(tau, K * 310.0 / (K + 310.0) * d, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ds, tau / K, rtol=1e-12, atol=1e-15)
    # pre-tensioned spring pair: slope K up to d0, K/2 beyond (one spring slack), continuous
    d0 = 0.05
    tau, ds = transmission_torque(d, K, preload_deflection_rad=d0)
    slope = np.gradient(tau, d)
    assert np.allclose(slope[np.abs(d) < d0 - 1e-3], K)
    assert np.allclose(slope[np.abs(d) > d0 + 1e-3], K / 2)
    np.testing.assert_allclose(ds, d, atol=1e-12)           # no cable: spring takes all of d
    assert np.max(np.abs(np.diff(tau))) < K * 1.1e-4        # no jump at the knee


def test_backlash_gives_a_zero_torque_band_of_the_given_width():
    # motor held by a huge inertia, load ramped -2b .. +2b: tau_L = 0 exactly inside +-b/2
    b = 0.03
    j = SeaJointParams(motor_inertia_kg_m2=1e9, drive_p_nm_s_per_rad=0.0, drive_i_nm_per_rad=0.0,
                       backlash_rad=b)
    p = SeaPlant(SeaPlantConfig(joints=(j,)))
    q = np.linspace(-2 * b, 2 * b, 401)
    tau = np.array([p.step(DT, np.zeros(1), joint_angle_rad=np.array([x])).spring_torque_nm[0]
                    for x in q])
    zero = q[tau == 0.0]
    step = q[1] - q[0]
    assert zero.min() == pytest.approx(-b / 2, abs=1.5 * step) and zero.max() == pytest.approx(b / 2, abs=1.5 * step)
    out = np.abs(q) > b / 2 + 1e-4
    np.testing.assert_allclose(tau[out], -K * np.sign(q[out]) * (np.abs(q[out]) - b / 2),
                               rtol=1e-6, atol=1e-6)


def _backdrive(fc, fs=0.0, amp=0.05, f=1.0, cycles=2):
    """Free motor (no drive, v = 0), load moved as amp (1 - cos 2 pi f t): what the human feels."""
    j = SeaJointParams(drive_p_nm_s_per_rad=0.0, drive_i_nm_per_rad=0.0,
                       motor_viscous_nm_s_per_rad=0.0, coulomb_friction_nm=fc,
                       static_friction_nm=fs)
    p = SeaPlant(SeaPlantConfig(joints=(j,)))
    n = int(cycles / f / DT)
    t = np.arange(n + 1) * DT
    q = amp * (1 - np.cos(2 * np.pi * f * t))
    qd = amp * 2 * np.pi * f * np.sin(2 * np.pi * f * t)
    tau, phi_a, stuck = np.zeros(n), np.zeros(n + 1), np.zeros(n, dtype=bool)
    for k in range(n):
        o = p.step(DT, np.zeros(1), joint_angle_rad=q[k:k + 1], joint_velocity_rad_s=qd[k:k + 1])
        tau[k], phi_a[k + 1], stuck[k] = o.spring_torque_nm[0], o.motor_angle_rad[0], p._stuck[0]
    return q, tau, phi_a, stuck, p


@pytest.mark.parametrize("fc", [1.0, 2.0])
def test_coulomb_friction_gives_hysteresis_with_the_friction_work(fc):
    ideal = _backdrive(0.0)
    # ideal: only J_A * acceleration (0.13 * 0.05 * (2 pi)^2 = 0.26 Nm) + undamped start ringing
    assert not ideal[3].any() and np.max(np.abs(ideal[1])) < 0.6
    q, tau, phi_a, stuck, p = _backdrive(fc)
    # dead band: while stuck the motor does not move and |tau_L| <= F
    assert 0.1 < stuck.mean() < 0.6
    assert np.all(np.diff(phi_a)[1:][stuck[1:] & stuck[:-1]] == 0.0)
    assert np.max(np.abs(tau[stuck])) <= fc + 0.005     # + K h w_L of the last substep
    # sliding: the felt torque sits on the Coulomb plateau +-F
    assert np.mean(np.abs(tau[~stuck])) == pytest.approx(fc, rel=0.1)
    # energy: work done by the load on the SEA = friction work F * motor travel + stored energy
    w_in = -np.sum(tau * np.diff(q))
    o = p.output
    stored = 0.5 * 0.13 * o.motor_velocity_rad_s[0] ** 2 + 0.5 * K * o.spring_deflection_rad[0] ** 2
    w_fric = fc * np.sum(np.abs(np.diff(phi_a)))
    assert w_in == pytest.approx(w_fric + stored, rel=0.03)
    assert w_in > 0.5 * fc * 4 * 2 * 0.05                 # a real hysteresis loop (2 cycles)


def test_stick_slip_with_breakaway_above_coulomb_level():
    _, tau_c, _, st_c, _ = _backdrive(2.0, 2.0)
    _, tau_s, _, st_s, _ = _backdrive(2.0, 3.5)
    events = [int(np.sum(np.diff(s.astype(int)) == 1)) for s in (st_c, st_s)]
    assert np.max(np.abs(tau_s)) >= 3.5 - 1e-6 > np.max(np.abs(tau_c))   # breakaway peak
    assert events[1] > events[0]                                         # repeated stick-slip


def _closed_loop(jp, mode, n, ref=None, q_fn=None):
    p = SeaPlant(SeaPlantConfig(joints=(jp,)))
    c = SeaTorqueController(SeaControllerConfig(), 1)
    o = p.output
    y, r = np.zeros(n), np.zeros(n)
    for k in range(n):
        t = k * DT
        q = np.zeros(1) if q_fn is None else np.array([q_fn(t)])
        qd = np.zeros(1) if q_fn is None else np.array([(q_fn(t + 1e-6) - q_fn(t)) / 1e-6])
        y[k] = o.spring_torque_nm[0]
        r[k] = 0.0 if ref is None else ref[k]
        cmd = c.step(DT, o.spring_torque_nm, q, qd, np.array([mode]), torque_ref_nm=r[k:k + 1])
        p.step(DT, cmd.motor_velocity_ref_rad_s, joint_angle_rad=q, joint_velocity_rad_s=qd)
    return r, y


def _gain_1hz(jp, amp):
    n = 3000
    ref = amp * np.sin(2 * np.pi * np.arange(n) * DT)
    r, y = _closed_loop(jp, SeaMode.TORQUE, n, ref=ref)
    return estimate_frf(r[1000:], y[1000:], np.array([1.0]), DT, 1.0)[0]


def test_coulomb_friction_gives_a_dead_band_in_the_force_response():
    # joint restrained, 1 Hz torque sine: below ~F/(P_i P_o) the motor never breaks away
    ideal = SeaJointParams()
    fric = SeaJointParams(coulomb_friction_nm=2.0, static_friction_nm=2.5)
    h_small, h_big, h_ideal = _gain_1hz(fric, 0.3), _gain_1hz(fric, 5.0), _gain_1hz(ideal, 0.3)
    assert abs(h_small) < 0.05 < 0.7 < abs(h_ideal)        # dead band: output ~ 0
    assert abs(h_big) == pytest.approx(abs(h_ideal), rel=0.1)   # large signals: ~linear
    assert np.angle(h_big) < np.angle(h_ideal)              # but with extra lag


def test_friction_raises_the_zero_torque_interaction_torque():
    # SEA-T8 gap: friction (and play) are the named reasons for the ~5 Nm hardware figure
    def peak(jp):
        _, y = _closed_loop(jp, SeaMode.ZERO_TORQUE, 2500,
                            q_fn=lambda t: 0.3 * np.sin(2 * np.pi * t))
        return np.max(np.abs(y[1000:]))
    ideal, fric = peak(SeaJointParams()), peak(SeaJointParams(coulomb_friction_nm=2.0))
    assert fric > ideal + 0.2
    assert fric < 5.0


def test_bowden_cable_elasticity_lowers_the_bandwidth():
    k_c = 155.0                                  # cable as stiff as the spring pair
    k_ser = K * k_c / (K + k_c)
    period, f = 2.0, np.arange(1, 61) * 0.5      # 0.5 .. 30 Hz
    n = int(3 * period / DT)
    u = multisine(f, 0.05, DT, n)
    m = int(period / DT)
    bws = []
    for jp in (SeaJointParams(), SeaJointParams(cable_stiffness_nm_per_rad=k_c)):
        r, y = _closed_loop(jp, SeaMode.TORQUE, n, ref=u)
        bws.append(bandwidth_from_frf(f, estimate_frf(u[m:], y[m:], f, DT, m * DT))[0])
    expected = force_bandwidth(LinearSeaPlant(stiffness_nm_rad=k_ser, friction_nm_s_rad=4.0),
                               CascadeGains()).bandwidth_hz
    assert bws[1] < bws[0] - 2.0
    assert bws[1] == pytest.approx(expected, abs=1.0)


@pytest.mark.parametrize("kw, field", [
    (dict(coulomb_friction_nm=-1.0), "coulomb_friction_nm"),
    (dict(static_friction_nm=float("nan")), "static_friction_nm"),
    (dict(coulomb_friction_nm=2.0, static_friction_nm=1.0), "static_friction_nm"),
    (dict(backlash_rad=-0.01), "backlash_rad"),
    (dict(cable_stiffness_nm_per_rad=0.0), "cable_stiffness_nm_per_rad"),
    (dict(cable_stiffness_nm_per_rad=float("nan")), "cable_stiffness_nm_per_rad"),
    (dict(spring_preload_deflection_rad=-1.0), "spring_preload_deflection_rad")])
def test_transmission_params_validation(kw, field):
    with pytest.raises(ValueError, match=field):
        SeaJointParams(**kw)
    for on in (dict(coulomb_friction_nm=1.0), dict(static_friction_nm=1.0),
               dict(backlash_rad=0.01), dict(cable_stiffness_nm_per_rad=300.0),
               dict(spring_preload_deflection_rad=0.1)):
        assert SeaJointParams(**on).has_transmission_effects
