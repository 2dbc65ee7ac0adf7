"""Ask a topic's publisher for its type's ``.msg`` texts (rclpy side of the recorder).

A type whose ``.msg`` file is not installed here is still described by the publishing node: since
ROS 2 Iron every node serves ``<node>/get_type_description`` (type_description_interfaces), whose
``type_sources`` carry the ``.msg`` text of the type and of every type it nests. The recorder asks
the first publisher, then builds the schema with msgdefs.definition_from_sources. Asynchronous: call
:meth:`TypeSourceQuery.poll` from a timer of a spinning node; an answer without ``msg`` sources, a
refusal or no answer within the timeout gives ``{}`` (the topic is then recorded with an empty schema).
"""

from __future__ import annotations

from typing import Any, Dict, Optional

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

    def poll(self, now_ns: int) -> Optional[Dict[str, str]]:
        """``.msg`` text by type name once answered (``{}``: none; see :attr:`why`), None while pending."""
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
        self.why = why
        self.node.destroy_client(self.client)
        return sources or {}
