"""LOPES-1: every actuated DoF of the URDF has one SEA, and the simulator's SEA parameters are the
description's Table A.2 entries (docs/requirements-sea-lopes.md).

Table A.2 numbers are typed in here from the thesis (App. A), independently of both modules.
"""
import pathlib
import sys

import pytest

from rehab_description.core.lopes_actuators import LOPES_ACTUATORS, sea_spec_for_joint
from rehab_description.lopes_model import LOPES_JOINT_NAMES

try:
    import rehab_sim  # noqa: F401
except ImportError:  # source checkout without the install space
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / 'rehab_sim'))
from rehab_sim.core.sea_params import LOPES_JOINT_NAMES as SIM_JOINTS  # noqa: E402
from rehab_sim.core.sea_params import lopes_joint_params  # noqa: E402

# Table A.2: (J_A kg m^2 or m_A kg, r_d m, k_s N/m); None where the table has no value
TABLE_A2 = {'hip_abduction': (0.13, 0.047, 57.2e3), 'hip_flexion': (0.13, 0.047, 35.1e3),
            'knee_flexion': (0.13, 0.047, 35.1e3), 'pelvis_sideways': (1.2, 0.098, 3.98e3),
            'pelvis_forward': (2.3, None, None)}


def _row(joint):
    return next(v for k, v in TABLE_A2.items() if joint.endswith(k))


def test_lopes1_the_eight_actuated_dofs_are_the_urdf_joints_minus_the_passive_vertical():
    actuated = tuple(j for j in LOPES_JOINT_NAMES if j != 'pelvis_vertical')
    assert SIM_JOINTS == actuated and set(LOPES_ACTUATORS) == set(actuated)


@pytest.mark.parametrize('joint', [j for j in LOPES_JOINT_NAMES if j != 'pelvis_vertical'])
def test_lopes1_simulator_sea_matches_table_a2_and_the_description(joint):
    inertia, r_d, k_s = _row(joint)
    spec = sea_spec_for_joint(joint)
    sim = lopes_joint_params()[SIM_JOINTS.index(joint)]
    assert spec.reflected_inertia == inertia == sim.motor_inertia_kg_m2
    assert sim.spring_stiffness_nm_per_rad == pytest.approx(spec.stiffness, rel=1e-12)
    if spec.rotary:                                   # App. A: K = 2 k_s r_d^2
        assert spec.stiffness == pytest.approx(2 * k_s * r_d ** 2, rel=1e-12)
    elif k_s is not None:                             # translatory: 2 k_s (ASSUMED reading)
        assert spec.stiffness == pytest.approx(2 * k_s, rel=1e-12)
    else:                                             # no Table A.2 spring data
        assert spec.assumed
