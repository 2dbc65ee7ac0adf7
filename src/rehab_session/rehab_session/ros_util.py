"""Small rclpy-side helpers for the recorder: message classes, QoS ↔ rosbag2 dicts, taking raw messages,
the sim-time clock without rclpy's TimeSource subscription, Trigger services."""

from __future__ import annotations

import importlib
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import rclpy
from rclpy.clock_type import ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import Trigger

from rehab_session.core.recorder import choose_qos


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


def subscription_qos(pubs: Sequence[Any], depth: int) -> QoSProfile:
    """The recording QoS for a topic's publishers (``TopicEndpointInfo``): rosbag2's rule, core.recorder.choose_qos."""
    reliable, latched = choose_qos([(f[0], f[1]) for f in publisher_flags(pubs)])
    return recording_qos(reliable, latched, depth)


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


def clock_subscription(node: Any) -> Any:
    """A raw best-effort ``/clock`` subscription (keep-last 1000) on ``node``, for the receive-time map only."""
    return node.create_subscription(ClockMsg, '/clock', lambda m: None,
                                    QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT), raw=True)


def set_ros_time(clock: Any, t_ns: int) -> None:
    """Set the ROS (sim) time reported by ``clock`` (an ROSClock in sim-time mode), ns.

    For a node without rclpy's /clock subscription (TimeSource): that one costs one executor callback per
    /clock message (~0.13 ms here: 13 % of a core at 1 kHz).
    """
    clock.set_ros_time_override(Time(nanoseconds=t_ns, clock_type=ClockType.ROS_TIME))


def trigger_services(node: Any, handlers: Mapping[str, Callable[[], Tuple[bool, str]]]) -> None:
    """One ``std_srvs/Trigger`` service per name; each handler returns ``(success, message)``."""
    def serve(fn: Callable[[], Tuple[bool, str]]) -> Callable[[Any, Any], Any]:
        def cb(req: Any, res: Any) -> Any:
            res.success, res.message = fn()
            return res
        return cb
    for name, fn in handlers.items():
        node.create_service(Trigger, name, serve(fn))


def spin_then_close(factory: Callable[[], Any], close: Callable[[Any], Tuple[bool, str]], name: str,
                    args: Optional[List[str]] = None) -> None:
    """rclpy.init, build the node, spin it until Ctrl-C/SIGTERM, then ``close(node)`` (printed when it succeeds)."""
    rclpy.init(args=args)
    node = None
    try:
        node = factory()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:  # noqa: BLE001 - a callback cut short by a SIGTERM shutdown is not an error
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            ok, msg = close(node)
            if ok:
                print(f'{name}: {msg}', flush=True)
            node.destroy_node()
        rclpy.try_shutdown()
