"""Requirement gaps closed for the SEA plant/controller (docs/requirements-sea-lopes.md).

SEA-C2 defaults, SEA-C1 outer D term against eq. (2.5), SEA-C6 (2.17) in the time domain,
SEA-P2 configurable K (x2.5 springs), SEA-T8 zero-torque transparency at 0.5-3 Hz.
Expected numbers come from the thesis formulas (Vallery, ch. 2) or the spec, not from runs
of this code.
"""
import math
import pathlib
import sys

import numpy as np
import pytest

from rehab_control.core.frequency_response import sine_fit
from rehab_control.core.passivity import exact_stiffness_bound, validate_gains
from rehab_control.core.sea_controller import (
    SeaControllerConfig,
    SeaMode,
    SeaTorqueController,
    lopes_controller_config,
)
from rehab_control.core.sea_gain_check import check_gains
from rehab_control.core.sea_impedance import stiffness_gain_for_display
from rehab_control.core.sea_linear import CascadeGains
from rehab_control.core.sea_linear import SeaPlant as LinearPlant

try:
    import rehab_sim  # noqa: F401
except ImportError:  # source checkout without the install space
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / 'rehab_sim'))
from rehab_sim.core.sea_params import SeaJointParams, SeaPlantConfig, lopes_joint_params  # noqa: E402
from rehab_sim.core.sea_plant import SeaPlant  # noqa: E402

DT = 1e-3
# thesis §2.4.1 and Table A.2, typed in here independently of the code defaults
P_O, P_I, J_A, K = 0.8, 5.0, 0.13, 155.0


def test_sea_c2_defaults_are_the_thesis_values():
    g = CascadeGains()
    assert (g.p_o, g.p_i, g.d_o, g.td_s) == (P_O, P_I, 0.0, 0.0)
    assert g.i_o == pytest.approx(P_O / 3) and g.i_i == pytest.approx(P_I / 3)
    lin = LinearPlant()
    assert (lin.stiffness_nm_rad, lin.motor_inertia_kg_m2, lin.friction_nm_s_rad) == (K, J_A, 0.0)
    c = SeaControllerConfig()
    assert c.period_s == 0.001 and c.p_o_rad_s_per_nm == P_O and c.d_o_rad_per_nm == 0.0
    assert c.i_o_rad_s_per_nm_s == pytest.approx(P_O / 3)
    d = SeaJointParams()                      # the drive's inner loop lives in the simulator
    assert d.drive_p_nm_s_per_rad == P_I and d.drive_i_nm_per_rad == pytest.approx(P_I / 3)
    assert d.motor_inertia_kg_m2 == J_A and d.motor_viscous_nm_s_per_rad == 4.0   # v of §2.4.1
    lc = lopes_controller_config()
    for j in range(2, 8):                     # the six rotary DoFs
        assert lc.p_o_rad_s_per_nm[j] == P_O and lc.i_o_rad_s_per_nm_s[j] == pytest.approx(P_O / 3)
    for p in lopes_joint_params()[2:]:
        assert p.drive_p_nm_s_per_rad == P_I and p.drive_i_nm_per_rad == pytest.approx(P_I / 3)


@pytest.mark.parametrize('f_hz', [0.5, 2.0, 5.0, 10.0, 20.0, 50.0])
def test_sea_c1_outer_pid_with_filtered_d_term_follows_eq_2_5(f_hz):
    # G_PID,o = P_o + I_o/s + D_o s/(T s + 1), eq. (2.5). The 1 kHz difference equation may
    # differ from it only by a first-order discretisation error, |rel. error| <= w T_s / 2.
    d_o, t_f = 0.05, 0.01
    cfg = SeaControllerConfig(d_o_rad_per_nm=d_o, d_filter_s=t_f, motor_velocity_limit_rad_s=1e6,
                              torque_ref_limit_nm=1e6)
    ctl = SeaTorqueController(cfg, 1)
    n = max(2000, int(round(4.0 / f_hz / DT)))
    e = 0.1 * np.sin(2 * np.pi * f_hz * np.arange(n) * DT)
    zero, mode = np.zeros(1), np.array([SeaMode.TORQUE])
    w = np.array([ctl.step(DT, zero, zero, zero, mode, torque_ref_nm=e[k:k + 1])
                  .motor_velocity_ref_rad_s[0] for k in range(n)])
    m, fr = n // 2, np.array([f_hz])
    h = sine_fit(w[m:], fr, DT, m * DT)[0] / sine_fit(e[m:], fr, DT, m * DT)[0]
    s = 2j * np.pi * f_hz
    g = P_O + (P_O / 3) / s + d_o * s / (t_f * s + 1)
    assert abs(h / g - 1) <= 2 * np.pi * f_hz * DT / 2


def _locked_impedance(p_nm_rad, dphi_rad, n=1500):
    """Integrators off in drive and controller; load locked at 0, phi_ref = dphi."""
    plant = SeaPlant(SeaPlantConfig((SeaJointParams(drive_i_nm_per_rad=0.0),)))
    ctl = SeaTorqueController(SeaControllerConfig(i_o_rad_s_per_nm_s=0.0,
                                                  max_stiffness_nm_per_rad=1e3), 1)
    o, zero = plant.output, np.zeros(1)
    for _ in range(n):
        c = ctl.step(DT, o.spring_torque_nm, zero, zero, np.array([SeaMode.IMPEDANCE]),
                     angle_ref_rad=np.array([dphi_rad]), stiffness_nm_per_rad=np.array([p_nm_rad]))
        plant.step(DT, c.motor_velocity_ref_rad_s, joint_angle_rad=zero)
    return float(o.spring_torque_nm[0])


def test_sea_c6_display_stiffness_2_17_in_the_time_domain():
    # (2.17): K_disp = P P_o P_i / (1 + P_o P_i); at the (2.22) bound 193.75 it equals K = 155
    assert _locked_impedance(193.75, 0.1) == pytest.approx(K * 0.1, rel=2e-3)
    p = stiffness_gain_for_display(100.0, P_O, P_I)          # inverse of (2.17): 125 Nm/rad
    assert p == pytest.approx(100.0 * (1 + 4.0) / 4.0)
    assert _locked_impedance(p, 0.1) == pytest.approx(10.0, rel=2e-3)


def test_sea_p2_spring_stiffness_is_configurable_for_the_x2_5_springs():
    # §2.5/2.6: springs later made 2.5x stiffer. Bound (2.22) P <= K (1 + P_i P_o)/(P_i P_o).
    no_int = CascadeGains(i_i=0.0, i_o=0.0)
    for k in (2.5 * K, 2 * 57.2e3 * 0.047 ** 2):              # 387.5 (hip/knee x2.5), 252.7 (ab/ad)
        bound = k * 5.0 / 4.0
        assert exact_stiffness_bound(LinearPlant(stiffness_nm_rad=k), no_int) == \
            pytest.approx(bound, rel=1e-9)
        assert validate_gains(LinearPlant(stiffness_nm_rad=k), CascadeGains()).passive
        assert check_gains(no_int, [k], J_A, 0.0, 0.99 * bound).accepted
        assert not check_gains(no_int, [k], J_A, 0.0, 1.01 * bound).accepted
    # the simulated plant takes the stiffer spring: locked, undriven: w = sqrt(K/J_A)
    j = SeaJointParams(spring_stiffness_nm_per_rad=2.5 * K, drive_p_nm_s_per_rad=0.0,
                       drive_i_nm_per_rad=0.0, motor_viscous_nm_s_per_rad=0.0)
    plant = SeaPlant(SeaPlantConfig((j,)))
    plant.reset(np.array([0.01]))
    x = np.array([plant.step(DT, np.zeros(1), joint_angle_rad=np.zeros(1)).motor_angle_rad[0]
                  for _ in range(2000)])
    crossings = np.nonzero(np.diff(np.sign(x)) != 0)[0]
    w = 2 * np.pi / (2.0 * np.mean(np.diff(crossings)) * DT)
    assert w == pytest.approx(math.sqrt(2.5 * K / J_A), rel=5e-3)


def _zero_torque_peak(v, f_hz, amp_rad):
    plant = SeaPlant(SeaPlantConfig((SeaJointParams(motor_viscous_nm_s_per_rad=v),)))
    ctl = SeaTorqueController(SeaControllerConfig(), 1)
    o, mode = plant.output, np.array([SeaMode.ZERO_TORQUE])
    n0 = 1500
    n = n0 + int(round(2.0 / f_hz / DT))
    y = np.zeros(n)
    for k in range(n):
        t = k * DT
        q = np.array([amp_rad * math.sin(2 * math.pi * f_hz * t)])
        qd = np.array([amp_rad * 2 * math.pi * f_hz * math.cos(2 * math.pi * f_hz * t)])
        y[k] = o.spring_torque_nm[0]
        c = ctl.step(DT, o.spring_torque_nm, q, qd, mode)
        plant.step(DT, c.motor_velocity_ref_rad_s, joint_angle_rad=q, joint_velocity_rad_s=qd)
    return float(np.max(np.abs(y[n0:])))


@pytest.mark.parametrize('v', [4.0, 0.0])
def test_sea_t8_zero_torque_peaks_from_0_5_to_3_hz(v):
    # Human moves the joint: phi_L = A sin(2 pi f t) with the same peak velocity 0.3*2pi rad/s
    # (A = 0.3 rad at 1 Hz) at every f. Independent linear prediction from (2.3) + (2.7):
    # tau_L/phi_L = -M/(M/K + G_i G_o + 1), M = J_A s^2 + (v + G_i) s; at mid frequencies
    # Z ~ (v + P_i)/(1 + P_i P_o) = 1.8 (v = 4) or 1.0 (v = 0) Nm s/rad.
    peaks = {}
    for f in (0.5, 1.0, 2.0, 3.0):
        amp = 0.3 / f
        s = 2j * np.pi * f
        gi, go = P_I + P_I / 3 / s, P_O + P_O / 3 / s
        mm = J_A * s ** 2 + (v + gi) * s
        expected = abs(mm / (mm / K + gi * go + 1.0)) * amp
        peaks[f] = _zero_torque_peak(v, f, amp)
        assert peaks[f] == pytest.approx(expected, rel=0.1)
        if f <= 2.0:                          # above, J_A s^2 adds to the felt impedance
            assert peaks[f] == pytest.approx((v + P_I) / (1 + P_I * P_O) * 0.3 * 2 * np.pi, rel=0.15)
    print(f'SEA-T8 zero-torque peak |tau_L| (v = {v}): '
          + ', '.join(f'{f} Hz {p:.2f} Nm' for f, p in peaks.items()))
    # thesis §2.4.1 hardware: ~5 Nm (backlash, stick-slip); the ideal plant stays below it
    assert max(peaks.values()) < (4.0 if v else 2.5)


def test_sea_c1_drive_velocity_filter_td_in_the_simulated_inner_loop():
    # eq. (2.7): tau_A = G_PI,i [w_A,ref - w_A/(T_d s + 1)]. Simulated drive (T_d = 2 ms) vs
    # the discrete 1 kHz model of the same loop over 0.5..50 Hz (tolerances as SEA-C4,
    # test_sea_discrete.py); T_d must visibly change the response (so it is really applied).
    from rehab_control.core.frequency_response import estimate_frf, multisine
    from rehab_control.core.sea_bandwidth import discrete_force_frf
    td, period = 0.002, 2.0
    f = np.arange(1, 101) * 0.5
    n, m = int(3 * period / DT), int(period / DT)
    u = multisine(f, 0.01, DT, n)
    plant = SeaPlant(SeaPlantConfig((SeaJointParams(drive_velocity_filter_s=td),)))
    ctl = SeaTorqueController(SeaControllerConfig(), 1)
    o, zero, mode = plant.output, np.zeros(1), np.array([SeaMode.TORQUE])
    y = np.zeros(n)
    for k in range(n):
        y[k] = o.spring_torque_nm[0]
        c = ctl.step(DT, o.spring_torque_nm, zero, zero, mode, torque_ref_nm=u[k:k + 1])
        plant.step(DT, c.motor_velocity_ref_rad_s, joint_angle_rad=zero)
    h = estimate_frf(u[m:], y[m:], f, DT, m * DT)
    lin = LinearPlant(friction_nm_s_rad=4.0)
    hd = discrete_force_frf(lin, CascadeGains(td_s=td), f, DT)
    h0 = discrete_force_frf(lin, CascadeGains(), f, DT)
    assert np.max(np.abs(20 * np.log10(np.abs(h / hd)))) <= 0.1
    assert np.max(np.abs(np.degrees(np.angle(h / hd)))) <= 1.5
    assert np.max(np.abs(20 * np.log10(np.abs(hd / h0)))) > 0.5     # the filter matters
    with pytest.raises(ValueError, match='drive_velocity_filter_s'):
        SeaJointParams(drive_velocity_filter_s=-1e-3)
