"""LOPES scenarios (issue 4): sea_bandwidth, lopes_zero_torque, lopes_impedance(_above).

Durations are short because the full graph runs at a real-time factor of ~0.25 here:
sea_bandwidth uses a 1 s multisine (1..30 Hz lines at 1 Hz spacing, 0.3 Nm each) and fits
2 whole periods after 1 s of settling (the fit is leakage-free on whole periods, so 2 periods
suffice for a noise-free simulation; the pure-core test gives the same 14.8 Hz / -116 deg).
lopes_impedance: integrators off in the controller (the thesis's (2.22) bound 193.75 Nm/rad,
spec SEA-T4); the drive keeps its I_i = P_i/3, under which the strict analysis is non-passive
below ~6 rad/s for any P > 1.65 Nm/rad (spec §2.7), so both variants need the logged override.
"""
from __future__ import annotations

from typing import Tuple

from rehab_scenarios.scenario_types import NodeLaunch, Scenario

MULTISINE = {'amplitude_nm': 0.3, 'f_min_hz': 1.0, 'f_max_hz': 30.0, 'period_s': 1.0, 'settle_s': 1.0}
STEP_TIME_S = 0.5
BOUND_NM_RAD = 193.75
NO_OUTER_INTEGRATOR = {'gains.i_o': 0.0}
CONTROLLER = NodeLaunch('rehab_control', 'sea_torque_controller', 'sea_torque_controller', {})


def _impedance(name: str, stiffness: float, text: str) -> Scenario:
    return Scenario(
        name=name, duration_s=3.0, simulator='lopes_sim', analysis='lopes_impedance',
        description=f'Knee/hip impedance P = {stiffness:g} Nm/rad ({text} the 193.75 Nm/rad bound) against '
                    'the exoskeleton legs alone (wearer off, v = 0): reference step of 0.05 rad.',
        nodes=(NodeLaunch('rehab_sim', 'lopes_sim', 'lopes_sim', {'wearer.enabled': False,
                                                                    'sea.viscous_friction_nms_rad': 0.0}),
               NodeLaunch('rehab_control', 'sea_torque_controller', 'sea_torque_controller', {
                   **NO_OUTER_INTEGRATOR, 'max_stiffness_nm_rad': max(155.0, stiffness)}),
               NodeLaunch('rehab_control', 'joint_impedance', 'joint_impedance', {
                   **NO_OUTER_INTEGRATOR, 'mode': 'impedance', 'stiffness_nm_rad': stiffness,
                   'allow_non_passive': True, 'trajectory.kind': 'step', 'trajectory.amplitude_rad': 0.05,
                   'trajectory.step_time_s': STEP_TIME_S})))


SEA_BANDWIDTH = Scenario(
    name='sea_bandwidth', duration_s=3.0, simulator='lopes_sim', analysis='sea_bandwidth',
    description='Joints restrained, thesis gains, v = 4 Nm/(rad/s): multisine torque reference, '
                'FRF tau_L/tau_L,ref of left_knee_flexion (spec SEA-T7: ~14.6 Hz, ~-111 deg).',
    nodes=(NodeLaunch('rehab_sim', 'lopes_sim', 'lopes_sim', {'restrained': True,
                                                                'sea.viscous_friction_nms_rad': 4.0}),
           CONTROLLER,
           NodeLaunch('rehab_control', 'joint_impedance', 'joint_impedance', {
               'mode': 'torque_multisine', **{f'multisine.{k}': v for k, v in MULTISINE.items()
                                              if k != 'settle_s'}})))
LOPES_ZERO_TORQUE = Scenario(
    name='lopes_zero_torque', duration_s=4.0, simulator='lopes_sim', analysis='lopes_zero_torque',
    description='The simulated wearer walks with every SEA in zero-torque mode (thesis §2.4.1: peaks ~5 Nm).',
    nodes=(NodeLaunch('rehab_sim', 'lopes_sim', 'lopes_sim', {}), CONTROLLER,
           NodeLaunch('rehab_control', 'joint_impedance', 'joint_impedance', {'mode': 'zero_torque'})))
LOPES_IMPEDANCE = _impedance('lopes_impedance', 0.8 * BOUND_NM_RAD, 'below')
LOPES_IMPEDANCE_ABOVE = _impedance('lopes_impedance_above', 1.1 * BOUND_NM_RAD, 'above')

LOPES_SCENARIOS: Tuple[Scenario, ...] = (SEA_BANDWIDTH, LOPES_ZERO_TORQUE, LOPES_IMPEDANCE, LOPES_IMPEDANCE_ABOVE)
