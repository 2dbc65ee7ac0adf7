"""The recorder benchmark's floor: subscribe like session_recorder, take every message, keep nothing.

``python -m rehab_session.bench.bare_subscriber TOPIC [TOPIC ...]`` discovers each topic's publishers,
subscribes raw with the QoS the recorder would choose (core.recorder.choose_qos, queue depth 5000)
and takes every queued message every 0.1 s with ``take_message``, as the recorder's poll does, then
drops it: no stamping, no MCAP, no executor. Its CPU is what any rclpy recorder pays for these
messages (the middleware's receive threads plus the take); the benchmark runs it beside the
recorder on the same playback and quotes the recorder's CPU against it. Exits on SIGINT/SIGTERM,
printing ``taken N``.
"""
from __future__ import annotations

import signal
import sys
import time
from typing import Any, Dict, List, Optional


def main(argv: Optional[List[str]] = None) -> int:
    """Subscribe to the named topics once they have publishers, take until stopped."""
    import rclpy
    from rclpy.node import Node

    from rehab_session import ros_util as ru

    topics = list(sys.argv[1:] if argv is None else argv)
    rclpy.init(args=['--ros-args'])
    node = Node('bare_subscriber', start_parameter_services=False, enable_rosout=False)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    subs: Dict[str, Any] = {}
    taken = 0
    while not stop:
        if len(subs) < len(topics):
            types = dict(node.get_topic_names_and_types())
            for topic in topics:
                pubs = node.get_publishers_info_by_topic(topic) if topic in types and topic not in subs else []
                if pubs:
                    subs[topic] = node.create_subscription(ru.get_message_class(types[topic][0]), topic,
                                                           lambda m: None, ru.subscription_qos(pubs, 5000), raw=True)
        time.sleep(0.1)
        taken += sum(len(ru.take_all(s)) for s in subs.values())
    print(f'taken {taken}', flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
