"""The particle cloud and gauge payloads shared by every sink (no ROS needed).

One layout, built once here and used by the ``ros2`` sink (rclpy messages), the
``mcap`` sink (CDR through ``mcap_ros2``), the ``rerun``/``vtk`` sinks and
``replay``/``export``:

- positions map to 3 columns with :func:`as_xyz`: a 3D run keeps (x, y, z); a 2D run
  (columns: horizontal, vertical) publishes ``x = col0, y = col1, z = 0`` (issue #4:
  "2D runs publish z = 0"), velocities likewise;
- ``sensor_msgs/msg/PointCloud2``: one row (``height = 1``), little endian,
  ``point_step = 32``: float32 ``x y z vx vy vz pressure`` at offsets 0..24, then
  ``type`` as UINT8 at offset 28 (0 fluid, 1 wall, 2 dummy) and 3 padding bytes so each
  point stays 4-byte aligned; units m, m/s, Pa;
- ``std_msgs/msg/Float32MultiArray`` gauges: ``data`` holds one water depth (m) per
  gauge; ``layout.dim`` is a single dimension of ``size = stride = G`` whose ``label``
  lists the gauge names joined by commas (one dimension per gauge would claim a
  G-dimensional 1x1x..x1 array, which decoders would misread);
- ``std_msgs/msg/Float32MultiArray`` gauge velocities (only with ``gauge_velocity``):
  ``data`` is the (G, C) row-major array of the plan velocity in m/s, C = D - 1
  components (u along x; in 3D also v along y), nan where the gauge is dry;
  ``layout.dim`` is ``[{label: names, size: G, stride: G*C}, {label: "u,v", size: C,
  stride: C}]``, the standard row-major MultiArray layout; topic
  ``<prefix>/gauge_velocity`` (depth-averaged, q / h) or
  ``<prefix>/gauge_surface_velocity`` (the top 1.5 l0 of the column);
- ``std_msgs/msg/Float32MultiArray`` discharges (only with ``discharge: true``): one
  volume flux per cross-section (m²/s per unit width in 2D, m³/s in 3D), labelled like
  the gauges with the section names; topic ``<prefix>/discharges``;
- ``std_msgs/msg/Float32MultiArray`` pressures (only with ``pressures: true``): the
  pressure at each probe (Pa, scene.probes), labelled with the probe names; topic
  ``<prefix>/pressures``;
- ``std_msgs/msg/Float32MultiArray`` inflows (only with ``inflows: true``): the (I, 3)
  row-major array of each inflow's discharge now (m²/s per unit width in 2D, m³/s in
  3D), the volume entered through its face since the run's start (m², m³) and the
  depth of the rows it enters through now (m); ``layout.dim`` is ``[{label: names,
  size: I, stride: 3 I}, {label: "discharge,volume,depth", size: 3, stride: 3}]``;
  topic ``<prefix>/inflows``;
- ``rosgraph_msgs/msg/Clock``: the simulated time.

Every stamp is the simulated time (s -> ``sec``/``nanosec``).  The ``.msg`` texts are
embedded (as ``rosbags`` generates them for Jazzy) so that MCAP files can be written
without ROS installed.
"""
from __future__ import annotations

import array
import re
from typing import Any, Literal, Mapping, Sequence

import numpy as np
from pydantic import Field, field_validator

from mpsframe.config.strict import Strict
from mpsframe.sinks.base import INFLOW_COLUMNS, VELOCITY_COMPONENTS, VELOCITY_LAYER_FIELDS, RunInfo, SinkParams

POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
FLOAT32_MULTI_ARRAY = "std_msgs/msg/Float32MultiArray"
CLOCK = "rosgraph_msgs/msg/Clock"
# one part of a ROS 2 name (a node, or a topic between its slashes)
# ROS 2's largest domain id: Fast DDS puts the id into its UDP port numbers (7400 + 250 id + ...)
DOMAIN_ID_MAX = 232
ROS_NAME_TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

# sensor_msgs/PointField datatype codes
INT8, UINT8, FLOAT32 = 1, 2, 7
POINT_STEP = 32
CLOUD_FLOAT_FIELDS = ("x", "y", "z", "vx", "vy", "vz", "pressure")
TYPE_NAMES = {"fluid": 0, "wall": 1, "dummy": 2}

_SEP = "=" * 80 + "\n"
_TIME = "int32 sec\nuint32 nanosec\n"
_HEADER = "builtin_interfaces/Time stamp\nstring frame_id\n"
_POINT_FIELD = (
    "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n"
    "uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\n"
    "string name\nuint32 offset\nuint8 datatype\nuint32 count\n"
)
MSGDEFS: Mapping[str, str] = {
    POINTCLOUD2: (
        "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n"
        "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n"
        f"{_SEP}MSG: std_msgs/Header\n{_HEADER}"
        f"{_SEP}MSG: builtin_interfaces/Time\n{_TIME}"
        f"{_SEP}MSG: sensor_msgs/PointField\n{_POINT_FIELD}"
    ),
    FLOAT32_MULTI_ARRAY: (
        "std_msgs/MultiArrayLayout layout\nfloat32[] data\n"
        f"{_SEP}MSG: std_msgs/MultiArrayLayout\nstd_msgs/MultiArrayDimension[] dim\nuint32 data_offset\n"
        f"{_SEP}MSG: std_msgs/MultiArrayDimension\nstring label\nuint32 size\nuint32 stride\n"
    ),
    CLOCK: f"builtin_interfaces/Time clock\n{_SEP}MSG: builtin_interfaces/Time\n{_TIME}",
}


# -- parameters shared by the ros2 and mcap sinks ------------------------------------
class QosParams(Strict):
    """QoS of one topic: KEEP_LAST with ``depth``, VOLATILE durability."""

    reliability: Literal["reliable", "best_effort"] = "reliable"
    depth: int = Field(10, ge=1, description="KEEP_LAST history depth, messages")


class TopicQos(Strict):
    """Per-topic QoS.  A RELIABLE publisher also serves best-effort subscribers
    (RViz/Foxglove "sensor data"), the reverse is not true; clouds keep only 2 so a
    slow subscriber cannot make the publisher buffer many 10 MB samples."""

    particles: QosParams = QosParams(depth=2)
    gauges: QosParams = QosParams(depth=10)
    gauge_velocity: QosParams = QosParams(depth=10)
    discharges: QosParams = QosParams(depth=10)
    pressures: QosParams = QosParams(depth=10)
    inflows: QosParams = QosParams(depth=10)
    clock: QosParams = QosParams(depth=10)

    def of(self, topic: str) -> QosParams:
        """The QoS of a topic kind (``gauges``, ``particles``, ``clock`` or a measured field);
        both gauge velocity layers share ``gauge_velocity``."""
        return getattr(self, "gauge_velocity" if topic in VELOCITY_LAYER_FIELDS.values() else topic)


class CloudParams(SinkParams):
    """Keys shared by the sinks that write the particle cloud."""

    cloud_types: list[Literal["fluid", "wall", "dummy"]] = Field(
        default_factory=lambda: ["fluid", "wall", "dummy"], description="particle types in the cloud"
    )


class SeriesCloudParams(CloudParams):
    """Sinks that write gauges every frame and the (large) cloud less often."""

    cloud_every_s: float | None = Field(
        None, gt=0, description="simulated-time interval of the cloud, s (null: every frame of this sink)"
    )
    gauge_velocity: list[Literal["depth_mean", "surface"]] = Field(
        default_factory=list,
        description="also the plan velocity at the gauges, m/s: depth_mean (q/h) and/or surface (top 1.5 l0)",
    )

    discharge: bool = Field(False, description="also the discharge through scene.sections (m^2/s in 2D, m^3/s in 3D)")
    pressures: bool = Field(False, description="also the pressure at scene.probes (Pa)")
    inflows: bool = Field(False, description="also each of scene.inflows' discharge (m^2/s in 2D, m^3/s in 3D), "
                                             "the volume entered through it (m^2, m^3) and the depth it enters "
                                             "through (m)")

    def velocity_fields(self) -> list[str]:
        """The frame fields of the chosen ``gauge_velocity`` layers, in the given order, once each."""
        return list(dict.fromkeys(VELOCITY_LAYER_FIELDS[layer] for layer in self.gauge_velocity))

    def measured_fields(self) -> list[str]:
        """The measured frame fields (sinks/base.py) this sink writes besides the depths:
        its gauge velocities, then ``discharges``, ``pressures`` and ``inflows`` when asked for."""
        return (self.velocity_fields() + (["discharges"] if self.discharge else [])
                + (["pressures"] if self.pressures else []) + (["inflows"] if self.inflows else []))


class TopicParams(SeriesCloudParams):
    """Keys shared by the ROS 2 topic sinks (live ``ros2`` and recorded ``mcap``)."""

    topic_prefix: str = Field(
        "/mpsframe", description="topics are <prefix>/gauges, <prefix>/particles (and <prefix>/gauge_velocity ...)")
    frame_id: str = Field("world", description="header.frame_id of the cloud")
    clock: bool = Field(True, description="also publish /clock (rosgraph_msgs/Clock, simulated time)")

    @field_validator("topic_prefix")
    @classmethod
    def _a_ros_name(cls, prefix: str) -> str:
        # refused here, not when the ros2 sink opens its publishers, nor at a replay of the mcap
        if not all(ROS_NAME_TOKEN.fullmatch(token) for token in prefix.strip("/").split("/") if prefix.strip("/")):
            raise ValueError(f"'{prefix}' is not a ROS 2 topic prefix: its '/'-separated parts hold letters, digits "
                             "and '_' only, and none starts with a digit (e.g. /mpsframe or /flume/run1)")
        return prefix


def topic_names(params: TopicParams) -> dict[str, str]:
    """``{"gauges": ..., "particles": ..., "clock": ...}`` for a prefix, plus a topic
    named after each measured field asked for (gauge velocities, discharges, pressures, inflows)."""
    prefix = "/" + params.topic_prefix.strip("/")
    prefix = "" if prefix == "/" else prefix
    names = {"gauges": f"{prefix}/gauges", "particles": f"{prefix}/particles", "clock": "/clock"}
    names.update({f: f"{prefix}/{f}" for f in params.measured_fields()})
    return names


class CloudSchedule:
    """Decides whether a frame also carries the cloud (``cloud_every_s``)."""

    def __init__(self, every_s: float | None):
        self.every_s = every_s
        self._next = 0.0

    def due(self, t: float, eps: float = 1e-9) -> bool:
        if self.every_s is None:
            return True
        if t + eps >= self._next:
            while self._next <= t + eps:
                self._next += self.every_s
            return True
        return False


# -- cloud layout ---------------------------------------------------------------------
def as_xyz(a: np.ndarray) -> np.ndarray:
    """(N, D) -> (N, 3) float32; a 2D (x, vertical) pair becomes (x, vertical, 0)."""
    a = np.asarray(a)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ValueError(f"expected an (N, 2) or (N, 3) array, got shape {a.shape}")
    out = np.zeros((a.shape[0], 3), np.float32)
    out[:, : a.shape[1]] = a
    return out


def type_mask(types: np.ndarray, wanted: Sequence[str]) -> np.ndarray | None:
    """Boolean mask of the particles whose type is in ``wanted`` (None: all are)."""
    codes = sorted(TYPE_NAMES[w] for w in set(wanted))
    if codes == [0, 1, 2]:
        return None
    return np.isin(types, codes)


def select(fields: Mapping[str, np.ndarray], mask: np.ndarray | None) -> dict[str, np.ndarray]:
    """The cloud arrays (x, v, p, type) of the selected particles."""
    names = ("x", "v", "p", "type")
    if mask is None:
        return {k: fields[k] for k in names}
    return {k: fields[k][mask] for k in names}


class CloudPacker:
    """Packs x, v, p, type into the PointCloud2 byte layout, in a reused ``array('B')``.

    An ``array('B')`` is what both rclpy (one block copy, no per-element check) and
    the mcap_ros2 encoder (one ``tobytes``) take on their fast path.  The buffer is reused
    while N is unchanged; publish/encode copy it synchronously, so that is safe.
    """

    def __init__(self) -> None:
        self._buf: array.array | None = None
        self._f32: np.ndarray | None = None

    def pack(self, x: np.ndarray, v: np.ndarray, p: np.ndarray, types: np.ndarray) -> array.array:
        n, d = len(p), x.shape[1]
        if self._f32 is None or len(self._f32) != n or self._dim != d:
            self._f32 = self._u8 = None  # release the old buffer's exports
            self._buf = array.array("B", bytes(n * POINT_STEP))  # zeroed: z, vz (2D) and padding
            self._f32 = np.frombuffer(self._buf, dtype="<f4").reshape(n, POINT_STEP // 4)
            self._u8 = self._f32.view(np.uint8).reshape(n, POINT_STEP)
            self._dim = d
        # four block copies (one per quantity) beat eight per-field ones by ~1.5x
        self._f32[:, 0:d] = x
        self._f32[:, 3:3 + d] = v
        self._f32[:, 6] = p
        self._u8[:, 28] = types
        return self._buf


def point_fields() -> list[dict[str, Any]]:
    """The PointField list (as dicts) of the cloud layout."""
    out = [{"name": n, "offset": 4 * i, "datatype": FLOAT32, "count": 1} for i, n in enumerate(CLOUD_FLOAT_FIELDS)]
    out.append({"name": "type", "offset": 28, "datatype": UINT8, "count": 1})
    return out


def stamp(t: float) -> dict[str, int]:
    """Simulated time in s -> builtin_interfaces/Time fields."""
    ns = time_ns(t)
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def time_ns(t: float) -> int:
    return int(round(t * 1e9))


def cloud_dict(t: float, frame_id: str, data: array.array | bytes, width: int) -> dict[str, Any]:
    """A PointCloud2 as a plain dict (for the mcap_ros2 encoder)."""
    return {
        "header": {"stamp": stamp(t), "frame_id": frame_id},
        "height": 1,
        "width": width,
        "fields": point_fields(),
        "is_bigendian": False,
        "point_step": POINT_STEP,
        "row_step": POINT_STEP * width,
        "data": data,
        "is_dense": True,
    }


def gauge_label(names: Sequence[str]) -> str:
    return ",".join(names)


def names_layout(names: Sequence[str], size: int | None = None) -> list[dict[str, Any]]:
    """The one ``layout.dim`` entry (as a dict) of a series of ``size`` values (default: one
    per name), labelled with the names: the gauges' and the discharges' layout."""
    n = len(names) if size is None else size
    return [{"label": gauge_label(names), "size": n, "stride": n}]


def gauges_dict(values: np.ndarray, names: Sequence[str]) -> dict[str, Any]:
    """A Float32MultiArray as a plain dict: one dimension labelled with the names."""
    vals = np.asarray(values, np.float32)
    return {"layout": {"dim": names_layout(names, len(vals)), "data_offset": 0}, "data": vals.tolist()}


def velocity_layout(names: Sequence[str], n_components: int) -> list[dict[str, Any]]:
    """The two ``layout.dim`` entries (as dicts) of a (G, C) gauge velocity array."""
    return table_layout(names, VELOCITY_COMPONENTS[:n_components])


def measured_dict(field: str, values: np.ndarray, run: RunInfo) -> dict[str, Any]:
    """The Float32MultiArray dict of a measured field, in :func:`measured_layout`, row-major."""
    vals = np.asarray(values, np.float32)
    return {"layout": {"dim": measured_layout(field, run), "data_offset": 0}, "data": vals.ravel().tolist()}


def measured_layout(field: str, run: RunInfo) -> list[dict]:
    """The ``layout.dim`` entries (as dicts) of a measured field's messages: a gauge
    velocity (gauge, component), the discharges (one per section), the pressures (one
    per probe) or the inflows (inflow, discharge/volume)."""
    if field == "discharges":
        return names_layout(run.section_names)
    if field == "pressures":
        return names_layout(run.probe_names)
    if field == "inflows":
        return table_layout(run.inflow_names, INFLOW_COLUMNS)
    return velocity_layout(run.gauge_names, run.dim - 1)


def table_layout(rows: Sequence[str], columns: Sequence[str]) -> list[dict[str, Any]]:
    """The two ``layout.dim`` entries (as dicts) of a row-major (R, C) array labelled with
    its row and column names."""
    r, c = len(rows), len(columns)
    return [{"label": gauge_label(rows), "size": r, "stride": r * c},
            {"label": ",".join(columns), "size": c, "stride": c}]


def clock_dict(t: float) -> dict[str, Any]:
    return {"clock": stamp(t)}


# -- decoding (tests, export) ---------------------------------------------------------
_NP_TYPES = {1: "i1", 2: "u1", 3: "<i2", 4: "<u2", 5: "<i4", 6: "<u4", 7: "<f4", 8: "<f8"}


def decode_cloud(msg: Any) -> dict[str, np.ndarray]:
    """Fields of a decoded PointCloud2 (rclpy or mcap_ros2 object) as numpy arrays.

    Works for any little-endian cloud; missing fields are absent from the result.
    """
    n = int(msg.width) * int(msg.height)
    fields = [(f.name, _NP_TYPES[f.datatype], f.offset) for f in msg.fields if f.count == 1]
    dt = np.dtype({"names": [f[0] for f in fields], "formats": [f[1] for f in fields],
                   "offsets": [f[2] for f in fields], "itemsize": int(msg.point_step)})
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8)[: n * int(msg.point_step)]
    rec = raw.view(dt) if n else np.zeros(0, dt)
    return {name: np.array(rec[name]) for name in dt.names}


def cloud_time(msg: Any) -> float:
    """header.stamp of a decoded message in s."""
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def decode_gauge_velocity(msg: Any) -> tuple[list[str], np.ndarray]:
    """``(gauge names, (G, C) velocity in m/s)`` of a decoded gauge velocity message."""
    names, _, data = decode_table(msg)
    return names, data


def decode_table(msg: Any) -> tuple[list[str], list[str], np.ndarray]:
    """``(row names, column names, (R, C) array)`` of a decoded two-dimensional
    Float32MultiArray (:func:`table_layout`): a gauge velocity or the inflows."""
    dims = list(msg.layout.dim)
    data = np.asarray(msg.data, np.float64)
    if len(dims) != 2 or dims[0].size * dims[1].size != len(data):
        raise ValueError(f"not a (row, column) array: {len(dims)} dimensions for {len(data)} values")
    return (_labels(dims[0].label, dims[0].size), dims[1].label.split(","),
            data.reshape(dims[0].size, dims[1].size))


def gauge_names_of(msg: Any) -> list[str]:
    """Gauge (or section) names from a decoded Float32MultiArray (the label convention above)."""
    dims = list(msg.layout.dim)
    return _labels(dims[0].label if len(dims) == 1 else "", len(msg.data))


def _labels(label: str, n: int) -> list[str]:
    """The ``n`` names a dimension's comma-joined label gives; ``g0, g1, ...`` if it gives
    none or another number of them."""
    names = label.split(",") if label else []
    return names if len(names) == n else [f"g{i}" for i in range(n)]
