"""Read the knee_assist time series and the simulator's final diagnostics out of a bag."""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Dict, List

import numpy as np

from rehab_scenarios.knee_metrics import KneeSeries
from rehab_session.core.bag_reader import BagReader

TOPICS = ('/joint_states', '/knee/interaction_force', '/sim/knee/ground_truth',
          '/oscillator/state', '/knee_assistance/terms', '/diagnostics')


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def read_knee_series(bag_dir: Path, joint: str = 'knee') -> tuple:
    """(KneeSeries, {diagnostic status name: {key: value}} of the last status of each node)."""
    cols: Dict[str, List[float]] = defaultdict(list)
    diagnostics: Dict[str, Dict[str, str]] = {}
    for item in BagReader(Path(bag_dir)).messages(TOPICS):
        m = item.message
        if item.topic == '/joint_states':
            if joint in m.name:
                i = list(m.name).index(joint)
                cols['t_state'].append(_stamp(m))
                cols['angle'].append(m.position[i])
        elif item.topic == '/knee/interaction_force':
            cols['t_force'].append(_stamp(m))
            cols['force'].append(m.wrench.force.x)
        elif item.topic == '/sim/knee/ground_truth':
            cols['t_truth'].append(_stamp(m))
            cols['human'].append(m.human_torque_nm)
            cols['omega_true'].append(m.movement_frequency_rad_s)
        elif item.topic == '/oscillator/state':
            cols['t_osc'].append(_stamp(m))
            cols['omega'].append(m.frequency_rad_s[0] if len(m.frequency_rad_s) else float('nan'))
            cols['theta_hat'].append(m.estimated_angle_rad)
        elif item.topic == '/knee_assistance/terms':
            cols['t_terms'].append(_stamp(m))
            cols['assist'].append(m.assist_torque_nm)
            cols['total'].append(m.total_torque_nm)
        elif item.topic == '/diagnostics':
            for status in m.status:
                diagnostics[status.name] = {kv.key: kv.value for kv in status.values}
    a = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    e = np.zeros(0)
    t_state, angle = dedup_stamps(a.get('t_state', e), a.get('angle', e))
    t_force, force = dedup_stamps(a.get('t_force', e), a.get('force', e))
    t_truth, human, omega_true = dedup_stamps(a.get('t_truth', e), a.get('human', e), a.get('omega_true', e))
    t_osc, omega, theta_hat = dedup_stamps(a.get('t_osc', e), a.get('omega', e), a.get('theta_hat', e))
    t_terms, assist, total = dedup_stamps(a.get('t_terms', e), a.get('assist', e), a.get('total', e))
    force_at_state = np.interp(t_state, t_force, force) if len(t_force) else np.zeros_like(t_state)
    series = KneeSeries(
        t_state=t_state, angle_rad=angle, force_n=force_at_state,
        t_truth=t_truth, human_torque_nm=human, true_frequency_rad_s=omega_true,
        t_osc=t_osc, frequency_rad_s=omega, estimated_angle_rad=theta_hat,
        t_terms=t_terms, assist_torque_nm=assist, total_torque_nm=total)
    return series, diagnostics


def dedup_stamps(t: np.ndarray, *values: np.ndarray) -> tuple:
    """(t, *values) in stamp order with repeated stamps dropped (first kept).

    The simulator re-sends its first state until a controller answers, and the recorder may
    receive a first sample late (logged after later ones), so bag order is not stamp order.
    """
    if not len(t):
        return (t,) + values
    order = np.argsort(t, kind='stable')
    t = t[order]
    keep = np.concatenate(([True], np.diff(t) > 0))
    return (t[keep],) + tuple(v[order][keep] for v in values)
