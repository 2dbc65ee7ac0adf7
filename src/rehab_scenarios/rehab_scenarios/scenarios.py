"""The scenarios `scripts/scenario NAME` can run: which nodes, with which parameters.

Pure data: the runner turns a Scenario into processes. Node and parameter names here are the
public contract of docs/interfaces.md (e.g. `--set knee_sim:human.frequency_hz=0.8`).
"""
from __future__ import annotations

from typing import Dict

from rehab_scenarios.lopes_scenarios import LOPES_SCENARIOS
from rehab_scenarios.scenario_types import NodeLaunch, Scenario

KNEE_ASSIST = Scenario(
    name='knee_assist',
    description='Knee orthosis in assist mode (K = 0.5) while the wearer swings the shank ±25° at 0.6 Hz.',
    duration_s=40.0,
    simulator='knee_sim',
    nodes=(
        NodeLaunch('rehab_sim', 'knee_sim', 'knee_sim', {
            'lockstep': True,
            'human.frequency_hz': 0.6,
            'human.amplitude_rad': 0.44,
        }),
        NodeLaunch('rehab_estimation', 'adaptive_oscillator', 'adaptive_oscillator', {
            'joint_name': 'knee',
            'initial_frequency_rad_s': 2.5,
        }),
        NodeLaunch('rehab_control', 'knee_assistance', 'knee_assistance', {
            'mode': 'assist',
            'assist_gain': 0.5,
        }),
    ),
    analysis='knee_assist',
)

SCENARIOS: Dict[str, Scenario] = {s.name: s for s in (KNEE_ASSIST,) + LOPES_SCENARIOS}
