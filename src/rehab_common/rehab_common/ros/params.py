"""Parameters from one table per node: descriptors with ranges, validate-then-apply on set.

Each node lists its parameters as ParamSpec rows. `ParameterTable.declare` turns them into
ParameterDescriptors (FloatingPointRange / IntegerRange, read_only), and registers an on-set
callback that only validates (range, choices, then the node's own cross-parameter check, e.g.
building its core config) and a post-set callback that applies accepted values. A refused set
returns successful=False with '<name>: <why>' and leaves the old value in place.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

Values = Dict[str, Any]
Validator = Callable[[Values], Optional[str]]


@dataclass(frozen=True)
class ParamSpec:
    """One row of a node's parameter table."""

    name: str
    default: Any
    description: str          # with the unit, e.g. 'coupling constant epsilon [-]'
    min: Optional[float] = None
    max: Optional[float] = None
    read_only: bool = False   # structure or safety: not changeable while running
    choices: Tuple[str, ...] = ()

    def descriptor(self) -> ParameterDescriptor:
        """The ParameterDescriptor rclpy enforces on every set."""
        text = self.description
        if self.choices:
            text += f" (one of: {', '.join(self.choices)})"
        d = ParameterDescriptor(name=self.name, description=text, read_only=self.read_only)
        if self.min is not None and self.max is not None:
            if isinstance(self.default, bool):
                pass
            elif isinstance(self.default, int):
                d.integer_range = [IntegerRange(from_value=int(self.min), to_value=int(self.max), step=0)]
            elif isinstance(self.default, float):
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(self.min), to_value=float(self.max), step=0.0)]
        return d

    def check(self, value: Any) -> Optional[str]:
        """Why `value` is refused for this parameter, or None."""
        if self.choices and value not in self.choices:
            return f"{self.name}: {value!r} is not one of {', '.join(self.choices)}"
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if self.min is not None and value < self.min:
                return f'{self.name}: {value} is below the minimum {self.min}'
            if self.max is not None and value > self.max:
                return f'{self.name}: {value} is above the maximum {self.max}'
        return None


class ParameterTable:
    """Declares a node's parameters from specs and guards every later change."""

    def __init__(self, node: Node, specs: Sequence[ParamSpec],
                 validate: Optional[Validator] = None,
                 apply: Optional[Callable[[Values], None]] = None) -> None:
        self._node = node
        self._specs = {spec.name: spec for spec in specs}
        self._validate = validate
        self._apply = apply
        self.values: Values = {}
        for spec in specs:
            value = node.declare_parameter(spec.name, spec.default, spec.descriptor()).value
            reason = spec.check(value)
            if reason:
                raise ValueError(reason)
            self.values[spec.name] = value
        if validate:
            reason = validate(dict(self.values))
            if reason:
                raise ValueError(reason)
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._on_post_set)

    def __getitem__(self, name: str) -> Any:
        return self.values[name]

    def _on_set(self, params: List[Parameter]) -> SetParametersResult:
        candidate = dict(self.values)
        for param in params:
            spec = self._specs.get(param.name)
            if spec is None:
                continue
            reason = spec.check(param.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            candidate[param.name] = param.value
        reason = self._validate(candidate) if self._validate else None
        if reason:
            return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _on_post_set(self, params: List[Parameter]) -> None:
        changed = {p.name: p.value for p in params if p.name in self._specs}
        if not changed:
            return
        self.values.update(changed)
        if self._apply:
            self._apply(dict(self.values))


def refused_by(build: Callable[[Values], Any]) -> Validator:
    """A validator that refuses exactly what `build` (e.g. a core config) rejects with ValueError."""
    def validate(values: Values) -> Optional[str]:
        try:
            build(values)
        except ValueError as err:
            return str(err)
        return None
    return validate


def nested(values: Values, prefix: str) -> Values:
    """The entries of `values` under 'prefix.' with the prefix removed."""
    start = prefix + '.'
    return {k[len(start):]: v for k, v in values.items() if k.startswith(start)}
