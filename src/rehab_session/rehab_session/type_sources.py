"""Ask a topic's publisher for its type's ``.msg`` texts (rclpy side of the recorder).

A type whose ``.msg`` file is not installed here is still described by the publishing node: since
ROS 2 Iron every node serves ``<node>/get_type_description`` (type_description_interfaces), whose
``type_sources`` carry the ``.msg`` text of the type and of every type it nests. The recorder asks
the first publisher, then builds the schema with msgdefs.definition_from_sources. Asynchronous: call
:meth:`TypeSourceQuery.poll` from a timer of a spinning node; an answer without ``msg`` sources, a
refusal or no answer within the timeout gives ``{}`` (the topic is then recorded with an empty schema).
"""

from __future__ import annotations

from typing import Any, Callable, Dict, List, Optional, Tuple

from rclpy.node import Node
from type_description_interfaces.srv import GetTypeDescription


class TypeSourceQuery:
    """One ``get_type_description`` call to the node behind a ``TopicEndpointInfo``."""

    def __init__(self, node: Node, type_name: str, publisher: Any, deadline_ns: int) -> None:
        """Args: node: spinning node that owns the client; publisher: rclpy TopicEndpointInfo; deadline: steady ns."""
        service = publisher.node_namespace.rstrip('/') + '/' + publisher.node_name + '/get_type_description'
        self.node, self.deadline_ns = node, deadline_ns
        self.client = node.create_client(GetTypeDescription, service)
        self.request = GetTypeDescription.Request(type_name=type_name, include_type_sources=True,
                                                  type_hash=str(getattr(publisher, 'topic_type_hash', '') or ''))
        self.future: Optional[Any] = None
        self.why = ''
        self.sources: Dict[str, str] = {}
        self._done = False

    def poll(self, now_ns: int) -> Optional[Dict[str, str]]:
        """``.msg`` text by type name once answered (``{}``: none; see :attr:`why`), None while pending."""
        if self._done:
            return self.sources
        if self.future is None and self.client.service_is_ready():
            self.future = self.client.call_async(self.request)
        if self.future is not None and self.future.done():
            res = self.future.result()
            if res is None or not res.successful:
                return self._end(f'refused: {getattr(res, "failure_reason", "no result")}')
            sources = {s.type_name: s.raw_file_contents for s in res.type_sources if s.encoding == 'msg'}
            return self._end('' if sources else 'no .msg sources in the answer', sources)
        if now_ns > self.deadline_ns:
            return self._end('no answer in time')
        return None

    def cancel(self, why: str) -> Dict[str, str]:
        """Give up (e.g. the recorder stops): ``{}``, with ``why`` noted."""
        return self._end(why)

    def _end(self, why: str, sources: Optional[Dict[str, str]] = None) -> Dict[str, str]:
        if not self._done:
            self.why, self.sources, self._done = why, sources or {}, True
            self.node.destroy_client(self.client)
        return self.sources


class PendingTypes:
    """Topics subscribed (their queue fills) but not yet in the bag: their publisher is being asked."""

    def __init__(self, node: Node, note: Callable[[str], None]) -> None:
        """Args: node: spinning node that owns the clients; note: called with a line when a publisher gives none."""
        self.node, self.note = node, note
        self._asking: Dict[str, Tuple[TypeSourceQuery, Any, List[Any]]] = {}  # topic -> (query, sub, publishers)

    def __contains__(self, topic: str) -> bool:
        return topic in self._asking

    def ask(self, topic: str, type_name: str, pubs: List[Any], sub: Any, deadline_ns: int) -> None:
        """Ask the first of ``pubs`` (TopicEndpointInfo) for ``type_name``'s .msg texts."""
        self._asking[topic] = (TypeSourceQuery(self.node, type_name, pubs[0], deadline_ns), sub, pubs)

    def answered(self, now_ns: int) -> List[Tuple[str, Any, List[Any], Dict[str, str]]]:
        """``(topic, subscription, publishers, .msg texts by type)`` of every query that ended ({}: none)."""
        return [self._end(t) for t, (q, _, _) in list(self._asking.items()) if q.poll(now_ns) is not None]

    def cancel_all(self, why: str) -> List[Tuple[str, Any, List[Any], Dict[str, str]]]:
        """End every query now (e.g. the recorder stops): each topic with ``{}``."""
        for q, _, _ in self._asking.values():
            q.cancel(why)
        return [self._end(t) for t in list(self._asking)]

    def _end(self, topic: str) -> Tuple[str, Any, List[Any], Dict[str, str]]:
        query, sub, pubs = self._asking.pop(topic)
        if query.why:
            self.note(f'{topic}: its publisher gave no type sources ({query.why})')
        return topic, sub, pubs, query.sources
