"""``mpsframe replay RUN.mcap``: republish a recording live on ROS 2.

Messages are republished as the recorded CDR bytes (no decoding, so any ros2msg/cdr
channel works when its message package is installed), in log-time order, each at
``(log_time - first_log_time) / rate`` after the start.  With the ``mcap`` sink's
default time base that is the simulated time, so ``--rate 1`` plays the flow in
physical time.  ``/clock`` is replayed as recorded; a recording without one gets a
``/clock`` made from the log times (disable with ``clock=False``).  Reads truncated
recordings (a killed run) up to their last complete chunk.  Several recordings, or a run
directory (its ``run.mcap`` and the ``run.seg<k>.mcap`` of each resumed segment), play
one after the other on the same publishers, as one recording; a segment on the ``wall``
time base starts where the one before it ended (:func:`playing_times`).
"""
from __future__ import annotations

import importlib
import time
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

from mpsframe.sinks import mcap_sink, ros_messages as rm
from mpsframe.sinks.ros2 import RosContext, make_qos, require_ros


def _msg_class(type_name: str):
    """``pkg/msg/Type`` -> the rclpy message class, or None when not installed."""
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    try:
        return getattr(importlib.import_module(f"{parts[0]}.{parts[1]}"), parts[2])
    except (ImportError, AttributeError, IndexError):
        return None


def _qos_for(topic: str, depth: int | None) -> rm.QosParams:
    defaults = rm.TopicQos()
    q = defaults.clock if topic == "/clock" else defaults.particles if topic.endswith("/particles") else defaults.gauges
    return q if depth is None else q.model_copy(update={"depth": depth})


def playing_times(paths: Sequence[Path], topics: list[str] | None, published: set[str]) -> Iterator[tuple[Any, Any, int]]:
    """``(channel, message, at_ns)`` of the messages on the ``published`` topics, each with
    the time after the first at which it plays (ns, at rate 1): its log time less the
    first's.  A segment recorded on the ``wall`` time base follows the one before it
    without the pause between them (a kill, the time until the resume): its log times are
    shifted so that it starts where the one before it ended.  On the ``sim`` base the
    segments follow each other in simulated time already."""
    start = last = None
    for k, path in enumerate(paths):
        # the first plays from its own start: only a later one's time base is read
        wall = k > 0 and mcap_sink.read_metadata(path).get("mpsframe.run", {}).get("time_base") == "wall"
        shift = None
        for _, ch, msg in mcap_sink.iter_messages(path, topics=topics):
            if ch.topic not in published:
                continue
            if shift is None:
                shift = last - msg.log_time if wall and last is not None else 0
            at = msg.log_time + shift
            start = at if start is None else start
            last = at
            yield ch, msg, at - start


def replay(path: Path | Sequence[Path], *, rate: float = 1.0, topics: list[str] | None = None, clock: bool = True,
           delay_s: float = 1.0, wait_for_subscribers_s: float = 0.0, depth: int | None = None,
           domain_id: int | None = None, node_name: str = "mpsframe_replay",
           log: Callable[[str], None] = print) -> dict[str, int]:
    """Republish ``path`` (a recording, several, or a run directory: see
    :func:`~mpsframe.sinks.mcap_sink.recording_segments`); returns the number of messages
    sent per topic.

    ``rate`` scales the timing (2 = twice as fast; 0 = as fast as possible);
    ``topics`` limits the topics (``/clock`` is added unless ``clock`` is False);
    ``delay_s`` waits after creating the publishers so subscribers can match;
    ``wait_for_subscribers_s`` first waits up to that long for a subscriber on every topic.
    """
    if rate < 0:
        raise ValueError("rate must be >= 0")
    paths = mcap_sink.recording_segments(path)
    require_ros()
    channels = list({ch.topic: (schema, ch) for p in reversed(paths) for schema, ch in mcap_sink.list_channels(p)}
                    .values())  # one per topic, as the first recording has it
    recorded = sorted(c.topic for _, c in channels)
    absent = [t for t in topics or () if t not in recorded and t != "/clock"]
    if absent:  # a misspelt topic would replay /clock alone, and say nothing else
        raise ValueError(f"--topics {' '.join(absent)}: not in the recording, whose topics are {', '.join(recorded)}")
    wanted = None if topics is None else set(topics) | ({"/clock"} if clock else set())
    has_clock = any(c.topic == "/clock" for _, c in channels)
    ros = RosContext(node_name, domain_id, ["--disable-external-lib-logs"])
    try:
        pubs = {}
        for schema, ch in channels:
            if (wanted is not None and ch.topic not in wanted) or (ch.topic == "/clock" and not clock):
                continue
            cls = _msg_class(schema.name) if schema is not None and ch.message_encoding == "cdr" else None
            if cls is None:
                log(f"replay: skipping {ch.topic}: type {getattr(schema, 'name', '?')} is not available")
                continue
            pubs[ch.topic] = ros.node.create_publisher(cls, ch.topic, make_qos(_qos_for(ch.topic, depth)))
        clock_pub = None
        if clock and not has_clock:
            from rosgraph_msgs.msg import Clock

            clock_pub = ros.node.create_publisher(Clock, "/clock", make_qos(_qos_for("/clock", depth)))
            clock_msg = Clock()
        if not pubs:
            log("replay: nothing to publish")
            return {}
        all_pubs = list(pubs.values()) + ([clock_pub] if clock_pub else [])
        if wait_for_subscribers_s > 0:
            ros.wait_for_subscribers(all_pubs, wait_for_subscribers_s)
        time.sleep(delay_s)
        sent: dict[str, int] = {}
        t0 = time.monotonic()
        for ch, msg, at_ns in playing_times(paths, None if wanted is None else sorted(wanted), set(pubs)):
            pub = pubs[ch.topic]
            if rate > 0:
                wait = t0 + at_ns * 1e-9 / rate - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
            if clock_pub is not None:
                clock_msg.clock.sec, clock_msg.clock.nanosec = divmod(msg.log_time, 1_000_000_000)
                clock_pub.publish(clock_msg)
                sent["/clock"] = sent.get("/clock", 0) + 1
            pub.publish(bytes(msg.data))
            sent[ch.topic] = sent.get(ch.topic, 0) + 1
        ros.wait_for_acks(all_pubs, 5.0)
        return sent
    finally:
        ros.close()
