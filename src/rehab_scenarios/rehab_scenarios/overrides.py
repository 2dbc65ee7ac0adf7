"""`--set NODE:PARAM=VALUE` parsing and checking against the node's parameter table."""
from __future__ import annotations

import importlib
from typing import Any, Dict, List, Sequence

from rehab_scenarios.scenario_types import Scenario

Overrides = Dict[str, Dict[str, Any]]


class OverrideError(ValueError):
    """A --set that names an unknown node or parameter, or a value the parameter refuses."""


def parse_value(text: str) -> Any:
    """'true' → True, '3' → 3, '0.5' → 0.5, anything else stays a string."""
    lowered = text.strip().lower()
    if lowered in ('true', 'false'):
        return lowered == 'true'
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def parameter_table(package: str, executable: str) -> Sequence[Any]:
    """The PARAMETERS table (ParamSpec rows) of a node module."""
    module = importlib.import_module(f'{package}.nodes.{executable}')
    return module.PARAMETERS


def parse_overrides(items: Sequence[str], scenario: Scenario) -> Overrides:
    """Turn --set items into {node: {param: value}}, typed and range-checked by the node's table."""
    nodes = {n.name: n for n in scenario.nodes}
    result: Overrides = {}
    for item in items:
        head, sep, raw = item.partition('=')
        node_name, colon, param = head.partition(':')
        if not sep or not colon or not param:
            raise OverrideError(f'--set {item!r}: expected NODE:PARAM=VALUE')
        if node_name not in nodes:
            raise OverrideError(f"--set {item!r}: no node {node_name!r} in scenario {scenario.name} "
                                f"(nodes: {', '.join(nodes)})")
        launch = nodes[node_name]
        specs = {s.name: s for s in parameter_table(launch.package, launch.executable)}
        spec = specs.get(param)
        if spec is None:
            raise OverrideError(f'--set {item!r}: node {node_name} has no parameter {param!r}')
        value = coerce(parse_value(raw), spec.default, item)
        reason = spec.check(value)
        if reason:
            raise OverrideError(f'--set {item!r}: {reason}')
        result.setdefault(node_name, {})[param] = value
    return result


def coerce(value: Any, default: Any, item: str) -> Any:
    """Give `value` the type of the parameter's default (ints become floats for float params)."""
    if isinstance(default, bool):
        if isinstance(value, bool):
            return value
    elif isinstance(default, float):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
    elif isinstance(default, int):
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif isinstance(default, str):
        return str(value)
    elif isinstance(default, list):
        return value if isinstance(value, list) else [value]
    raise OverrideError(f'--set {item!r}: expected a {type(default).__name__}, got {value!r}')


def merged_parameters(scenario: Scenario, overrides: Overrides) -> Dict[str, Dict[str, Any]]:
    """Each node's parameters: scenario defaults, then the overrides."""
    merged: Dict[str, Dict[str, Any]] = {}
    for launch in scenario.nodes:
        params = dict(launch.parameters)
        params.update(overrides.get(launch.name, {}))
        merged[launch.name] = params
    return merged


def list_parameters(scenario: Scenario) -> List[str]:
    """'node:param' for every parameter the scenario's nodes accept (for --help-style listings)."""
    names = []
    for launch in scenario.nodes:
        names += [f'{launch.name}:{s.name}' for s in parameter_table(launch.package, launch.executable)]
    return names
