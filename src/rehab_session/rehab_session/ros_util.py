"""Small rclpy-side helpers for the recorder: message classes by name and QoS → rosbag2 dicts."""

from __future__ import annotations

import importlib
from typing import Any, Dict


def get_message_class(type_name: str) -> Any:
    """Return the Python class of ``pkg/msg/Type`` (like rosidl_runtime_py.get_message)."""
    parts = type_name.split('/')
    if len(parts) != 3 or parts[1] != 'msg':
        raise ValueError(f'type_name must be pkg/msg/Type, got {type_name!r}')
    module = importlib.import_module(f'{parts[0]}.msg')
    try:
        return getattr(module, parts[2])
    except AttributeError:
        raise ValueError(f'{type_name}: no class {parts[2]} in {parts[0]}.msg') from None


def _dur(d: Any) -> Dict[str, int]:
    ns = int(d.nanoseconds)
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def qos_to_dict(q: Any) -> Dict[str, Any]:
    """Convert an rclpy ``QoSProfile`` (e.g. a publisher's) to a rosbag2 v9 QoS dict."""
    return {
        'history': q.history.name.lower(),
        'depth': int(q.depth),
        'reliability': q.reliability.name.lower(),
        'durability': q.durability.name.lower(),
        'deadline': _dur(q.deadline),
        'lifespan': _dur(q.lifespan),
        'liveliness': q.liveliness.name.lower(),
        'liveliness_lease_duration': _dur(q.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(q.avoid_ros_namespace_conventions),
    }
