"""Topic discovery for nodes that take every topic raw (the recorder, the live view): which topics
appeared, their types, and a subscription QoS that receives from every publisher.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from cyborg_common.interfaces import message_class
from cyborg_common.topics import DIAGNOSTICS

__all__ = ["EXCLUDED", "SHARED", "Found", "TopicDiscovery", "subscription_qos"]

EXCLUDED = frozenset({"/rosout", "/parameter_events"})  # as `ros2 bag record -a` leaves them out
SHARED = frozenset({DIAGNOSTICS})  # every experiment's, taken in any namespace too


@dataclass(frozen=True)
class Found:
    """A topic seen for the first time, with a publisher."""

    topic: str
    msgtype: str  # e.g. cyborg_msgs/msg/SwarmState
    msg_class: type  # the installed message class
    offered: list[QoSProfile]  # its publishers' QoS
    requested: list[QoSProfile]  # its subscriptions' QoS (what matters when it has no publisher)


def subscription_qos(
    offered: Sequence[QoSProfile], requested: Sequence[QoSProfile] = ()
) -> QoSProfile:
    """The QoS that receives from every offering publisher; for a topic with none yet, the
    durability its subscriptions request (transient local if any does: the graph's subscribers
    take that topic latched, so its publishers will offer it)."""
    best_effort = any(p.reliability == ReliabilityPolicy.BEST_EFFORT for p in offered)
    latched = any(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered or requested)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1000,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class TopicDiscovery:
    """The topics of the graph as they appear, each once (but :data:`EXCLUDED`, and only
    ``wanted`` ones if given, relative names resolved in the node's namespace); a topic whose type
    is not installed is skipped with a warning. A node in a namespace other than the root takes
    that namespace's topics only (its experiment's, not another's in the same domain), and the
    :data:`SHARED` ones."""

    def __init__(self, node: Node, wanted: set[str] | None = None, subscribed_too: bool = False):
        self.node = node
        # also topics with no publisher yet that a subscription takes latched (the recorder: a
        # latched request whose publisher comes and goes, an operator's goal, is then in the bag)
        self.subscribed_too = subscribed_too
        self.wanted = None if wanted is None else {node.resolve_topic_name(t) for t in wanted}
        ns = node.get_namespace()
        self.scope = "/" if ns == "/" else ns + "/"  # the prefix a topic must have
        self.seen: set[str] = set()  # topics found, or skipped with a warning

    def _in_scope(self, topic: str) -> bool:
        return topic.startswith(self.scope) or topic in SHARED

    def new_topics(self) -> Iterator[Found]:
        """Topics that appeared since the last call and have a publisher (or, subscribed_too, a
        subscription asking for transient local)."""
        for topic, types in self.node.get_topic_names_and_types():
            if (
                topic in self.seen
                or topic in EXCLUDED
                or (self.wanted is not None and topic not in self.wanted)
                or (self.wanted is None and not self._in_scope(topic))
            ):
                continue
            publishers = self.node.get_publishers_info_by_topic(topic)
            subscriptions = (
                self.node.get_subscriptions_info_by_topic(topic) if self.subscribed_too else []
            )
            latched = any(
                s.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for s in subscriptions
            )
            if not publishers and not latched:
                continue  # nothing to take yet (a latched one: its sample may come and go)
            self.seen.add(topic)
            try:
                msg_class = message_class(types[0])
            except (ImportError, AttributeError, ValueError):
                self.node.get_logger().warning(
                    f"cannot take {topic}: its type {types[0]} is not installed here"
                )
                continue
            yield Found(
                topic,
                types[0],
                msg_class,
                [p.qos_profile for p in publishers],
                [s.qos_profile for s in subscriptions],
            )
