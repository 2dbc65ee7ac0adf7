"""The one LOPES URDF loads in Pinocchio and MuJoCo and both models agree (issue 4)."""
from pathlib import Path
import re
import sys

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from rehab_description import urdf_path

POSTURES = [
    np.zeros(9),
    np.array([0.05, -0.03, 0.02, 0.1, 0.4, 0.9, -0.2, -0.3, 0.2]),
    np.array([-0.1, 0.1, -0.05, 0.3, 1.2, 1.8, 0.05, 0.8, 0.0]),
]


@pytest.fixture(scope='module')
def models():
    path = urdf_path()
    return pin.buildModelFromUrdf(path), mujoco.MjModel.from_xml_path(path)


def test_urdf_path_found_from_source_tree():
    path = Path(urdf_path())
    assert path.is_file() and path.name == 'lopes.urdf'


def test_unknown_values_are_marked_assumed():
    text = Path(urdf_path()).read_text()
    assert text.count('ASSUMED:') >= 10
    # Every inertial/limit of a non-Table-A.1 body sits under an ASSUMED comment.
    for link in ('pelvis_bf_carriage', 'pelvis_lr_carriage', 'pelvis', 'left_hip_abduction_link'):
        block = re.search(rf'<link name="{link}">(.*?)</link>', text, re.S).group(1)
        assert 'ASSUMED' in block or link == 'pelvis_bf_carriage' and '35 kg - 27 kg' in block


def test_joint_names_order_and_types_agree(models):
    pm, mm = models
    pin_names = list(pm.names[1:])
    mj_names = [mm.joint(i).name for i in range(mm.njnt)]
    assert pin_names == mj_names
    assert pm.nq == mm.nq == 9 and pm.nv == mm.nv == 9
    for i, name in enumerate(mj_names):
        jid = pm.getJointId(name)
        prismatic = mm.jnt_type[i] == mujoco.mjtJoint.mjJNT_SLIDE
        assert prismatic == pm.joints[jid].shortname().startswith('JointModelP')
        assert pm.joints[jid].idx_q == mm.jnt_qposadr[i]
        assert np.allclose([pm.lowerPositionLimit[jid - 1], pm.upperPositionLimit[jid - 1]], mm.jnt_range[i])


def test_masses_coms_inertias_agree(models):
    pm, mm = models
    for i in range(mm.njnt):
        name = mm.joint(i).name
        body = mm.jnt_bodyid[i]
        inertia = pm.inertias[pm.getJointId(name)]
        assert mm.body_mass[body] == pytest.approx(inertia.mass, abs=1e-12)
        assert np.allclose(mm.body_ipos[body], inertia.lever, atol=1e-12)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, mm.body_iquat[body])
        rot = rot.reshape(3, 3)
        assert np.allclose(rot @ np.diag(mm.body_inertia[body]) @ rot.T, inertia.inertia, atol=1e-12)


def test_no_contacts_from_visual_geoms(models):
    _, mm = models
    assert np.all(mm.geom_contype == 0) and np.all(mm.geom_conaffinity == 0)


@pytest.mark.parametrize('q', POSTURES)
def test_gravity_mass_matrix_and_ankles_agree(models, q):
    pm, mm = models
    pd, md = pm.createData(), mujoco.MjData(mm)
    md.qpos[:] = q
    md.qvel[:] = 0.0
    mujoco.mj_forward(mm, md)
    g_pin = pin.computeGeneralizedGravity(pm, pd, q)
    assert np.allclose(md.qfrc_bias, g_pin, atol=1e-9)
    m_mj = np.zeros((mm.nv, mm.nv))
    mujoco.mj_fullM(mm, md, m_mj)  # MuJoCo 4 signature (m, d, dst)
    m_pin = pin.crba(pm, pd, q)
    assert np.allclose(m_mj, np.triu(m_pin) + np.triu(m_pin, 1).T, atol=1e-9)
    pin.forwardKinematics(pm, pd, q)
    pin.updateFramePlacements(pm, pd)
    for side in ('left', 'right'):
        fid = pm.getFrameId(f'{side}_ankle')
        assert np.allclose(md.body(f'{side}_ankle').xpos, pd.oMf[fid].translation, atol=1e-12)


def test_description_setup_installs_urdf():
    setup_py = (Path(__file__).resolve().parents[1] / 'setup.py').read_text()
    assert "'share/' + package_name + '/urdf'" in setup_py
    assert 'share/ament_index/resource_index/packages' in setup_py


def test_model_wrapper_imports_without_ros():
    saved = {k: sys.modules.get(k) for k in ('rclpy',)}
    sys.modules['rclpy'] = None
    try:
        import importlib

        import rehab_description.core.cartesian_limits as cl
        import rehab_description.lopes_model as lm
        importlib.reload(cl)
        importlib.reload(lm)
    finally:
        for k, v in saved.items():
            if v is None:
                sys.modules.pop(k, None)
            else:
                sys.modules[k] = v
