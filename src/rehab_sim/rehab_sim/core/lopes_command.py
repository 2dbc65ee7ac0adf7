"""Boundary check of one LOPES ActuatorCommand (pure): names, sizes, modes, finiteness, limits.

The LOPES drives take motor-velocity references (the inner PI velocity loop runs in the drive,
thesis §2.4.1, eq. (2.5)/(2.7)), so:
- MODE_MOTOR_VELOCITY: value = omega_A,ref at the joint side, rad/s (m/s for the pelvis SEAs);
  beyond the motor velocity limit it is clamped and the clamp is reported.
- MODE_OFF: the joint's safe state, zero spring torque. The drive cannot produce it alone, so the
  simulator computes omega_ref = q' - r (phi_A - phi_L): the motor follows the joint and bleeds
  the spring deflection off at rate r (LopesSimConfig.off_relax_rate_1_s). Value ignored.
- MODE_TORQUE: not offered by the LOPES drive interface; the command is dropped (the outer
  torque loop of eq. (2.6) belongs to the controller).
A command must name every actuated joint exactly once (any order); otherwise, or with unequal
array sizes, an unknown mode or a non-finite value, the whole command is refused with a reason.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

import numpy as np

MODE_OFF = 0               # rehab_msgs/ActuatorCommand.MODE_OFF
MODE_TORQUE = 1            # rehab_msgs/ActuatorCommand.MODE_TORQUE
MODE_MOTOR_VELOCITY = 2    # rehab_msgs/ActuatorCommand.MODE_MOTOR_VELOCITY


@dataclass(frozen=True)
class LopesCommand:
    """A checked command in the simulator's joint order."""

    off: np.ndarray                    # bool (N,): joint in MODE_OFF
    velocity_ref_rad_s: np.ndarray     # (N,) omega_A,ref after clamping (0 where off)
    clamped: int                       # number of joints whose reference was clamped


def off_command(n: int) -> LopesCommand:
    """Every joint in MODE_OFF (the safe state)."""
    return LopesCommand(np.ones(n, dtype=bool), np.zeros(n), 0)


def parse_command(names: Sequence[str], modes: Sequence[int], values: Sequence[float],
                  joint_names: Sequence[str], velocity_limit_rad_s: np.ndarray
                  ) -> Tuple[Optional[LopesCommand], str]:
    """(command, '') for a valid command, (None, reason) otherwise.

    Args:
        names, modes, values: the ActuatorCommand fields.
        joint_names: the actuated joints, in the simulator's order.
        velocity_limit_rad_s: per-joint |omega_ref| limit, same order.
    """
    if not (len(names) == len(modes) == len(values)):
        return None, f'{len(names)} names, {len(modes)} modes, {len(values)} values'
    if len(names) != len(joint_names) or set(names) != set(joint_names):
        return None, f'expected the {len(joint_names)} joints {list(joint_names)}, got {list(names)}'
    index = {name: i for i, name in enumerate(names)}
    n = len(joint_names)
    off = np.zeros(n, dtype=bool)
    ref = np.zeros(n)
    for k, joint in enumerate(joint_names):
        i = index[joint]
        mode, value = int(modes[i]), float(values[i])
        if mode == MODE_OFF:
            off[k] = True
        elif mode == MODE_MOTOR_VELOCITY:
            if not math.isfinite(value):
                return None, f'non-finite motor velocity for joint {joint!r}'
            ref[k] = value
        elif mode == MODE_TORQUE:
            return None, f'MODE_TORQUE for joint {joint!r}: LOPES drives take motor velocity references'
        else:
            return None, f'unknown mode {mode} for joint {joint!r}'
    limited = np.clip(ref, -velocity_limit_rad_s, velocity_limit_rad_s)
    return LopesCommand(off, limited, int(np.count_nonzero(limited != ref))), ''
