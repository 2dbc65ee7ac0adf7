"""LOPES scenarios (issue 4): sea_bandwidth, lopes_zero_torque, lopes_impedance."""
from __future__ import annotations

from typing import Tuple

from rehab_scenarios.scenario_types import Scenario

LOPES_SCENARIOS: Tuple[Scenario, ...] = ()
