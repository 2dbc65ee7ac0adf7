"""Tests of the linear SEA loop models: thesis eqs. (2.9), (2.10), (2.12), (2.14)-(2.17), Fig. 2.7."""
import importlib.util
import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from rehab_control.core.passivity_formulas import coefficients_2_10
from rehab_control.core.sea_bandwidth import force_bandwidth, force_gain, force_phase_deg
from rehab_control.core.sea_linear import (
    CascadeGains,
    SeaPlant,
    bandwidth_bounds,
    cartesian_bandwidth_hz,
    display_stiffness_2_17,
    impedance_2_9,
    impedance_2_12,
    impedance_tf,
    stiffness_gain_for_display_2_17,
)

_spec = importlib.util.spec_from_file_location(
    "passivity_helpers", pathlib.Path(__file__).with_name("passivity_helpers.py"))
H = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(H)

LOPES = dict(k=155.0, ja=0.13, pi=5.0, ii=5 / 3, po=0.8, io=0.8 / 3)
W = np.geomspace(1e-2, 1e4, 25)


def _gains(**kw):
    return CascadeGains(p_i=kw.get("pi", 5.0), i_i=kw.get("ii", 5 / 3), p_o=kw.get("po", 0.8),
                        i_o=kw.get("io", 0.8 / 3), d_o=kw.get("do", 0.0), t_s=kw.get("t", 0.0),
                        td_s=kw.get("td", 0.0))


@pytest.mark.parametrize("extra", [{}, {"td": 0.005}, {"td": 0.002, "t": 0.01, "do": 0.05},
                                   {"ii": 0.0, "io": 0.0, "t": 0.02}])
def test_sea_a1_closed_form_2_9_matches_loop_solution(extra):
    g = _gains(**extra)
    z_loop = H.loop_solve_z(W, **{**LOPES, **extra})
    z_29 = np.array([impedance_2_9(1j * w, SeaPlant(), g) for w in W])
    z_tf = impedance_tf(SeaPlant(), g)(1j * W)
    assert np.max(np.abs(z_29 / z_loop - 1)) < 1e-9
    assert np.max(np.abs(z_tf / z_loop - 1)) < 1e-9


@pytest.mark.parametrize("p,je,v", [(155.0, 0.0, 0.0), (50.0, 0.4, 0.0), (80.0, 0.2, 4.0)])
def test_sea_a2_impedance_loop_matches_2_12_and_loop_solution(p, je, v):
    g = _gains()
    z_loop = H.loop_solve_z(W, **LOPES, p=p, je=je, v=v)
    z_tf = impedance_tf(SeaPlant(friction_nm_s_rad=v, load_inertia_kg_m2=je), g, p)(1j * W)
    assert np.max(np.abs(z_tf / z_loop - 1)) < 1e-9
    if v == 0:
        z_212 = np.array([impedance_2_12(1j * w, SeaPlant(load_inertia_kg_m2=je), g, p) for w in W])
        assert np.max(np.abs(z_212 / z_loop - 1)) < 1e-9


def test_sea_a2_asymptotes_2_14_2_15_and_display_stiffness_2_17():
    z = impedance_tf(SeaPlant(), _gains(), 100.0)
    assert (1j * 1e-4 * z(1j * 1e-4)).real == pytest.approx(100.0, rel=0.01)   # (2.14)
    assert (1j * 1e5 * z(1j * 1e5)).real == pytest.approx(155.0, rel=0.01)    # (2.15)
    g0 = _gains(ii=0.0, io=0.0)
    z0 = impedance_tf(SeaPlant(), g0, 100.0)
    k_disp = 100.0 * 4.0 / 5.0                                               # (2.17) by hand
    assert (1j * 1e-4 * z0(1j * 1e-4)).real == pytest.approx(k_disp, rel=1e-6)
    assert display_stiffness_2_17(g0, 100.0) == pytest.approx(k_disp)
    assert stiffness_gain_for_display_2_17(g0, 155.0) == pytest.approx(193.75)
    with pytest.raises(ValueError, match="p_o \\* p_i"):
        stiffness_gain_for_display_2_17(_gains(po=0.0), 1.0)


@pytest.mark.parametrize("extra", [{}, {"td": 0.005}, {"td": 0.002, "t": 0.01, "do": 0.05},
                                   {"td": 0.004, "t": 0.003, "do": 1e-3, "ii": 0.0}])
def test_coefficients_2_10_reproduce_real_part(extra):
    g = _gains(**extra)
    a, b, c, d = coefficients_2_10(SeaPlant(), g)
    k, ja = 155.0, 0.13
    pi, ii, po, io = g.p_i, g.i_i, g.p_o, g.i_o
    t, td, do = g.t_s, g.td_s, g.d_o
    dd = [k * io * ii, k * (ii * io * (t + td) + io * pi + ii * po),
          ii + k * ((io * pi + ii * po) * (td + t) + po * pi + do * ii + 1 + io * ii * t * td),
          pi + t * ii + k * ((io * pi + po * ii) * td * t + (po * pi + 1) * (td + t)
                             + do * pi + do * ii * td),
          k * (po * pi + 1) * td * t + k * do * pi * td + ja + t * pi, ja * (td + t), ja * td * t]
    for w in (0.5, 7.0, 90.0, 1500.0):
        r = 1 / abs(sum(di * (1j * w)**i for i, di in enumerate(dd)))**2
        re = H.loop_solve_z(w, **LOPES | {kk: extra[kk] for kk in extra})[0].real
        assert re == pytest.approx(r * (a * w**8 + b * w**6 + c * w**4 + d * w**2), rel=1e-7)


def test_sea_a7_bandwidth_bounds():
    g = _gains(ii=0.0, io=0.0)
    w1, w2 = bandwidth_bounds(g, 100.0, 0.5)
    assert w1 == pytest.approx(80.0)
    assert w2 == pytest.approx(math.sqrt(80.0 / 0.5))
    assert bandwidth_bounds(g, 100.0)[1] is None
    assert cartesian_bandwidth_hz(700.0, 0.95) == pytest.approx(4.3, abs=0.05)   # §2.4.2
    assert cartesian_bandwidth_hz(1500.0, 0.95) == pytest.approx(6.3, abs=0.05)


@pytest.mark.parametrize("v,f_hz,phase_deg", [(4.0, 14.6, -111.0), (0.0, 17.0, -143.0)])
def test_sea_t7_linear_bandwidth_and_phase(v, f_hz, phase_deg):
    bw = force_bandwidth(SeaPlant(friction_nm_s_rad=v), _gains())
    assert bw.bandwidth_hz == pytest.approx(f_hz, abs=0.1)
    assert bw.phase_at_bandwidth_deg == pytest.approx(phase_deg, abs=1.0)
    # independent: K Gi Go / (J_A s^2 + (v + Gi) s + K (1 + Gi Go)) on a fine grid
    w = np.linspace(2 * np.pi * 5, 2 * np.pi * 25, 200001)
    s = 1j * w
    gi, go = 5 + (5 / 3) / s, 0.8 + (0.8 / 3) / s
    hh = 155 * gi * go / (0.13 * s**2 + (v + gi) * s + 155 * (1 + gi * go))
    k = np.argmax(np.abs(hh) < 1 / math.sqrt(2))
    assert bw.bandwidth_hz == pytest.approx(w[k] / (2 * np.pi), abs=1e-3)
    assert force_phase_deg(SeaPlant(friction_nm_s_rad=v), _gains(), w[k:k + 1])[0] \
        == pytest.approx(np.degrees(np.angle(hh[k])) - (360 if np.angle(hh[k]) > 0 else 0), abs=1e-2)
    assert force_gain(SeaPlant(friction_nm_s_rad=v), _gains(), w[k:k + 1])[0] \
        == pytest.approx(abs(hh[k]), rel=1e-9)
    if v == 0:
        assert bw.peak_gain_db == pytest.approx(4.5, abs=0.1)


@pytest.mark.parametrize("field,val", [("stiffness_nm_rad", 0.0), ("stiffness_nm_rad", -1.0),
                                       ("motor_inertia_kg_m2", 0.0), ("friction_nm_s_rad", -1.0),
                                       ("load_inertia_kg_m2", float("nan")),
                                       ("stiffness_nm_rad", float("inf"))])
def test_plant_config_rules(field, val):
    with pytest.raises(ValueError, match=field):
        SeaPlant(**{field: val})


@pytest.mark.parametrize("field", ["p_i", "i_i", "p_o", "i_o", "d_o", "t_s", "td_s"])
@pytest.mark.parametrize("val", [-1e-3, float("nan"), float("inf")])
def test_gain_config_rules(field, val):
    with pytest.raises(ValueError, match=field):
        CascadeGains(**{field: val})


def test_negative_stiffness_p_refused():
    with pytest.raises(ValueError, match="stiffness_p_nm_rad"):
        impedance_tf(SeaPlant(), _gains(), -1.0)


def test_core_imports_without_rclpy():
    code = ("import sys; sys.modules['rclpy'] = None\n"
            "import rehab_control.core.passivity, rehab_control.core.sea_bandwidth\n"
            "import rehab_control.cli.passivity\n")
    root = pathlib.Path(__file__).resolve().parents[1]
    res = subprocess.run([sys.executable, "-c", code], env={"PYTHONPATH": str(root)},
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
