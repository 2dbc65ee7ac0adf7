"""Analyses of the LOPES scenarios: bag folder -> metrics dict (+ plots)."""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Dict

JOINTS = ('pelvis_forward', 'pelvis_sideways', 'left_hip_abduction', 'left_hip_flexion', 'left_knee_flexion',
          'right_hip_abduction', 'right_hip_flexion', 'right_knee_flexion')
PROBE_JOINT = 'left_knee_flexion'


def _run_metrics(diagnostics: Dict, duration_s: float, wall_s: float) -> Dict:
    sim = diagnostics.get('/lopes_sim', {})
    out = {'deadline_misses': int(sim['deadline_misses']) if 'deadline_misses' in sim else None,
           'dropped_or_clamped': {k: int(v) for name, d in diagnostics.items() for k, v in d.items()
                                  if k.startswith(('dropped_', 'clamped_')) and v.isdigit()}}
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
    metrics = bandwidth_metrics(t, ref[:, 0], tau[:, 0], freqs, MULTISINE['period_s'], MULTISINE['settle_s'])
    metrics.update(_run_metrics(diagnostics, float(t[-1] - t[0]), wall_s), joint=PROBE_JOINT,
                   expected_linear_model={'bandwidth_hz': 14.6, 'phase_at_bandwidth_deg': -111.0},
                   thesis_hardware={'bandwidth_hz': 16.0, 'phase_at_bandwidth_deg': -112.0})
    return metrics


def lopes_zero_torque_report(bag: Path, plots: Path, wall_s: float) -> Dict:
    """Thesis §2.4.1 (E5): interaction (spring) torques in zero-torque mode, per joint."""
    from rehab_scenarios.lopes_bag import read_lopes_series
    from rehab_scenarios.lopes_metrics import torque_metrics
    series, diagnostics = read_lopes_series(bag, JOINTS)
    t, tau = series['spring_torque']
    metrics = torque_metrics(JOINTS, tau[t >= t[0] + 0.2])      # skip the first 0.2 s (start-up)
    metrics.update(_run_metrics(diagnostics, float(t[-1] - t[0]), wall_s), thesis_peak_nm=5.0)
    return metrics


def lopes_impedance_report(bag: Path, plots: Path, wall_s: float) -> Dict:
    """Spec SEA-T9: decay below / growth above the passivity bound after the reference step."""
    from rehab_scenarios.lopes_bag import common, read_lopes_series
    from rehab_scenarios.lopes_metrics import envelope_metrics
    from rehab_scenarios.lopes_scenarios import STEP_TIME_S
    series, diagnostics = read_lopes_series(bag, (PROBE_JOINT,))
    t, q, qref = common(series, 'angle', 'angle_ref')
    metrics = envelope_metrics(t, q[:, 0] - qref[:, 0], t[0] + STEP_TIME_S)
    metrics.update(_run_metrics(diagnostics, float(t[-1] - t[0]), wall_s), joint=PROBE_JOINT,
                   stiffness_bound_nm_rad=193.75)
    return metrics


LOPES_ANALYSES: Dict[str, Callable] = {'sea_bandwidth': sea_bandwidth_report,
                                       'lopes_zero_torque': lopes_zero_torque_report,
                                       'lopes_impedance': lopes_impedance_report}
