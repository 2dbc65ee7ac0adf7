"""Boundary checks for incoming samples: map joints by name, refuse wrong sizes and non-finite values.

Pure (no ROS): nodes pass the message fields in as sequences and get arrays or a reason back.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np


class JointSampleMapper:
    """Map a JointState-like sample (names, positions, velocities) onto a fixed joint order.

    Args:
        joint_names: joints the consumer needs, in the order of its arrays.
        need_velocity: also require one finite velocity per mapped joint.
    """

    def __init__(self, joint_names: Sequence[str], need_velocity: bool = True) -> None:
        if not joint_names:
            raise ValueError('joint_names must not be empty')
        if len(set(joint_names)) != len(joint_names):
            raise ValueError(f'joint_names must be unique, got {list(joint_names)}')
        self.joint_names = tuple(joint_names)
        self.need_velocity = need_velocity
        self.position = np.zeros(len(joint_names))
        self.velocity = np.zeros(len(joint_names))

    def map(self, names: Sequence[str], position: Sequence[float],
            velocity: Sequence[float]) -> Optional[str]:
        """Fill self.position/self.velocity from one sample; return None, or why it was refused."""
        if len(position) != len(names):
            return f'{len(names)} names but {len(position)} positions'
        if self.need_velocity and len(velocity) != len(names):
            return f'{len(names)} names but {len(velocity)} velocities'
        index = {name: i for i, name in enumerate(names)}
        for k, joint in enumerate(self.joint_names):
            i = index.get(joint)
            if i is None:
                return f'joint {joint!r} missing (got {list(names)})'
            p = position[i]
            v = velocity[i] if self.need_velocity else 0.0
            if not (math.isfinite(p) and math.isfinite(v)):
                return f'non-finite value for joint {joint!r}'
            self.position[k] = p
            self.velocity[k] = v
        return None


def first_non_finite(values: Sequence[float]) -> Optional[int]:
    """Index of the first non-finite value, or None when all are finite."""
    for i, value in enumerate(values):
        if not math.isfinite(value):
            return i
    return None


def stamp_to_ns(sec: int, nanosec: int) -> int:
    """builtin_interfaces/Time fields to integer nanoseconds."""
    return int(sec) * 1_000_000_000 + int(nanosec)
