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

UNKNOWN_NODE = '_NODE_NAME_UNKNOWN_'  # what the graph reports before a publisher's node info has arrived


class TypeSourceQuery:
    """One ``get_type_description`` call to the node that publishes ``topic``."""

    def __init__(self, node: Node, topic: str, type_name: str, deadline_ns: int) -> None:
        """Args: node: spinning node that owns the client; deadline: steady ns."""
        self.node, self.topic, self.type_name, self.deadline_ns = node, topic, type_name, deadline_ns
        self.client: Optional[Any] = None  # made once a publisher's node is known (its name arrives after it)
        self.request: Optional[Any] = None
        self.futures: List[Any] = []
        self.why = ''
        self.sources: Dict[str, str] = {}
        self._done = False

    def poll(self, now_ns: int) -> Optional[Dict[str, str]]:
        """``.msg`` text by type name once answered (``{}``: none; see :attr:`why`), None while pending."""
        if self._done:
            return self.sources
        if self.client is None:
            self._connect()
        if self.client is not None and not self.futures and self.client.service_is_ready():
            self.futures.append(self.client.call_async(self.request))
        answered = [f for f in self.futures if f.done()]
        if answered:
            res = answered[0].result()
            if res is None or not res.successful:
                return self._end(f'refused: {getattr(res, "failure_reason", "no result")}')
            sources = {s.type_name: s.raw_file_contents for s in res.type_sources if s.encoding == 'msg'}
            return self._end('' if sources else 'no .msg sources in the answer', sources)
        if now_ns > self.deadline_ns:
            return self._end('no answer in time')
        return None

    def _connect(self) -> None:
        for pub in self.node.get_publishers_info_by_topic(self.topic):
            if pub.node_name and pub.node_name != UNKNOWN_NODE:
                service = pub.node_namespace.rstrip('/') + '/' + pub.node_name + '/get_type_description'
                self.client = self.node.create_client(GetTypeDescription, service)
                self.request = GetTypeDescription.Request(
                    type_name=self.type_name, include_type_sources=True,
                    type_hash=str(getattr(pub, 'topic_type_hash', '') or ''))
                return

    def cancel(self, why: str) -> Dict[str, str]:
        """Give up (e.g. the recorder stops): ``{}``, with ``why`` noted."""
        return self._end(why)

    def _end(self, why: str, sources: Optional[Dict[str, str]] = None) -> Dict[str, str]:
        if not self._done:
            self.why, self.sources, self._done = why, sources or {}, True
            if self.client is not None:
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
        """Ask the node that publishes ``topic`` for ``type_name``'s .msg texts (``pubs``: TopicEndpointInfo)."""
        self._asking[topic] = (TypeSourceQuery(self.node, topic, type_name, deadline_ns), sub, pubs)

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
