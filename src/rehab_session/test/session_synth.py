"""Synthetic knee sessions for the replay/analysis tests: real CDR (rclpy serialization) via BagWriter."""
from __future__ import annotations

import math
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from rehab_msgs.msg import KneeAssistanceTerms, KneeGroundTruth, OscillatorState
from rehab_session.core.bag_writer import BagWriter, BagWriterConfig, TopicSpec
from rehab_session.core.msgdefs import build_definition

TYPES = {'/joint_states': 'sensor_msgs/msg/JointState',
         '/knee/interaction_force': 'geometry_msgs/msg/WrenchStamped',
         '/sim/knee/ground_truth': 'rehab_msgs/msg/KneeGroundTruth',
         '/oscillator/state': 'rehab_msgs/msg/OscillatorState',
         '/knee_assistance/terms': 'rehab_msgs/msg/KneeAssistanceTerms',
         '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray'}
FREQ = 0.6 * 2 * math.pi


def _stamp(msg, t_ns):
    msg.header.stamp.sec, msg.header.stamp.nanosec = t_ns // 10**9, t_ns % 10**9
    msg.header.frame_id = 'knee'
    return msg


def knee_messages(n: int, period_ns: int = 1_000_000, gap_at: int = -1):
    """Yield (topic, t_ns, cdr) of an n-sample knee session: 1 kHz streams, 1 Hz diagnostics."""
    for i in range(n):
        if 0 <= gap_at <= i < gap_at + 20:  # a 20-sample hole
            continue
        t_ns = i * period_ns
        t = t_ns * 1e-9
        angle = 0.44 * math.sin(FREQ * t)
        yield '/joint_states', t_ns, serialize_message(_stamp(JointState(
            name=['knee'], position=[angle], velocity=[0.44 * FREQ * math.cos(FREQ * t)], effort=[0.1]), t_ns))
        f = WrenchStamped()
        f.wrench.force.x = 2.0 * math.sin(FREQ * t + 0.3)
        yield '/knee/interaction_force', t_ns, serialize_message(_stamp(f, t_ns))
        yield '/sim/knee/ground_truth', t_ns, serialize_message(_stamp(KneeGroundTruth(
            human_torque_nm=math.cos(FREQ * t), movement_frequency_rad_s=FREQ), t_ns))
        omega = FREQ + (2.5 - FREQ) * math.exp(-t)
        yield '/oscillator/state', t_ns, serialize_message(_stamp(OscillatorState(
            joint_name='knee', frequency_rad_s=[omega], amplitude_rad=[0.44],
            phase_rad=(FREQ * t) % (2 * math.pi), estimated_angle_rad=angle + 0.01), t_ns))
        yield '/knee_assistance/terms', t_ns, serialize_message(_stamp(KneeAssistanceTerms(
            assist_torque_nm=0.5 * math.cos(FREQ * t), total_torque_nm=0.6 * math.cos(FREQ * t)), t_ns))
        if i % 1000 == 0:
            st = DiagnosticStatus(name='/knee_sim', values=[KeyValue(key='deadline_misses', value=str(i // 1000)),
                                                             KeyValue(key='real_time_factor', value='1.0')])
            d = DiagnosticArray(status=[st])
            yield '/diagnostics', t_ns, serialize_message(_stamp(d, t_ns))


def write_knee_bag(bag_dir: Path, n: int, gap_at: int = -1, chunk: int = 1 << 20, topics=None) -> Path:
    """Write a synthetic knee session bag folder; returns it."""
    w = BagWriter(Path(bag_dir), BagWriterConfig(chunk_size_bytes=chunk),
                  {'rehab_session': {'scenario_name': 'synthetic'}})
    ids = {t: w.add_topic(TopicSpec(t, ty, build_definition(ty))) for t, ty in TYPES.items()
           if topics is None or t in topics}
    for topic, t_ns, data in knee_messages(n, gap_at=gap_at):
        if topic in ids:
            w.write(ids[topic], data, t_ns)
    w.close()
    return Path(bag_dir)
