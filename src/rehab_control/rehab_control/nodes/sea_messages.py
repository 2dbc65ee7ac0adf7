"""Message boundary of the SEA nodes: SeaState / SeaReference <-> arrays, checked by name.

No control math: sizes, names, modes and finiteness are checked, values are copied into arrays
in the controller's joint order (rehab_sim sea_params.LOPES_JOINT_NAMES), and back.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from rehab_msgs.msg import SeaReference

LOPES_JOINTS: Tuple[str, ...] = (
    'pelvis_forward', 'pelvis_sideways',
    'left_hip_abduction', 'left_hip_flexion', 'left_knee_flexion',
    'right_hip_abduction', 'right_hip_flexion', 'right_knee_flexion')
REFERENCE_FIELDS = ('torque_nm', 'angle_ref_rad', 'velocity_ref_rad_s', 'stiffness_nm_rad', 'damping_nm_s_rad')

# (modes, torque_ref, angle_ref, velocity_ref, stiffness, damping): SeaTorqueController.step order
Reference = Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class SeaStateMapper:
    """Spring torque of a rehab_msgs/SeaState sample in a fixed joint order."""

    def __init__(self, joints: Sequence[str]) -> None:
        self.joints = tuple(joints)
        self.spring_torque = np.zeros(len(joints))

    def map(self, msg) -> Optional[str]:
        """Fill self.spring_torque; return None, or why the sample is refused."""
        if len(msg.spring_torque_nm) != len(msg.name):
            return f'{len(msg.name)} names but {len(msg.spring_torque_nm)} spring torques'
        index = {name: i for i, name in enumerate(msg.name)}
        for k, joint in enumerate(self.joints):
            i = index.get(joint)
            if i is None:
                return f'joint {joint!r} missing (got {list(msg.name)})'
            tau = msg.spring_torque_nm[i]
            if not math.isfinite(tau):
                return f'non-finite spring torque for joint {joint!r}'
            self.spring_torque[k] = tau
        return None


def parse_reference(msg: SeaReference, joints: Sequence[str]) -> Tuple[Optional[Reference], str]:
    """Reference arrays in `joints` order (unnamed joints: zero torque), or (None, why)."""
    n = len(msg.name)
    for field in ('mode',) + REFERENCE_FIELDS:
        if len(getattr(msg, field)) != n:
            return None, f'{n} names but {len(getattr(msg, field))} {field}'
    index = {name: i for i, name in enumerate(joints)}
    unknown = [name for name in msg.name if name not in index]
    if unknown or len(set(msg.name)) != n:
        return None, f'unknown or repeated joints {unknown or list(msg.name)}'
    if any(m > SeaReference.MODE_IMPEDANCE for m in msg.mode):
        return None, f'mode must be 0..2, got {list(msg.mode)}'
    values = np.array([getattr(msg, field) for field in REFERENCE_FIELDS], dtype=float)
    values = values.reshape(len(REFERENCE_FIELDS), n)
    if not np.all(np.isfinite(values)):
        return None, 'non-finite reference value'
    out = np.zeros((len(REFERENCE_FIELDS), len(joints)))
    modes = np.zeros(len(joints), dtype=int)
    rows = [index[name] for name in msg.name]
    out[:, rows] = values
    modes[rows] = list(msg.mode)
    return (modes, *out), ''


def stamp_msg(template, stamp_ns: int):
    """A builtin_interfaces/Time (taken from `template`) set to stamp_ns."""
    template.sec, template.nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return template


def reference_msg(stamp, joints: Sequence[str], out, ref: Optional[Reference]) -> SeaReference:
    """The reference the controller applied this tick (effective mode, clamped tau_L,ref)."""
    msg = SeaReference(name=list(joints), mode=[int(m) for m in out.effective_mode],
                       torque_nm=out.torque_ref_nm.tolist())
    zeros = [0.0] * len(joints)
    msg.angle_ref_rad, msg.velocity_ref_rad_s = (ref[2].tolist(), ref[3].tolist()) if ref else (zeros, zeros)
    msg.stiffness_nm_rad, msg.damping_nm_s_rad = (ref[4].tolist(), ref[5].tolist()) if ref else (zeros, zeros)
    msg.header.stamp = stamp
    return msg
