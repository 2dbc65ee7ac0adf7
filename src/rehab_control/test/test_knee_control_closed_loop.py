"""Closed-loop tests: knee simulator core + knee assistance core, no ROS (report §4.1, §3.2.2).

Default movement: +-25 deg (0.44 rad) at 0.6 Hz around the hanging position, 25 s at 1 kHz.
The assist test feeds the true desired-trajectory derivatives as the estimate (stand-in for
the adaptive oscillator of report §3.2.1).
"""
import math
import pathlib
import sys

import numpy as np
import pytest

try:
    import rehab_sim  # noqa: F401
except ImportError:  # run from the rehab_control package alone: use the sibling source tree
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / 'rehab_sim'))

from rehab_control.core.knee_assistance import KneeAssistance
from rehab_control.core.knee_assistance_config import KneeAssistanceConfig
from rehab_sim.core.knee_movement import MovementConfig
from rehab_sim.core.knee_sim_config import KneeSimConfig
from rehab_sim.core.knee_simulator import KneeSimulator

DURATION_S = 25.0


def _run(mode, gain=0.0, movement=MovementConfig()):
    sim = KneeSimulator(KneeSimConfig(), movement, seed=3)
    ctl = KneeAssistance(KneeAssistanceConfig(mode=mode, assist_gain=gain))
    n = int(DURATION_S * 1000)
    force = np.empty(n)
    human = np.empty(n)
    err = np.empty(n)
    s = sim.state
    tau = 0.0
    for i in range(n):
        sim.step(tau)
        cmd = ctl.step(s.time_s, s.angle_rad, s.velocity_rad_s, s.interaction_force_n,
                       (s.desired_angle_rad, s.desired_velocity_rad_s, s.desired_acceleration_rad_s2))
        tau = cmd.torque_nm
        force[i] = s.interaction_force_true_n
        human[i] = s.human_torque_nm
        err[i] = s.shank_angle_rad - s.desired_angle_rad
    k = int(0.8 * n)  # last 20 % of the run
    rms = lambda x: float(np.sqrt(np.mean(x[k:] ** 2)))  # noqa: E731
    return dict(force=rms(force), human=rms(human), err_deg=math.degrees(rms(err)),
                clamps=cmd.clamp_count)


@pytest.fixture(scope='module')
def runs():
    return {'off': _run('off'), 'transparent': _run('transparent'), 'assist': _run('assist', 0.5)}


def test_transparent_halves_interaction_force(runs):
    off, tr = runs['off'], runs['transparent']
    print(f"RMS force off {off['force']:.2f} N, transparent {tr['force']:.2f} N")
    assert tr['force'] < 0.5 * off['force']
    assert tr['clamps'] == 0
    assert tr['err_deg'] < 1.0  # the wearer still tracks


def test_assist_lowers_wearer_torque(runs):
    off, tr, asst = runs['off'], runs['transparent'], runs['assist']
    print(f"RMS wearer torque off {off['human']:.3f}, transparent {tr['human']:.3f}, "
          f"assist K=0.5 {asst['human']:.3f} N m")
    assert asst['human'] <= 0.75 * off['human']
    # Against transparent, the ideal share is 1/(1+K) = 2/3 (report eq. (3.8)).
    assert asst['human'] / tr['human'] == pytest.approx(2.0 / 3.0, abs=0.1)
    assert asst['err_deg'] < 1.0


def test_assist_lowers_wearer_torque_in_seated_extension_exercise():
    # Gravity-dominated variant: 0 -> 50 deg extension around a 25 deg offset.
    mv = MovementConfig(offset_rad=0.44)
    off, asst = _run('off', movement=mv), _run('assist', 0.5, movement=mv)
    print(f"offset movement: RMS wearer torque off {off['human']:.3f}, assist {asst['human']:.3f} N m")
    assert asst['human'] <= 0.75 * off['human']
