"""Analyses of the LOPES scenarios: bag folder -> metrics dict (+ plots)."""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Dict, Tuple

import numpy as np

PELVIS = ('pelvis_forward', 'pelvis_sideways')
LEG_JOINTS = ('left_hip_abduction', 'left_hip_flexion', 'left_knee_flexion',
              'right_hip_abduction', 'right_hip_flexion', 'right_knee_flexion')
JOINTS = PELVIS + LEG_JOINTS
PROBE_JOINT = 'left_knee_flexion'


def _run_metrics(bag: Path, diagnostics: Dict, duration_s: float, wall_s: float) -> Dict:
    """Metrics of every LOPES run: deadline misses, drops/clamps, latency, RTF, command rate (SEA-C3)."""
    from rehab_scenarios.lopes_bag import COMMAND, read_header_stamps
    from rehab_scenarios.lopes_metrics import command_rate_metrics
    sim = diagnostics.get('/lopes_sim', {})
    stamps = read_header_stamps(bag)
    out = {'deadline_misses': int(sim['deadline_misses']) if 'deadline_misses' in sim else None,
           'dropped_or_clamped': {k: int(v) for name, d in diagnostics.items() for k, v in d.items()
                                  if k.startswith(('dropped_', 'clamped_')) and v.isdigit()},
           **command_rate_metrics(stamps['/joint_states'], stamps[COMMAND], stamps[COMMAND + '#cdr'])}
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
    metrics.update(_run_metrics(bag, diagnostics, float(t[-1] - t[0]), wall_s), joint=PROBE_JOINT,
                   expected_linear_model={'bandwidth_hz': 14.6, 'phase_at_bandwidth_deg': -111.0},
                   thesis_hardware={'bandwidth_hz': 16.0, 'phase_at_bandwidth_deg': -112.0})
    if metrics['bandwidth_hz'] is not None:     # vs the ideal linear model (sea_bandwidth_nonideal)
        metrics['bandwidth_drop_hz'] = 14.6 - metrics['bandwidth_hz']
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
    metrics.update(_run_metrics(bag, diagnostics, float(t[-1] - t[0]), wall_s), thesis_peak_nm=5.0)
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
    metrics.update(_run_metrics(bag, diagnostics, float(t[-1] - t[0]), wall_s), joint=PROBE_JOINT,
                   stiffness_nm_rad=p, stiffness_bound_nm_rad=BOUND_NM_RAD)
    plot_impedance(t - t[0], q[:, 0], qref[:, 0], PROBE_JOINT, p, BOUND_NM_RAD, plots)
    return metrics


def _vmc_samples(bag: Path, leg: str):
    """(t_s, [ankle z, normal z, F_z, step-height bound, gait phase], J (N, 2, 2), leg length, diagnostics).

    F = J^-T tau_ref from the torque reference the controller applied to hip and knee flexion (the
    vmc node publishes torques only); NaN where cond(J) > 100 (leg nearly straight: F_z unobservable).
    """
    from rehab_description.lopes_model import LOPES_JOINT_NAMES, LopesModel
    from rehab_scenarios.lopes_bag import common, read_lopes_series
    model = LopesModel()
    full, _ = read_lopes_series(bag, LOPES_JOINT_NAMES)
    side, _ = read_lopes_series(bag, tuple(f'{leg}_{j}' for j in ('hip_abduction', 'hip_flexion', 'knee_flexion')))
    phase, diagnostics = read_lopes_series(bag, ('gait_phase',))
    t, q, desired, tau, ph = common({'q': full['angle'], 'desired': side['desired_angle'], 'tau': side['torque_ref'],
                                     'phase': phase['desired_angle']}, 'q', 'desired', 'tau', 'phase')
    out = np.full((len(t), 5), np.nan)
    jacobians = np.zeros((len(t), 2, 2))
    out[:, 4] = ph[:, 0]
    for k in range(len(t)):
        out[k, 0] = model.ankle_sagittal(q[k], leg)[1]
        qd = model.leg_configuration(desired[k, 1], desired[k, 2], leg, desired[k, 0])
        out[k, 1] = model.ankle_sagittal(qd, leg)[1]
        jac = jacobians[k] = model.sagittal_jacobian(q[k], leg)
        if np.linalg.cond(jac) < 100.0:
            out[k, 2] = np.linalg.solve(jac.T, tau[k, 1:3])[1]
        out[k, 3] = model.cartesian_bounds(q[k], leg, 155.0).step_height_stiffness_bound_n_m
    leg_length = -float(model.ankle_sagittal(model.neutral(), leg)[1])
    return t, out, jacobians, leg_length, diagnostics


def lopes_vmc_report(bag: Path, plots: Path, wall_s: float) -> Dict:
    """Thesis §2.3.3 / App. B: step height of the VMC leg vs its normal pattern, force, the bound.

    vmc_bound_* are the values the vmc node last reported on /diagnostics (App. B bound at the
    posture, utilisation rho <= 1 inside it); step_height_bound_min_n_m is the smallest posture
    bound along the recorded run (eq. (B.1) with 155 Nm/rad joints) and vmc_bound_utilization_max
    the largest rho of the applied springs along it (stride analysis window).
    """
    from rehab_scenarios.lopes_metrics import step_height_metrics
    from rehab_scenarios.lopes_plots import plot_vmc
    from rehab_scenarios.lopes_scenarios import VMC_ANALYSIS_START_S, VMC_LEG
    t, s, jacobians, leg_length, diagnostics = _vmc_samples(bag, VMC_LEG)
    vmc = diagnostics.get('/vmc', {})
    from rehab_control.core.vmc import VirtualModelController, VmcConfig
    from rehab_description.lopes_model import LopesModel
    text = vmc.get(f'{VMC_LEG}.stiffness_applied_n_m')
    applied = [float(x) for x in text.split(',')] if text else [None, None]
    start = t[0] + VMC_ANALYSIS_START_S
    metrics = step_height_metrics(t, s[:, 0], s[:, 1], s[:, 4], start, leg_length)
    keep = t >= start
    fz = s[keep, 2]
    core = VirtualModelController(VmcConfig(step_length_stiffness_n_m=applied[0] or 0.0,
                                            step_height_stiffness_n_m=applied[-1] or 0.0), LopesModel(), VMC_LEG)
    metrics.update(_run_metrics(bag, diagnostics, float(t[-1] - t[0]), wall_s), leg=VMC_LEG,
                   vmc_force_z_peak_n=float(np.nanmax(np.abs(fz))) if np.any(np.isfinite(fz)) else None,
                   vmc_stiffness_applied_n_m={'step_length': applied[0], 'step_height': applied[-1]},
                   step_height_bound_min_n_m=float(np.min(s[keep, 3])),
                   vmc_bound_utilization_max=max(core.utilization(j) for j in jacobians[keep]),
                   vmc_bound_utilization=float(vmc[f'{VMC_LEG}.bound_utilization'])
                   if f'{VMC_LEG}.bound_utilization' in vmc else None,
                   vmc_bound_exceeded=vmc.get(f'{VMC_LEG}.bound_exceeded'),
                   vmc_step_height_bound_n_m=float(vmc[f'{VMC_LEG}.step_height_bound_n_m'])
                   if f'{VMC_LEG}.step_height_bound_n_m' in vmc else None)
    plot_vmc(t - t[0], s[:, 0], s[:, 1], s[:, 2], VMC_LEG, applied[-1] or 0.0, plots)
    return metrics


#: metrics every LOPES analysis returns, printed after its own headline keys
RUN_HEADLINE = ('command_rate_hz', 'commands_missing', 'deadline_misses', 'real_time_factor',
                'command_latency_median_ms', 'command_latency_p99_ms')
#: analysis -> the metrics `scripts/scenario` prints after a run (report.write_report)
LOPES_HEADLINES: Dict[str, Tuple[str, ...]] = {
    'sea_bandwidth': ('bandwidth_hz', 'phase_at_bandwidth_deg', 'bandwidth_drop_hz') + RUN_HEADLINE,
    'lopes_zero_torque': tuple(f'interaction_torque_peak_nm.{j}' for j in LEG_JOINTS) + RUN_HEADLINE,
    'lopes_impedance': ('stiffness_nm_rad', 'stiffness_bound_nm_rad', 'oscillation_envelope_ratio',
                        'oscillation_growth_rate_1_s', 'oscillation_grows') + RUN_HEADLINE,
    'lopes_vmc': ('step_height_m', 'normal_step_height_m', 'step_height_error_m', 'strides_analysed',
                  'vmc_force_z_peak_n', 'vmc_bound_utilization_max') + RUN_HEADLINE}
LOPES_ANALYSES: Dict[str, Callable] = {'sea_bandwidth': sea_bandwidth_report,
                                       'lopes_zero_torque': lopes_zero_torque_report,
                                       'lopes_impedance': lopes_impedance_report,
                                       'lopes_vmc': lopes_vmc_report}
