"""``ros2`` sink: publishes gauges, the particle cloud and ``/clock`` live on ROS 2.

Topics (layout in :mod:`mpsframe.sinks.ros_messages`): ``<prefix>/gauges``
(Float32MultiArray, every frame), ``<prefix>/particles`` (PointCloud2, every frame or
every ``cloud_every_s`` of simulated time), ``/clock`` (every frame); for each layer
named in ``gauge_velocity``, ``<prefix>/gauge_velocity`` or
``<prefix>/gauge_surface_velocity`` (Float32MultiArray, (gauge, component), every
frame); with ``discharge: true``, ``<prefix>/discharges`` (one value per section, every
frame); with ``pressures: true``, ``<prefix>/pressures`` (one value per probe, Pa, every
frame); with ``inflows: true``, ``<prefix>/inflows`` ((inflow, discharge/volume/depth), every
frame).  All stamps are the simulated time.

rclpy is imported only in :meth:`Ros2Sink.open`, after :func:`ros_unavailable_reason`
has ruled out a foreign ``RMW_IMPLEMENTATION`` (importing rclpy with one calls
``exit(102)`` from C).  The node lives in a private :class:`rclpy.Context` initialised
with ``SignalHandlerOptions.NO``, so rclpy installs no signal handlers and never shuts
the solver's process down behind its back.  Network settings (domain id, discovery
range) come from the environment as for any ROS 2 process.

Drop policy: a live view must never slow the solver, so by default the hand-over
queue keeps 4 frames and drops the oldest when full (``drop_policy: drop_oldest``);
set ``drop_policy: block`` to trade solver speed for completeness.
"""
from __future__ import annotations

import importlib.util
import os
import time
from typing import Any, Callable, ClassVar, Literal, Mapping

import numpy as np
from pydantic import Field, field_validator

from mpsframe.sinks.base import Frame, RunInfo, Sink, SinkUnavailable
from mpsframe.sinks.registry import SINKS
from mpsframe.sinks import ros_messages as rm

INSTALL_HINT = "install the ROS 2 extra: pip install -e '.[ros]'"
_ROS_MODULES = ("rclpy", "std_msgs.msg", "sensor_msgs.msg", "rosgraph_msgs.msg", "builtin_interfaces.msg")


def domain_id_from_environment() -> int | None:
    """``ROS_DOMAIN_ID`` as a domain id (None where it is unset or empty, rclpy's default);
    ValueError naming the variable where it is no id from 0 to DOMAIN_ID_MAX (rclpy failed
    on it deep in Fast DDS, or printed port errors)."""
    text = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return None
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= rm.DOMAIN_ID_MAX:
        raise ValueError(f"ROS_DOMAIN_ID={text!r} in the environment is not a ROS 2 domain id (a whole number from 0 "
                         f"to {rm.DOMAIN_ID_MAX}); set another, or give the ros2 output's domain_id (replay: --domain-id)")
    return value


def ros_unavailable_reason() -> str | None:
    """Why rclpy cannot be used here (None when it can).  Safe to call anywhere: it
    checks ``RMW_IMPLEMENTATION`` before anything imports rclpy."""
    rmw = os.environ.get("RMW_IMPLEMENTATION", "")
    if rmw not in ("", "rmw_fastrtps_cpp"):
        return (
            f"RMW_IMPLEMENTATION={rmw!r} is not available: the pip ROS 2 wheels ship only "
            "rmw_fastrtps_cpp (importing rclpy with another value exits the process with "
            "code 102). Unset RMW_IMPLEMENTATION or set it to rmw_fastrtps_cpp."
        )
    try:
        found = importlib.util.find_spec("rclpy") is not None
    except (ImportError, ValueError):
        found = False
    if not found:
        return f"rclpy is not installed; {INSTALL_HINT}"
    try:
        for mod in _ROS_MODULES:
            importlib.import_module(mod)
    except ImportError as exc:
        return f"rclpy cannot be imported ({exc}); {INSTALL_HINT} and run with the venv's python"
    return None


def require_ros() -> None:
    """Raise :class:`SinkUnavailable` unless rclpy can be used."""
    reason = ros_unavailable_reason()
    if reason is not None:
        raise SinkUnavailable(reason)


def make_qos(q: rm.QosParams):
    """rclpy QoSProfile (KEEP_LAST, VOLATILE) from a :class:`QosParams`."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    rel = ReliabilityPolicy.RELIABLE if q.reliability == "reliable" else ReliabilityPolicy.BEST_EFFORT
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=q.depth, reliability=rel)


class RosContext:
    """A private rclpy context + node, without signal handlers; ``close`` is idempotent."""

    def __init__(self, node_name: str, domain_id: int | None = None, ros_args: list[str] | None = None):
        require_ros()
        import rclpy
        from rclpy.context import Context
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        if domain_id is None:
            domain_id = domain_id_from_environment()
        self.context = Context()
        args = ["--ros-args", *ros_args] if ros_args else None
        rclpy.init(args=args, context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        try:
            self.node = Node(node_name, context=self.context)
        except BaseException:
            self.context.try_shutdown()
            raise

    def wait_for_subscribers(self, publishers: list, timeout_s: float,
                             stop: Callable[[], bool] = lambda: False) -> bool:
        """Wait until every publisher has a subscriber, up to ``timeout_s`` or until
        ``stop()`` (Ctrl-C on the run waited out the whole timeout)."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end and not stop():
            if all(p.get_subscription_count() > 0 for p in publishers):
                return True
            time.sleep(0.02)
        return all(p.get_subscription_count() > 0 for p in publishers)

    def wait_for_acks(self, publishers: list, timeout_s: float) -> bool:
        """Wait until reliable subscribers acknowledged everything published, so the
        last messages are not lost when the node goes away right after them."""
        from rclpy.duration import Duration

        end = time.monotonic() + timeout_s
        ok = True
        for p in publishers:
            left = max(0.0, end - time.monotonic())
            ok = p.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))) and ok
        return ok

    def close(self) -> None:
        node, self.node = getattr(self, "node", None), None
        if node is not None:
            node.destroy_node()
        self.context.try_shutdown()


class Ros2Params(rm.TopicParams):
    """Keys of the ``ros2`` sink."""

    node_name: str = Field("mpsframe", description="ROS 2 node name (letters, digits and '_', not starting with a digit)")
    qos: rm.TopicQos = Field(default_factory=rm.TopicQos, description="per-topic QoS")
    domain_id: int | None = Field(None, ge=0, le=rm.DOMAIN_ID_MAX, description="null: ROS_DOMAIN_ID from the environment")
    ros_args: list[str] = Field(
        default_factory=lambda: ["--disable-external-lib-logs"],
        description="extra --ros-args (default: no rcl log file)",
    )
    wait_for_subscribers_s: float = Field(
        0.0, ge=0, description="at open, wait up to this long for a subscriber on every topic, s"
    )
    close_timeout_s: float = Field(
        2.0, ge=0, description="at close, wait up to this long for reliable subscribers to acknowledge, s"
    )
    queue_size: int = Field(4, ge=1, description="frames waiting for the publisher thread")
    drop_policy: Literal["drop_oldest", "block"] = Field("drop_oldest", description="when the queue is full")

    @field_validator("node_name")
    @classmethod
    def _a_ros_node_name(cls, name: str) -> str:
        if not rm.ROS_NAME_TOKEN.fullmatch(name):
            raise ValueError(f"'{name}' is not a ROS 2 node name: letters, digits and '_' only, not starting with a "
                             "digit (e.g. mpsframe or flume_run1)")
        return name


@SINKS.register
class Ros2Sink(Sink):
    """Live ROS 2 topics: gauges, particle cloud (PointCloud2) and /clock."""

    name: ClassVar[str] = "ros2"
    Params: ClassVar[type] = Ros2Params
    wants: ClassVar[frozenset[str]] = frozenset({"x", "v", "p", "type", "gauges"})

    def __init__(self, params: Ros2Params):
        super().__init__(params)
        # instance values read by SinkHost
        self.queue_size = params.queue_size
        self.drop_policy = params.drop_policy
        self.topics = rm.topic_names(params)
        self._ros: RosContext | None = None
        self._pubs: dict[str, Any] = {}
        self.measured_fields = params.measured_fields()
        self.published: dict[str, int] = {"gauges": 0, "particles": 0, "clock": 0, **dict.fromkeys(self.measured_fields, 0)}

    @classmethod
    def check_available(cls) -> None:
        require_ros()

    def fields_wanted(self) -> frozenset[str]:
        return self.wants | frozenset(self.measured_fields)

    def open(self, run: RunInfo) -> None:
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import PointCloud2, PointField
        from std_msgs.msg import Float32MultiArray, MultiArrayDimension

        p = self.params
        self._ros = RosContext(p.node_name, p.domain_id, p.ros_args)
        node = self._ros.node
        self._pubs = {"particles": node.create_publisher(PointCloud2, self.topics["particles"], make_qos(p.qos.particles))}
        if run.gauge_names:  # a scene without gauges has no gauge topic (it would carry empty arrays)
            self._pubs["gauges"] = node.create_publisher(Float32MultiArray, self.topics["gauges"], make_qos(p.qos.gauges))
        if p.clock:
            self._pubs["clock"] = node.create_publisher(Clock, self.topics["clock"], make_qos(p.qos.clock))
        self._measured_msgs = {}
        for name in self.measured_fields:
            self._pubs[name] = node.create_publisher(Float32MultiArray, self.topics[name], make_qos(p.qos.of(name)))
            msg = self._measured_msgs[name] = Float32MultiArray()
            layout = rm.measured_layout(name, run)
            msg.layout.dim = [MultiArrayDimension(**d) for d in layout]
        self._gauge_names = tuple(run.gauge_names)
        self._gauge_msg = Float32MultiArray()
        self._gauge_msg.layout.dim = [MultiArrayDimension(**d) for d in rm.names_layout(self._gauge_names)]
        self._cloud_msg = PointCloud2()
        self._cloud_msg.header.frame_id = p.frame_id
        self._cloud_msg.height = 1
        self._cloud_msg.fields = [PointField(**f) for f in rm.point_fields()]
        self._cloud_msg.is_bigendian = False
        self._cloud_msg.point_step = rm.POINT_STEP
        self._cloud_msg.is_dense = True
        self._clock_msg = Clock()
        self._packer = rm.CloudPacker()
        self._cloud_due = rm.CloudSchedule(p.cloud_every_s)
        self._mask_types = list(p.cloud_types)
        if p.wait_for_subscribers_s > 0:
            self._ros.wait_for_subscribers(list(self._pubs.values()), p.wait_for_subscribers_s, run.stop_requested)

    def write(self, frame: Frame) -> None:
        f = frame.fields
        st = rm.stamp(frame.t)
        if "clock" in self._pubs:
            self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = st["sec"], st["nanosec"]
            self._pubs["clock"].publish(self._clock_msg)
            self.published["clock"] += 1
        if "gauges" in f and "gauges" in self._pubs:
            self._gauge_msg.data = np.asarray(f["gauges"], np.float32).tolist()
            self._pubs["gauges"].publish(self._gauge_msg)
            self.published["gauges"] += 1
        for name, msg in self._measured_msgs.items():
            if name in f:
                msg.data = np.asarray(f[name], np.float32).ravel().tolist()
                self._pubs[name].publish(msg)
                self.published[name] += 1
        if "x" in f and self._cloud_due.due(frame.t):
            c = rm.select(f, rm.type_mask(f["type"], self._mask_types))
            msg = self._cloud_msg
            msg.header.stamp.sec, msg.header.stamp.nanosec = st["sec"], st["nanosec"]
            msg.width = len(c["p"])
            msg.row_step = rm.POINT_STEP * msg.width
            msg.data = self._packer.pack(c["x"], c["v"], c["p"], c["type"])
            self._pubs["particles"].publish(msg)
            self.published["particles"] += 1

    def close(self, summary: Mapping[str, Any] | None) -> None:
        if self._ros is not None:
            try:
                self._ros.wait_for_acks(list(self._pubs.values()), self.params.close_timeout_s)
            finally:
                self._ros.close()
                self._ros = None

    def describe_outputs(self) -> list[str]:
        kinds = (*(("gauges",) if "gauges" in self._pubs else ()), "particles", *self.measured_fields,
                 *(("clock",) if self.params.clock else ()))
        return ["ROS 2 topics " + ", ".join(self.topics[k] for k in kinds)]
