"""Ask every node of the graph for its parameters, asynchronously (rclpy side of the recorder).

For each node (hidden ``_``-prefixed nodes and ``exclude`` skipped) the snapshot calls
``<node>/list_parameters`` then ``<node>/get_parameters`` once its services are discovered. The
result goes to ``on_result(node, record)``: ``record`` maps each parameter name to its value as
JSON, plus the reserved key ``_status`` = ``'ok'``, or, for a node that did not answer within
``timeout_s`` (e.g. started without parameter services), only ``_status`` = ``'no answer within
<t> s'`` (our choice). Call :meth:`poll` periodically from a timer of a spinning node.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Dict, Iterable, Optional

from rcl_interfaces.srv import GetParameters, ListParameters
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python

Record = Dict[str, str]
STATUS = '_status'


def _json(value: Any) -> str:
    if hasattr(value, 'tolist'):
        value = value.tolist()
    elif not isinstance(value, (str, bytes, int, float, bool)) and value is not None:
        value = list(value)
    return json.dumps(value)


class _Query:
    def __init__(self, node: Node, name: str, deadline_ns: int) -> None:
        self.name, self.deadline_ns = name, deadline_ns
        self.list_cli = node.create_client(ListParameters, f'{name}/list_parameters')
        self.get_cli = node.create_client(GetParameters, f'{name}/get_parameters')
        self.future: Optional[Any] = None
        self.names: Optional[list] = None


class ParamSnapshot:
    """Parameters of every node, collected without blocking the caller."""

    def __init__(self, node: Node, timeout_s: float, on_result: Callable[[str, Record], None],
                 exclude: Iterable[str] = ()) -> None:
        """Args: node: spinning node that owns the clients; timeout_s: per-node limit, s."""
        self.node, self.timeout_ns, self.on_result = node, int(timeout_s * 1e9), on_result
        self.exclude = set(exclude)
        self.done: Dict[str, str] = {}        # node -> status
        self._pending: Dict[str, _Query] = {}

    def poll(self, now_ns: int) -> None:
        """Start queries for new nodes, advance the running ones, time out the silent ones (now: steady ns)."""
        for name, ns in self.node.get_node_names_and_namespaces():
            full = ns.rstrip('/') + '/' + name
            if name.startswith('_') or full in self.exclude or full in self.done or full in self._pending:
                continue
            self._pending[full] = _Query(self.node, full, now_ns + self.timeout_ns)
        for full, q in list(self._pending.items()):
            if self._advance(q) is None and now_ns > q.deadline_ns:
                self._finish(q, {STATUS: f'no answer within {self.timeout_ns * 1e-9:g} s'})

    def _advance(self, q: _Query) -> Optional[bool]:
        if q.future is None and q.names is None and q.list_cli.service_is_ready():
            q.future = q.list_cli.call_async(ListParameters.Request())
        elif q.future is not None and q.future.done() and q.names is None:
            res = q.future.result()
            q.names, q.future = list(res.result.names) if res is not None else [], None
        if q.names is not None and q.future is None and q.get_cli.service_is_ready():
            q.future = q.get_cli.call_async(GetParameters.Request(names=q.names))
        elif q.names is not None and q.future is not None and q.future.done():
            res = q.future.result()
            values = list(res.values) if res is not None else []
            record = {n: _json(parameter_value_to_python(v)) for n, v in zip(q.names, values)}
            self._finish(q, {STATUS: 'ok', **record})
            return True
        return None

    def _finish(self, q: _Query, record: Record) -> None:
        self._pending.pop(q.name, None)
        self.done[q.name] = record[STATUS]
        self.node.destroy_client(q.list_cli)
        self.node.destroy_client(q.get_cli)
        self.on_result(q.name, record)

    def cancel(self) -> None:
        """Drop the running queries (at stop)."""
        for q in list(self._pending.values()):
            self.node.destroy_client(q.list_cli)
            self.node.destroy_client(q.get_cli)
        self._pending.clear()
