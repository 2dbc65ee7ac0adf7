"""The scenarios `scripts/scenario NAME` can run: which nodes, with which parameters.

Pure data: the runner turns a Scenario into processes. Node and parameter names here are the
public contract of docs/interfaces.md (e.g. `--set knee_sim:human.frequency_hz=0.8`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Tuple


@dataclass(frozen=True)
class NodeLaunch:
    """One node of a scenario, started as `ros2 run <package> <executable>`."""

    package: str
    executable: str
    name: str
    parameters: Dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Scenario:
    """A graph to run for `duration_s` of simulated time, then analyse."""

    name: str
    description: str
    duration_s: float
    simulator: str                      # node name that owns /clock and the ~/start service
    nodes: Tuple[NodeLaunch, ...]
    analysis: str                       # key into rehab_scenarios.metrics.ANALYSES


KNEE_ASSIST = Scenario(
    name='knee_assist',
    description='Knee orthosis in assist mode (K = 0.5) while the wearer swings the shank ±25° at 0.6 Hz.',
    duration_s=60.0,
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

SCENARIOS: Dict[str, Scenario] = {s.name: s for s in (KNEE_ASSIST,)}
