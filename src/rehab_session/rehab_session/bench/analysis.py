"""Benchmark: synthesise a long knee session (BagWriter, not ROS) and time `scripts/analyze` on it.

``python -m rehab_session.bench.analysis [--hours H] [--keep DIR] [--no-docs]`` prints a markdown section
and writes it into docs/benchmarks.md (section 'analysis'). The bag is synthesised in bulk
(bench/fast_bag.py: five 1 kHz knee topics, no /diagnostics); :func:`synthesise` (per message through
BagWriter, with 1 Hz diagnostics) stays for the recorder benchmark.
Messages: the five 1 kHz knee topics (joint states, interaction force, ground truth, oscillator
state, assistance terms) + 1 Hz diagnostics; payloads are real CDR from rclpy serialization of
one template per topic, with the stamp and one value patched per message (so zstd cannot
collapse them).
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path
import shutil
import struct
import sys
import tempfile
import time
from typing import List, Optional

import numpy as np


def synthesise(bag_dir: Path, seconds: float, rate_hz: float = 1000.0) -> int:
    """Write the bag of every 1 kHz knee-graph topic but /clock (:func:`streams` with /knee/command) and
    1 Hz diagnostics; returns the number of messages."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message

    from rehab_session.core.bag_writer import BagWriter, BagWriterConfig, TopicSpec
    from rehab_session.core.msgdefs import build_definition

    w = BagWriter(bag_dir, BagWriterConfig(), {'rehab_session': {'scenario_name': 'bench'}})
    topics = [(w.add_topic(TopicSpec(topic, tname, defn)), bytearray(data), off)
              for topic, tname, defn, data, off in streams(with_command=True)]
    diag_t = DiagnosticArray
    did = w.add_topic(TopicSpec('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray',
                                build_definition('diagnostic_msgs/msg/DiagnosticArray')))
    n_steps = int(seconds * rate_hz)
    period = int(round(1e9 / rate_hz))
    pack, write, n = struct.pack_into, w._guard, 0
    for i in range(n_steps):
        t_ns = i * period
        sec, nsec = divmod(t_ns, 1_000_000_000)
        value = math.sin(3.77e-9 * t_ns)
        for tid, buf, off in topics:
            pack('<iI', buf, 4, sec, nsec)
            pack('<d', buf, off, value)
            w._write(tid, bytes(buf), t_ns, t_ns)
        n += len(topics)
        if i % int(rate_hz) == 0:
            st = DiagnosticStatus(name='/knee_sim', values=[KeyValue(key='deadline_misses', value='0'),
                                                             KeyValue(key='real_time_factor', value='1.0')])
            d = diag_t(status=[st])
            d.header.stamp.sec = sec
            w._write(did, serialize_message(d), t_ns, t_ns)
            n += 1
    del write
    w.close()
    return n


def streams(with_command: bool = False):
    """(topic, type, definition, template CDR, offset of the patched value) of the five knee topics
    (+ /knee/command, the controller's ActuatorCommand, ``with_command``)."""
    from geometry_msgs.msg import WrenchStamped
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from rehab_msgs.msg import ActuatorCommand, KneeAssistanceTerms, KneeGroundTruth, OscillatorState
    from rehab_session.analysis.cdr_layout import message_layout
    from rehab_session.core.msgdefs import build_definition
    out = []
    for topic, msg, field in (
            ('/joint_states', JointState(name=['knee'], position=[0.0], velocity=[0.0], effort=[0.0]), 'position[0]'),
            ('/knee/interaction_force', WrenchStamped(), 'wrench.force.x'),
            ('/sim/knee/ground_truth', KneeGroundTruth(movement_frequency_rad_s=3.77), 'human_torque_nm'),
            ('/oscillator/state', OscillatorState(joint_name='knee', frequency_rad_s=[3.77], amplitude_rad=[0.4]),
             'phase_rad'),
            ('/knee_assistance/terms', KneeAssistanceTerms(), 'assist_torque_nm'),
            *((('/knee/command', ActuatorCommand(name=['knee'], mode=[ActuatorCommand.MODE_TORQUE], value=[0.0]),
                'value[0]'),) if with_command else ())):
        msg.header.frame_id = 'knee'
        tname = type(msg).__module__.split('.')[0] + '/msg/' + type(msg).__name__
        defn, data = build_definition(tname), serialize_message(msg)
        off = next(lf.offset for lf in message_layout(tname, defn, data).leaves if lf.path == field)
        out.append((topic, tname, defn, data, off))
    return out


def synthesise_fast(bag_dir: Path, seconds: float, rate_hz: float = 1000.0) -> int:
    """Same five 1 kHz knee streams as :func:`synthesise` (no /diagnostics), chunks built in bulk (fast_bag)."""
    from rehab_session.bench.fast_bag import write_fast_bag
    return write_fast_bag(bag_dir, streams(), seconds, rate_hz, lambda t: np.sin(3.77 * t),
                          {'rehab_session': {'scenario_name': 'bench'}})


def main(argv: Optional[List[str]] = None) -> int:
    """Print the markdown benchmark section."""
    ap = argparse.ArgumentParser(prog='python -m rehab_session.bench.analysis')
    ap.add_argument('--hours', type=float, default=1.0, help='session length [h]')
    ap.add_argument('--keep', type=Path, help='keep the synthetic bag here')
    ap.add_argument('--no-docs', action='store_true', help='do not write docs/benchmarks.md')
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix='rehab_bench_'))
    bag = args.keep or tmp / 'bag'
    try:
        t0 = time.monotonic()
        n = synthesise_fast(bag, args.hours * 3600.0)
        t_syn = time.monotonic() - t0
        size = sum(f.stat().st_size for f in bag.glob('*.mcap'))
        from rehab_session.cli.analyze import main as analyze
        t0 = time.monotonic()
        code = analyze([str(bag), '--out', str(tmp / 'analysis'), '--quiet'])
        t_an = time.monotonic() - t0
        from rehab_scenarios.bench.report import machine_line, write_section
        body = '\n'.join([
            machine_line(), '',
            f'Synthetic knee session: {args.hours:g} h, five topics at 1 kHz, {n:,} messages, {size / 1e6:.0f} MB '
            f'on disk (zstd), synthesised in {t_syn:.0f} s (bench/fast_bag.py).', '',
            '| step | wall time [s] | goal |', '|---|---|---|',
            f'| analyze (summary.json + plots) | {t_an:.1f} | < 60 for 1 h |',
            f'| extrapolated to 1 h (linear in messages) | {t_an / args.hours:.0f} | < 60 |', '',
            f'exit code {code}; {n / t_an / 1e6:.2f} M messages/s. '
            f'`python -m rehab_session.bench.analysis --hours {args.hours:g}`'])
        print(body)
        if not args.no_docs:
            write_section('analysis', body)
        return code
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    sys.exit(main())
