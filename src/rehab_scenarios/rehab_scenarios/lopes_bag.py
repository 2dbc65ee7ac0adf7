"""Read the LOPES scenario series out of a bag: joint states, SEA state, applied references, stamps."""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np

from rehab_session.core.bag_reader import BagReader

APPLIED = '/sea_torque_controller/applied_reference'
CUFF = '/lopes/interaction_torques'
TRUTH = '/sim/lopes/ground_truth'   # wearer's desired leg angles (evaluation only)
COMMAND = '/lopes/command'          # header.stamp = the state stamp it answers (lockstep key)
TOPICS = ('/joint_states', '/lopes/sea_state', APPLIED, CUFF, TRUTH, '/diagnostics')


def _stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def read_lopes_series(bag_dir: Path, joints: Sequence[str]) -> Tuple[Dict[str, Tuple[np.ndarray, np.ndarray]],
                                                                     Dict[str, Dict[str, str]]]:
    """{series: (t_s, values[N, len(joints)])} for 'angle', 'spring_torque', 'torque_ref', 'angle_ref',
    'stiffness' (applied P), 'cuff_torque' and 'desired_angle' (the wearer's normal pattern; leg
    joints only), deduplicated by stamp, and
    {diagnostic status name: last key/values}."""
    rows: Dict[str, Dict[int, List[float]]] = defaultdict(dict)
    diagnostics: Dict[str, Dict[str, str]] = {}
    fields = {'/joint_states': (('angle', 'position'),), '/lopes/sea_state': (('spring_torque', 'spring_torque_nm'),),
              APPLIED: (('torque_ref', 'torque_nm'), ('angle_ref', 'angle_ref_rad'), ('stiffness', 'stiffness_nm_rad')),
              CUFF: (('cuff_torque', 'effort'),), TRUTH: (('desired_angle', 'position'),)}
    for item in BagReader(Path(bag_dir)).messages(TOPICS):
        m = item.message
        if item.topic == '/diagnostics':
            for status in m.status:
                diagnostics[status.name] = {kv.key: kv.value for kv in status.values}
            continue
        names = list(m.name)
        if not all(j in names for j in joints):
            continue
        idx = [names.index(j) for j in joints]
        for series, attr in fields[item.topic]:
            values = getattr(m, attr)
            rows[series].setdefault(_stamp_ns(m), [float(values[i]) for i in idx])
    out = {}
    for series, by_stamp in rows.items():
        stamps = np.array(sorted(by_stamp), dtype=np.int64)
        out[series] = (stamps * 1e-9, np.array([by_stamp[s] for s in stamps]).reshape(len(stamps), len(joints)))
    return out, diagnostics


def common(series: Dict[str, Tuple[np.ndarray, np.ndarray]], *names: str) -> Tuple[np.ndarray, ...]:
    """The samples of several series at the stamps they share: (t_s, values_1, values_2, ...)."""
    stamps = None
    for name in names:
        if name not in series:
            raise ValueError(f'no {name} samples in the bag')
        s = np.round(series[name][0] * 1e9).astype(np.int64)
        stamps = s if stamps is None else np.intersect1d(stamps, s)
    out = [stamps * 1e-9]
    for name in names:
        s = np.round(series[name][0] * 1e9).astype(np.int64)
        out.append(series[name][1][np.searchsorted(s, stamps)])
    return tuple(out)


def read_header_stamps(bag_dir: Path, topics: Sequence[str] = ('/joint_states', COMMAND)) -> Dict[str, np.ndarray]:
    """{topic: header stamps of every recorded message, ns, in log order (repeats kept)} for topics;
    also {topic + '#cdr': [raw CDR of each message, same order]}."""
    stamps: Dict[str, List[int]] = {t: [] for t in topics}
    payloads: Dict[str, List[bytes]] = {t + '#cdr': [] for t in topics}
    for item in BagReader(Path(bag_dir)).messages(tuple(topics)):
        stamps[item.topic].append(_stamp_ns(item.message))
        payloads[item.topic + '#cdr'].append(bytes(item.data))
    return {**{t: np.array(v, dtype=np.int64) for t, v in stamps.items()}, **payloads}
