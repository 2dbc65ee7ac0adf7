"""Turn one ActuatorCommand's fields into the knee torque to apply (pure boundary check)."""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

MODE_OFF = 0        # rehab_msgs/ActuatorCommand.MODE_OFF
MODE_TORQUE = 1     # rehab_msgs/ActuatorCommand.MODE_TORQUE


@dataclass(frozen=True)
class TorqueCommand:
    """The torque a knee command asks for, after the limit."""
    value_nm: float
    clamped: bool


def command_torque(names: Sequence[str], modes: Sequence[int], values: Sequence[float],
                   joint: str, limit_nm: float) -> Tuple[Optional[TorqueCommand], str]:
    """(torque, '') for a valid command, (None, reason) otherwise. Beyond ±limit: clamped."""
    if not (len(names) == len(modes) == len(values)):
        return None, f'{len(names)} names, {len(modes)} modes, {len(values)} values'
    if joint not in names:
        return None, f'joint {joint!r} missing (got {list(names)})'
    i = list(names).index(joint)
    mode, value = int(modes[i]), float(values[i])
    if mode == MODE_OFF:
        return TorqueCommand(0.0, False), ''
    if mode != MODE_TORQUE:
        return None, f'mode {mode} not supported by the knee actuator (torque only)'
    if not math.isfinite(value):
        return None, 'non-finite torque'
    clamped = abs(value) > limit_nm
    return TorqueCommand(max(-limit_nm, min(limit_nm, value)), clamped), ''
