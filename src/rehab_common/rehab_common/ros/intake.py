"""The /joint_states boundary of a controller: joints by name, bad or repeated samples dropped."""
from __future__ import annotations

from typing import Optional, Sequence

from sensor_msgs.msg import JointState

from rehab_common.core.boundary import JointSampleMapper, stamp_to_ns
from rehab_common.ros.diagnostics import DiagnosticsReporter


class JointStateIntake:
    """Maps each JointState onto `joint_names`; counts what it refuses on /diagnostics.

    A sample with missing joints, wrong sizes or non-finite values is `dropped_joint_state`;
    one whose stamp is not newer than the last accepted one (the simulator's start-up re-sends,
    a replayed duplicate) is `repeated_states`. Accepted values are in `.position`/`.velocity`.
    """

    def __init__(self, joint_names: Sequence[str], diag: DiagnosticsReporter, need_velocity: bool = True) -> None:
        self.mapper = JointSampleMapper(joint_names, need_velocity)
        self.position, self.velocity = self.mapper.position, self.mapper.velocity
        self.diag = diag
        self.last_ns = -1

    def accept(self, msg: JointState) -> Optional[int]:
        """The sample's stamp [ns] if it is accepted, else None."""
        reason = self.mapper.map(msg.name, msg.position, msg.velocity)
        if reason:
            self.diag.drop('joint_state', reason)
            return None
        stamp = stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)
        if stamp <= self.last_ns:
            self.diag.count('repeated_states')
            return None
        self.last_ns = stamp
        return stamp
