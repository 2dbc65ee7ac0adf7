"""Small rclpy-side helpers for the recorder: message classes, QoS ↔ rosbag2 dicts, taking raw messages."""

from __future__ import annotations

import importlib
from typing import Any, Dict, List, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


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


def publisher_flags(pubs: Sequence[Any]) -> List[Tuple[bool, bool, Dict[str, Any], str]]:
    """``(reliable, transient_local, rosbag2 QoS dict, type hash)`` of each ``TopicEndpointInfo``."""
    return [(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE,
             p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL,
             qos_to_dict(p.qos_profile), str(getattr(p, 'topic_type_hash', '') or '')) for p in pubs]


def recording_qos(reliable: bool, transient_local: bool, depth: int) -> QoSProfile:
    """Keep-last subscription QoS of a recorded topic (depth in messages)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if transient_local else DurabilityPolicy.VOLATILE)


def take_all(sub: Any) -> List[Tuple[bytes, Dict[str, Any]]]:
    """Every message queued on a raw subscription, as ``(CDR bytes, message info)`` (no executor)."""
    out, take, msg_type = [], sub.handle.take_message, sub.msg_type
    with sub.handle:
        while (r := take(msg_type, True)) is not None:
            out.append(r)
    return out


def diagnostic_array(error: bool, message: str, values: Sequence[Tuple[str, str]], stamp: Any) -> DiagnosticArray:
    """The recorder's ``/diagnostics`` message: status 'session_recorder: bag', ERROR while the bag failed."""
    status = DiagnosticStatus(name='session_recorder: bag', hardware_id='rehab_session', message=message,
                              level=DiagnosticStatus.ERROR if error else DiagnosticStatus.OK,
                              values=[KeyValue(key=k, value=v) for k, v in values])
    msg = DiagnosticArray(status=[status])
    msg.header.stamp = stamp
    return msg
