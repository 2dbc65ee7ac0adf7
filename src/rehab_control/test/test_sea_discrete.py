"""SEA-C4 (discrete 1 kHz loop vs the continuous (2.7) model) and SEA-T7 motor saturation.

Tolerances (ours; spec SEA-C4 names the band, not the numbers), over 0.5 .. 50 Hz:
- discrete loop vs continuous (2.7) with a half-sample delay e^{-sT/2} on w_A,ref (ZOH model):
  |magnitude error| <= 0.1 dB, |phase error| <= 0.5 deg (measured 0.04 dB, 0.03 deg; the rest
  is the ZOH's sinc gain, -0.036 dB at 50 Hz);
- discrete loop vs continuous (2.7) WITHOUT delay: <= 1 dB, <= 10 deg (measured 0.36 dB / 0.56 dB
  near the 10-15 Hz peak for v = 4 / v = 0, 9.5 deg lag at 50 Hz: the delay must be modelled);
- with D_o > 0 the backward-Euler derivative adds about another T/2 on the D path: <= 0.6 dB,
  <= 4.5 deg vs the delayed model (measured 0.48 dB, 3.7 deg at 50 Hz for D_o = 0.05, T = 0.01);
  T_d = 2 ms (discretised exactly here): as without it (0.04 dB, 0.02 deg);
- time-domain SeaPlant + SeaTorqueController vs the discrete model: <= 0.1 dB, <= 1.5 deg
  (measured 0.06 dB, 1.0 deg at 50 Hz: the simulator integrates the drive loop with 10 kHz
  semi-implicit Euler, which lags like ~h/2 = 50 us).
"""

import pathlib
import sys

import numpy as np
import pytest

from rehab_control.core.frequency_response import bandwidth_from_frf, estimate_frf, multisine, sine_fit
from rehab_control.core.sea_bandwidth import delayed_force_frf, discrete_force_frf
from rehab_control.core.sea_controller import SeaControllerConfig, SeaMode, SeaTorqueController
from rehab_control.core.sea_linear import CascadeGains, SeaPlant, force_tf

try:
    import rehab_sim  # noqa: F401
except ImportError:  # source checkout without the install space
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / 'rehab_sim'))
from rehab_sim.core.sea_params import SeaJointParams, SeaPlantConfig  # noqa: E402
from rehab_sim.core.sea_plant import SeaPlant as SimPlant  # noqa: E402

T = 1e-3
F_BAND = np.arange(1, 101) * 0.5          # 0.5 .. 50 Hz


def _db(a, b):
    return 20 * np.log10(np.abs(a / b))


def _deg(a, b):
    return np.degrees(np.angle(a / b))


@pytest.mark.parametrize("gains", [CascadeGains(), CascadeGains(td_s=0.005),
                                   CascadeGains(d_o=0.05, t_s=0.01)])
def test_zero_delay_model_is_force_tf(gains):
    plant = SeaPlant(friction_nm_s_rad=4.0)
    h = delayed_force_frf(plant, gains, F_BAND, 0.0)
    np.testing.assert_allclose(h, force_tf(plant, gains)(2j * np.pi * F_BAND), rtol=1e-10)


@pytest.mark.parametrize("v", [4.0, 0.0])
def test_discrete_loop_matches_continuous_model_with_half_sample_delay(v):
    plant, gains = SeaPlant(friction_nm_s_rad=v), CascadeGains()
    hd = discrete_force_frf(plant, gains, F_BAND, T)
    hh = delayed_force_frf(plant, gains, F_BAND, T / 2)
    hc = force_tf(plant, gains)(2j * np.pi * F_BAND)
    assert np.max(np.abs(_db(hd, hh))) <= 0.1 and np.max(np.abs(_deg(hd, hh))) <= 0.5
    assert np.max(np.abs(_db(hd, hc))) <= 1.0 and np.max(np.abs(_deg(hd, hc))) <= 10.0
    # without the delay the phase error grows like the half-sample lag: ~9 deg at 50 Hz
    assert _deg(hd, hc)[-1] == pytest.approx(-360 * 50 * T / 2, abs=1.0)


def test_discrete_loop_with_d_term_and_velocity_filter():
    plant = SeaPlant(friction_nm_s_rad=4.0)
    for gains, tol_db, tol_deg in ((CascadeGains(d_o=0.05, t_s=0.01), 0.6, 4.5),
                                   (CascadeGains(td_s=0.002), 0.1, 0.5)):
        hd = discrete_force_frf(plant, gains, F_BAND, T)
        hh = delayed_force_frf(plant, gains, F_BAND, T / 2)
        assert np.max(np.abs(_db(hd, hh))) <= tol_db and np.max(np.abs(_deg(hd, hh))) <= tol_deg


def _sim_loop(ref, v=4.0):
    plant = SimPlant(SeaPlantConfig(joints=(SeaJointParams(motor_viscous_nm_s_per_rad=v),)))
    ctl = SeaTorqueController(SeaControllerConfig(), 1)
    o, n = plant.output, ref.size
    y, sat = np.zeros(n), np.zeros(n, dtype=bool)
    zero, mode = np.zeros(1), np.array([SeaMode.TORQUE])
    for k in range(n):
        y[k] = o.spring_torque_nm[0]                    # sampled at the tick start
        c = ctl.step(T, o.spring_torque_nm, zero, zero, mode, torque_ref_nm=ref[k:k + 1])
        plant.step(T, c.motor_velocity_ref_rad_s, joint_angle_rad=zero)
        sat[k] = o.torque_saturated[0]
    return y, sat, ctl


def test_time_domain_loop_matches_discrete_model_up_to_50_hz(v=4.0):
    period = 2.0
    n, m = int(3 * period / T), int(period / T)
    u = multisine(F_BAND, 0.01, T, n)                    # small: linear, no saturation
    y, sat, _ = _sim_loop(u, v)
    assert not sat.any()
    h = estimate_frf(u[m:], y[m:], F_BAND, T, m * T)
    hd = discrete_force_frf(SeaPlant(friction_nm_s_rad=v), CascadeGains(), F_BAND, T)
    assert np.max(np.abs(_db(h, hd))) <= 0.1 and np.max(np.abs(_deg(h, hd))) <= 1.5


def _sine_response(amp, f_hz, n=1500, m=500):
    t = np.arange(n) * T
    y, sat, ctl = _sim_loop(amp * np.sin(2 * np.pi * f_hz * t))
    fr = np.array([f_hz, 3 * f_hz])
    c = sine_fit(y[m:], fr, T, m * T)
    return {"H": c[0] / (-1j * amp), "out_nm": abs(c[0]), "h3": abs(c[1]) / abs(c[0]),
            "sat_ticks": int(sat[m:].sum()), "vclamp": int(ctl.counters.velocity_clamped[0])}


def test_sea_t7_motor_saturation_at_16_hz():
    # thesis §2.4.1: "motor saturation prohibits amplitudes larger than 5 Nm at this frequency"
    # (16 Hz). With the assumed 40 Nm motor limit (sea_params) the onset is at ~5 Nm OUTPUT
    # amplitude; the 5 Nm REFERENCE itself (|H(16 Hz)| = 0.61 -> 3 Nm out) does not saturate.
    lin = discrete_force_frf(SeaPlant(friction_nm_s_rad=4.0), CascadeGains(), np.array([16.0]), T)[0]
    r = {a: _sine_response(a, 16.0) for a in (5.0, 8.0, 10.0, 15.0)}
    assert r[5.0]["sat_ticks"] == 0 and r[8.0]["sat_ticks"] == 0
    assert abs(r[5.0]["H"]) == pytest.approx(abs(lin), rel=0.01)
    assert 4.5 < r[8.0]["out_nm"] < 5.5                  # largest unsaturated output ~5 Nm
    # beyond: the saturation counts rise and the response degrades (gain, lag, distortion)
    assert 0 < r[10.0]["sat_ticks"] < r[15.0]["sat_ticks"]
    assert abs(r[5.0]["H"]) > abs(r[10.0]["H"]) * 1.05 > abs(r[15.0]["H"]) * 1.05
    assert np.angle(r[15.0]["H"]) < np.angle(r[5.0]["H"]) - np.radians(5)
    assert r[15.0]["h3"] > 100 * r[5.0]["h3"] and r[15.0]["h3"] > 0.01
    assert r[15.0]["out_nm"] < 1.3 * r[8.0]["out_nm"]   # output amplitude capped near 5-6 Nm
    assert r[15.0]["vclamp"] > 0 == r[5.0]["vclamp"]


def test_sea_t7_stepped_sine_bandwidth_at_5_and_10_nm():
    # the bandwidth experiment rerun at the thesis amplitude: unchanged at 5 Nm, lower at 10 Nm
    f = np.array([10.0, 13.0, 16.0, 20.0])
    res = {a: [_sine_response(a, fk, n=900) for fk in f] for a in (5.0, 10.0)}
    bw = {a: bandwidth_from_frf(f, np.array([x["H"] for x in res[a]]))[0] for a in res}
    lin = bandwidth_from_frf(f, discrete_force_frf(SeaPlant(friction_nm_s_rad=4.0),
                                                   CascadeGains(), f, T))[0]
    assert sum(x["sat_ticks"] for x in res[5.0]) == 0
    assert bw[5.0] == pytest.approx(lin, abs=0.05)
    assert sum(x["sat_ticks"] for x in res[10.0]) > 200
    assert bw[10.0] < bw[5.0] - 0.3


def test_discrete_frf_validation():
    plant, gains = SeaPlant(), CascadeGains()
    with pytest.raises(ValueError, match="period_s"):
        discrete_force_frf(plant, gains, F_BAND, 0.0)
    with pytest.raises(ValueError, match="freqs_hz"):
        discrete_force_frf(plant, gains, np.array([500.0]), T)
    with pytest.raises(ValueError, match="delay_s"):
        delayed_force_frf(plant, gains, F_BAND, -1e-3)
