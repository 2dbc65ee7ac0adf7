"""LOPES scenarios (issue 4): sea_bandwidth(_nonideal), lopes_zero_torque, lopes_impedance(_above).

Durations are short because the full graph runs at a real-time factor of ~0.25 here:
sea_bandwidth uses a 1 s multisine (1..30 Hz lines at 1 Hz spacing, 0.3 Nm each) and fits
2 whole periods after 1 s of settling (the fit is leakage-free on whole periods, so 2 periods
suffice for a noise-free simulation; the pure-core test gives the same 14.8 Hz / -116 deg).
sea_bandwidth_nonideal: the same with the SEA-P4 transmission of the leg SEAs switched on
(NONIDEAL_TRANSMISSION, values NOT from the source; pure core: ~8.4 Hz instead of 14.8 Hz).

lopes_impedance(_above) (spec SEA-T9): integrators off in the outer loop AND in the drive
(IMPEDANCE_GAINS: the same I_i = 0 is given to lopes_sim, sea_torque_controller and
joint_impedance), so the bound is the (2.22) one the analysis computes for exactly this set,
BOUND_NM_RAD = 193.75 Nm/rad (spec SEA-T4). "below" (0.8 x bound = 155 Nm/rad) passes the
passivity check by itself; "above" (1.1 x bound) needs the logged allow_non_passive override.
Why not the thesis defaults (I = P/3, §2.4.1): their strict bound (2.21) is 0.829 Nm/rad
(spec SEA-T5), but it is not observable as growth against a pure mass. Just above it the
violation lies below 0.09 rad/s at ~1e-4 |Z| (P = 0.9), and the mass-coupled loop
Z(s) + J_e s stays stable up to P ~ 191 / 181 Nm/rad for J_e = 0.13 / 0.5 kg m^2: the
instability a few seconds can show is that of the (2.22) bound. See docs/interfaces.md.
"""
from __future__ import annotations

from typing import Tuple

from rehab_control.core.sea_gain_check import check_gains
from rehab_control.core.sea_linear import CascadeGains
from rehab_scenarios.scenario_types import NodeLaunch, Scenario

MULTISINE = {'amplitude_nm': 0.3, 'f_min_hz': 1.0, 'f_max_hz': 30.0, 'period_s': 1.0, 'settle_s': 1.0}
STEP_TIME_S = 0.5
#: drive and outer gains of the impedance scenarios (thesis §2.4.1 P_o, P_i; integrators off)
IMPEDANCE_GAINS = CascadeGains(p_i=5.0, i_i=0.0, p_o=0.8, i_o=0.0)
#: the analysis's passive-stiffness bound for exactly IMPEDANCE_GAINS, K in {155, 252.7}, v = 0
BOUND_NM_RAD = check_gains(IMPEDANCE_GAINS, (155.0, 252.7), 0.13, 0.0, 1.0).stiffness_bound_nm_rad  # P = 1: probe
LOOP = {'gains.p_o': IMPEDANCE_GAINS.p_o, 'gains.i_o': IMPEDANCE_GAINS.i_o,
        'drive.p_i': IMPEDANCE_GAINS.p_i, 'drive.i_i': IMPEDANCE_GAINS.i_i}
DRIVE = {'sea.drive_p_gain_nms_rad': IMPEDANCE_GAINS.p_i, 'sea.drive_i_gain_nm_rad': IMPEDANCE_GAINS.i_i}
#: SEA-P4 transmission of sea_bandwidth_nonideal (NOT from the source; see lopes_sim_config)
NONIDEAL_TRANSMISSION = {'sea.coulomb_friction_nm': 0.5, 'sea.static_friction_nm': 0.8, 'sea.backlash_rad': 0.002,
                         'sea.cable_stiffness_nm_rad': 310.0, 'sea.spring_preload_torque_nm': 20.0}
#: every LOPES scenario has a node answering each state with a reference (joint_impedance or vmc),
#: so the controller pairs them by exact stamp: a lockstep session then repeats bit for bit
EXACT_REFERENCE = {'reference_sync': 'exact'}
CONTROLLER = NodeLaunch('rehab_control', 'sea_torque_controller', 'sea_torque_controller', EXACT_REFERENCE)


def _impedance(name: str, stiffness: float, text: str) -> Scenario:
    override = {'allow_non_passive': True} if stiffness > BOUND_NM_RAD else {}
    return Scenario(
        name=name, duration_s=3.0, simulator='lopes_sim', analysis='lopes_impedance',
        description=f'Knee/hip impedance P = {stiffness:g} Nm/rad ({text} the {BOUND_NM_RAD:.5g} Nm/rad bound of '
                    'P_o = 0.8, P_i = 5, integrators off in loop and drive) against the exoskeleton legs alone '
                    '(wearer off, v = 0): reference step of 0.05 rad'
                    + (' (logged allow_non_passive override).' if override else '.'),
        nodes=(NodeLaunch('rehab_sim', 'lopes_sim', 'lopes_sim', {'wearer.enabled': False,
                                                                    'sea.viscous_friction_nms_rad': 0.0, **DRIVE}),
               NodeLaunch('rehab_control', 'sea_torque_controller', 'sea_torque_controller', {
                   **LOOP, **EXACT_REFERENCE, 'max_stiffness_nm_rad': max(155.0, stiffness)}),
               NodeLaunch('rehab_control', 'joint_impedance', 'joint_impedance', {
                   **LOOP, 'mode': 'impedance', 'stiffness_nm_rad': stiffness, **override,
                   'trajectory.kind': 'step', 'trajectory.amplitude_rad': 0.05,
                   'trajectory.step_time_s': STEP_TIME_S})))


def _bandwidth(name: str, transmission: dict, text: str) -> Scenario:
    return Scenario(
        name=name, duration_s=3.0, simulator='lopes_sim', analysis='sea_bandwidth',
        description='Joints restrained, thesis gains (drive P_i = 5, I_i = P_i/3), v = 4 Nm/(rad/s)' + text
                    + ': multisine torque reference, FRF tau_L/tau_L,ref of left_knee_flexion '
                    '(spec SEA-T7, linear model: ~14.6 Hz, ~-111 deg).',
        nodes=(NodeLaunch('rehab_sim', 'lopes_sim', 'lopes_sim', {'restrained': True,
                                                                    'sea.viscous_friction_nms_rad': 4.0,
                                                                    **transmission}),
               CONTROLLER,
               NodeLaunch('rehab_control', 'joint_impedance', 'joint_impedance', {
                   'mode': 'torque_multisine', **{f'multisine.{k}': v for k, v in MULTISINE.items()
                                                  if k != 'settle_s'}})))


SEA_BANDWIDTH = _bandwidth('sea_bandwidth', {}, '')
SEA_BANDWIDTH_NONIDEAL = _bandwidth(
    'sea_bandwidth_nonideal', NONIDEAL_TRANSMISSION,
    ', non-ideal transmission ON (SEA-P4, NOT from the source: Coulomb 0.5 Nm, breakaway 0.8 Nm, '
    'backlash 0.002 rad, Bowden cable 310 Nm/rad, preload 20 Nm); metric bandwidth_drop_hz')
LOPES_ZERO_TORQUE = Scenario(
    name='lopes_zero_torque', duration_s=4.0, simulator='lopes_sim', analysis='lopes_zero_torque',
    description='The simulated wearer walks with every SEA in zero-torque mode (thesis §2.4.1: peaks ~5 Nm).',
    nodes=(NodeLaunch('rehab_sim', 'lopes_sim', 'lopes_sim', {}), CONTROLLER,
           NodeLaunch('rehab_control', 'joint_impedance', 'joint_impedance', {'mode': 'zero_torque'})))
LOPES_IMPEDANCE = _impedance('lopes_impedance', 0.8 * BOUND_NM_RAD, 'below')
LOPES_IMPEDANCE_ABOVE = _impedance('lopes_impedance_above', 1.1 * BOUND_NM_RAD, 'above')

#: lopes_vmc (issue 4, thesis §2.3.3, App. B): the left leg paralysed (weakness 1: no voluntary torque),
#: vmc on that leg only, a step-height (vertical) spring and no step-length spring. Choices, from
#: pure-core runs (lopes_sim core + outer PI + vmc core, seeds 1 and 2, 6 s):
#: - 600 N/m stays inside the App. B bound of every posture met: rho = K_z / (vertical bound) <= 0.66
#:   (the smallest vertical bound along the run is ~1000 N/m; along the normal pattern 1136 N/m).
#: - reference z = -0.67 m: the normal pattern's highest ankle point (-0.70 m, 0.10 m above full
#:   extension at 3 km/h) raised by 0.03 m, because an uncompensated spring holding the paralysed
#:   leg settles below its reference. Step height per stride: -0.70 m gives 0.03-0.06 m, -0.68 m
#:   0.085 m, -0.67 m 0.105 m, -0.65 m 0.12 m (unassisted 0.04 m, normal 0.10 m).
#: - 4 s by default (one complete stride after the 1 s start-up; the test runs 4.5 s for two).
#: - A fixed-point spring also lifts the ankle in stance (no phase-dependent reference in vmc, and
#:   no treadmill contact in lopes_sim); a vertical force does nothing on a straight leg (J is
#:   singular there), so it lifts only once the knee flexes.
VMC_LEG = 'left'
VMC_WEAKNESS = 1.0
VMC_STEP_HEIGHT_STIFFNESS_N_M = 600.0
VMC_REFERENCE_Z_M = -0.67
VMC_ANALYSIS_START_S = 1.0
LOPES_VMC = Scenario(
    name='lopes_vmc', duration_s=4.0, simulator='lopes_sim', analysis='lopes_vmc',
    description=f'The wearer walks with the {VMC_LEG} leg paralysed (weakness {VMC_WEAKNESS:g}, the CLME use case, '
                f'thesis ch. 5); vmc pulls that ankle up with a step-height spring of '
                f'{VMC_STEP_HEIGHT_STIFFNESS_N_M:g} N/m (no step-length spring) towards z = {VMC_REFERENCE_Z_M:g} m '
                'relative to the hip (thesis §2.3.3, App. B); the other joints are in zero torque. Metric: '
                'step height per stride vs the normal pattern (0.10 m at 3 km/h); '
                '--set vmc:step_height_stiffness_n_m=0.0 gives the unassisted baseline.',
    nodes=(NodeLaunch('rehab_sim', 'lopes_sim', 'lopes_sim', {f'wearer.weakness_{VMC_LEG}': VMC_WEAKNESS}),
           CONTROLLER,
           NodeLaunch('rehab_control', 'vmc', 'vmc', {
               'legs': [VMC_LEG], 'step_length_stiffness_n_m': 0.0,
               'step_height_stiffness_n_m': VMC_STEP_HEIGHT_STIFFNESS_N_M, 'reference.x_m': 0.0,
               'reference.z_m': VMC_REFERENCE_Z_M})))

LOPES_SCENARIOS: Tuple[Scenario, ...] = (SEA_BANDWIDTH, SEA_BANDWIDTH_NONIDEAL, LOPES_ZERO_TORQUE, LOPES_IMPEDANCE,
                                         LOPES_IMPEDANCE_ABOVE, LOPES_VMC)
