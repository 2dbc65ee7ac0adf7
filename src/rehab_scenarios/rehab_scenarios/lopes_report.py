"""Analyses of the LOPES scenarios: bag folder -> metrics dict (+ plots)."""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Dict

import numpy as np

PELVIS = ('pelvis_forward', 'pelvis_sideways')
LEG_JOINTS = ('left_hip_abduction', 'left_hip_flexion', 'left_knee_flexion',
              'right_hip_abduction', 'right_hip_flexion', 'right_knee_flexion')
JOINTS = PELVIS + LEG_JOINTS
PROBE_JOINT = 'left_knee_flexion'


def _run_metrics(diagnostics: Dict, duration_s: float, wall_s: float) -> Dict:
    sim = diagnostics.get('/lopes_sim', {})
    out = {'deadline_misses': int(sim['deadline_misses']) if 'deadline_misses' in sim else None,
           'dropped_or_clamped': {k: int(v) for name, d in diagnostics.items() for k, v in d.items()
                                  if k.startswith(('dropped_', 'clamped_')) and v.isdigit()}}
    for key in ('latency_median_ms', 'latency_p99_ms'):     # state published -> command received
        if key in sim:
            out['command_' + key] = float(sim[key])
    if 'real_time_factor' in sim:
        out['real_time_factor'] = float(sim['real_time_factor'])
    else:
        out['real_time_factor'] = duration_s / wall_s if wall_s > 0 else None
    return out


def sea_bandwidth_report(bag: Path, plots: Path, wall_s: float) -> Dict:
    """Spec SEA-T7: FRF of the restrained joint from the applied multisine reference."""
    from rehab_scenarios.lopes_bag import common, read_lopes_series
    from rehab_scenarios.lopes_metrics import bandwidth_metrics
    from rehab_scenarios.lopes_scenarios import MULTISINE
    series, diagnostics = read_lopes_series(bag, (PROBE_JOINT,))
    t, ref, tau = common(series, 'torque_ref', 'spring_torque')
    freqs = [k / MULTISINE['period_s'] for k in range(int(MULTISINE['f_min_hz'] * MULTISINE['period_s']),
                                                      int(MULTISINE['f_max_hz'] * MULTISINE['period_s']) + 1)]
    from rehab_scenarios.lopes_plots import plot_bandwidth
    metrics = bandwidth_metrics(t, ref[:, 0], tau[:, 0], freqs, MULTISINE['period_s'], MULTISINE['settle_s'])
    metrics.update(_run_metrics(diagnostics, float(t[-1] - t[0]), wall_s), joint=PROBE_JOINT,
                   expected_linear_model={'bandwidth_hz': 14.6, 'phase_at_bandwidth_deg': -111.0},
                   thesis_hardware={'bandwidth_hz': 16.0, 'phase_at_bandwidth_deg': -112.0})
    plot_bandwidth(metrics, plots)
    return metrics


def lopes_zero_torque_report(bag: Path, plots: Path, wall_s: float) -> Dict:
    """Thesis §2.4.1 (E5): interaction torques in zero-torque mode, per joint.

    interaction_torque_* = SEA spring torque (what the thesis measures, N*m) of the leg joints;
    cuff_torque_* = the wearer's torque on the cuffs (/lopes/interaction_torques, N*m);
    pelvis_spring_force_* = the pelvis SEAs' spring force (N). The first 0.2 s (start-up) are skipped.
    """
    from rehab_scenarios.lopes_bag import read_lopes_series
    from rehab_scenarios.lopes_metrics import torque_metrics
    from rehab_scenarios.lopes_plots import plot_zero_torque
    series, diagnostics = read_lopes_series(bag, LEG_JOINTS)
    pelvis, _ = read_lopes_series(bag, PELVIS)
    t, tau = series['spring_torque']
    keep = t >= t[0] + 0.2
    metrics = torque_metrics(LEG_JOINTS, tau[keep])
    tp, force = pelvis['spring_torque']
    metrics.update(torque_metrics(PELVIS, force[tp >= tp[0] + 0.2], 'pelvis_spring_force', 'n'))
    tc, cuff = series.get('cuff_torque', (None, None))
    if tc is not None:
        metrics.update(torque_metrics(LEG_JOINTS, cuff[tc >= tc[0] + 0.2], 'cuff_torque'))
    metrics.update(_run_metrics(diagnostics, float(t[-1] - t[0]), wall_s), thesis_peak_nm=5.0)
    plot_zero_torque(t, tau, LEG_JOINTS, plots, tc, cuff)
    return metrics


def lopes_impedance_report(bag: Path, plots: Path, wall_s: float) -> Dict:
    """Spec SEA-T9: decay below / growth above the passivity bound after the reference step."""
    from rehab_scenarios.lopes_bag import common, read_lopes_series
    from rehab_scenarios.lopes_metrics import envelope_metrics
    from rehab_scenarios.lopes_plots import plot_impedance
    from rehab_scenarios.lopes_scenarios import BOUND_NM_RAD, STEP_TIME_S
    series, diagnostics = read_lopes_series(bag, (PROBE_JOINT,))
    t, q, qref, stiffness = common(series, 'angle', 'angle_ref', 'stiffness')
    metrics = envelope_metrics(t, q[:, 0] - qref[:, 0], t[0] + STEP_TIME_S)
    p = float(np.max(stiffness[:, 0]))
    metrics.update(_run_metrics(diagnostics, float(t[-1] - t[0]), wall_s), joint=PROBE_JOINT,
                   stiffness_nm_rad=p, stiffness_bound_nm_rad=BOUND_NM_RAD)
    plot_impedance(t - t[0], q[:, 0], qref[:, 0], PROBE_JOINT, p, BOUND_NM_RAD, plots)
    return metrics


LOPES_ANALYSES: Dict[str, Callable] = {'sea_bandwidth': sea_bandwidth_report,
                                       'lopes_zero_torque': lopes_zero_torque_report,
                                       'lopes_impedance': lopes_impedance_report}
