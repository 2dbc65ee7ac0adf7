"""What a scenario is: nodes to start as `ros2 run` would, a duration, an analysis."""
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
