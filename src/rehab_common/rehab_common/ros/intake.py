"""The /joint_states boundary of a controller: joints by name, bad or repeated samples dropped.

A re-sent state (same stamp as the last one answered) is answered again with the same messages
(rehab_common.core.last_answer): `answer()` publishes and remembers what a state was answered with.
"""
from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

from sensor_msgs.msg import JointState

from rehab_common.core.boundary import JointSampleMapper, stamp_to_ns
from rehab_common.core.last_answer import NEW, RESEND, LastAnswer
from rehab_common.ros.diagnostics import DiagnosticsReporter


class JointStateIntake:
    """Maps each JointState onto `joint_names`; counts what it refuses on /diagnostics.

    A sample with missing joints, wrong sizes or non-finite values is `dropped_joint_state`.
    One with the stamp of the last state answered (the simulator's start-up re-send) gets the
    same answer again, `resent_answers`; any other not newer than the last accepted one (older,
    or its answer still pending, a replayed duplicate) is `repeated_states`.
    Accepted values are in `.position`/`.velocity`.
    """

    def __init__(self, joint_names: Sequence[str], diag: DiagnosticsReporter, need_velocity: bool = True) -> None:
        self.mapper = JointSampleMapper(joint_names, need_velocity)
        self.position, self.velocity = self.mapper.position, self.mapper.velocity
        self.diag = diag
        self.last = LastAnswer()

    @property
    def last_ns(self) -> int:
        """Stamp of the last accepted sample [ns] (-1 before any)."""
        return self.last.accepted_ns

    def accept(self, msg: JointState) -> Optional[int]:
        """The sample's stamp [ns] if it is new (values mapped), else None (dropped or re-answered)."""
        reason = self.mapper.map(msg.name, msg.position, msg.velocity)
        if reason:
            self.diag.drop('joint_state', reason)
            return None
        stamp = stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)
        verdict = self.last.classify(stamp)
        if verdict == NEW:
            return stamp
        if verdict == RESEND:
            for publisher, out in self.last.answer:
                publisher.publish(out)
            self.diag.count('resent_answers')
        else:
            self.diag.count('repeated_states')
        return None

    def answer(self, stamp_ns: int, *outputs: Tuple[Any, Any]) -> None:
        """Publish each (publisher, message) in order as the answer to the state stamped `stamp_ns` [ns]."""
        for publisher, out in outputs:
            publisher.publish(out)
        self.last.remember(stamp_ns, outputs)
