"""``vtk`` sink: one XML PolyData file (.vtp) per output time, plus a .pvd index.

Written with numpy only (no vtk package), for ParaView/VisIt.  Files:
``<run_dir>/vtk/particles_000000.vtp`` ... and ``<run_dir>/vtk/particles.pvd``, whose
``timestep`` attributes are the simulated times in s.  Each .vtp holds the points
(float32, 2D runs as (x, vertical, 0) like every sink), one vertex cell per point so
they render, the point data ``velocity`` (3 components, m/s), ``pressure`` (Pa),
``type`` (Int8: 0 fluid, 1 wall, 2 dummy) and optionally ``n`` / ``surface``, and the
time as field data ``TimeValue``.

Arrays are inline ``format="binary"`` (base64 of a UInt64 byte count + the data, or
vtkZLibDataCompressor blocks), so the files stay well-formed XML.  Every file is
written to a temporary name and renamed, and the .pvd is rewritten after each frame,
so a stopped run leaves a valid index of complete files.  Never drops (``block``).
"""
from __future__ import annotations

import base64
import zlib
from pathlib import Path
from typing import Any, ClassVar, Literal, Mapping
from xml.sax.saxutils import quoteattr

import numpy as np
from pydantic import Field

from mpsframe.sinks import ros_messages as rm
from mpsframe.atomic_files import write_text_atomic
from mpsframe.config.models import NAME_PATTERN
from mpsframe.sinks.base import Frame, RunInfo, Sink
from mpsframe.sinks.registry import SINKS

_VTK_TYPES = {np.dtype("float32"): "Float32", np.dtype("float64"): "Float64", np.dtype("int8"): "Int8",
              np.dtype("uint8"): "UInt8", np.dtype("int64"): "Int64"}
_BLOCK = 1 << 15


def encode_array(a: np.ndarray, compress: bool) -> str:
    """The text of a ``format="binary"`` DataArray (header_type UInt64)."""
    raw = np.ascontiguousarray(a).astype(a.dtype.newbyteorder("<"), copy=False).tobytes()
    if not compress:
        return base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")
    blocks = [zlib.compress(raw[i:i + _BLOCK], 1) for i in range(0, len(raw), _BLOCK)] or [b""]
    last = len(raw) - (len(blocks) - 1) * _BLOCK if raw else 0
    header = np.array([len(blocks), _BLOCK, last, *map(len, blocks)], "<u8")
    return base64.b64encode(header.tobytes()).decode("ascii") + base64.b64encode(b"".join(blocks)).decode("ascii")


def _data_array(name: str | None, a: np.ndarray, compress: bool, ncomp: int = 1) -> str:
    attrs = f'type="{_VTK_TYPES[a.dtype]}"'
    if name:
        attrs += f" Name={quoteattr(name)}"
    if ncomp > 1:
        attrs += f' NumberOfComponents="{ncomp}"'
    return f'<DataArray {attrs} format="binary">{encode_array(a, compress)}</DataArray>\n'


class VtkParams(rm.CloudParams):
    """Keys of the ``vtk`` sink."""

    # particles are all it writes: none made a data set of empty files a frame
    cloud_types: list[Literal["fluid", "wall", "dummy"]] = Field(
        default_factory=lambda: ["fluid", "wall", "dummy"], min_length=1, description="particle types in the cloud"
    )
    directory: str = Field("vtk", description="folder, relative to the run directory")
    basename: str = Field("particles", min_length=1, pattern=NAME_PATTERN,
                          description="<basename>_NNNNNN.vtp and <basename>.pvd (letters, digits, '_', '-', '.')")
    extra_fields: list[Literal["n", "surface"]] = Field(
        default_factory=list, description="also write number density n and the free-surface flag"
    )
    compression: Literal["none", "zlib"] = Field("none", description="inline data compression")


@SINKS.register
class VtkSink(Sink):
    """ParaView files: a .vtp per output time and a .pvd time index."""

    name: ClassVar[str] = "vtk"
    Params: ClassVar[type] = VtkParams
    wants: ClassVar[frozenset[str]] = frozenset({"x", "v", "p", "type"})
    path_keys: ClassVar[tuple[str, ...]] = ("directory",)

    def __init__(self, params: VtkParams):
        super().__init__(params)
        self.dir: Path | None = None
        self.entries: list[tuple[float, str]] = []
        self._cells: tuple[int, str] | None = None

    def fields_wanted(self) -> frozenset[str]:
        return self.wants | set(self.params.extra_fields)

    def open(self, run: RunInfo) -> None:
        self.dir = Path(run.run_dir) / self.params.directory
        self.dir.mkdir(parents=True, exist_ok=True)
        self.pvd = self.dir / f"{self.params.basename}.pvd"
        if run.resumed_at is not None and self.pvd.is_file():  # continue the collection
            self.entries = [(t, f) for t, f in read_pvd_entries(self.pvd) if t <= run.resumed_at]
        self._write_pvd()

    def _verts(self, n: int, compress: bool) -> str:
        """Connectivity/offsets of N vertex cells (cached: they only depend on N)."""
        if self._cells is None or self._cells[0] != n:
            text = (_data_array("connectivity", np.arange(n, dtype=np.int64), compress)
                    + _data_array("offsets", np.arange(1, n + 1, dtype=np.int64), compress))
            self._cells = (n, text)
        return self._cells[1]

    def vtp_text(self, t: float, fields: Mapping[str, np.ndarray]) -> str:
        """The XML of one frame."""
        zc = self.params.compression == "zlib"
        mask = rm.type_mask(fields["type"], self.params.cloud_types)
        sel = {k: (fields[k] if mask is None else fields[k][mask])
               for k in ("x", "v", "p", "type", *self.params.extra_fields) if k in fields}
        n = len(sel["p"])
        pdata = [
            _data_array("velocity", rm.as_xyz(sel["v"]), zc, 3),
            _data_array("pressure", np.asarray(sel["p"], np.float32), zc),
            _data_array("type", np.asarray(sel["type"], np.int8), zc),
        ]
        if "n" in sel:
            pdata.append(_data_array("n", np.asarray(sel["n"], np.float32), zc))
        if "surface" in sel:
            pdata.append(_data_array("surface", np.asarray(sel["surface"], np.uint8), zc))
        comp = ' compressor="vtkZLibDataCompressor"' if zc else ""
        return (
            '<?xml version="1.0"?>\n'
            f'<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64"{comp}>\n'
            "<PolyData>\n"
            '<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">'
            f"{float(t)!r}</DataArray></FieldData>\n"
            f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="0">\n'
            '<PointData Scalars="pressure" Vectors="velocity">\n' + "".join(pdata) + "</PointData>\n"
            "<Points>\n" + _data_array(None, rm.as_xyz(sel["x"]), zc, 3) + "</Points>\n"
            "<Verts>\n" + self._verts(n, zc) + "</Verts>\n"
            "</Piece>\n</PolyData>\n</VTKFile>\n"
        )

    def write(self, frame: Frame) -> None:
        name = f"{self.params.basename}_{len(self.entries):06d}.vtp"
        write_text_atomic(self.dir / name, self.vtp_text(frame.t, frame.fields))
        self.entries.append((float(frame.t), name))
        self._write_pvd()

    def _write_pvd(self) -> None:
        rows = "".join(f'<DataSet timestep="{float(t)!r}" group="" part="0" file={quoteattr(f)}/>\n'
                       for t, f in self.entries)
        write_text_atomic(self.pvd, '<?xml version="1.0"?>\n'
                     '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
                     f"<Collection>\n{rows}</Collection>\n</VTKFile>\n")

    def close(self, summary: Mapping[str, Any] | None) -> None:
        if self.dir is not None:
            self._write_pvd()

    def describe_outputs(self) -> list[str]:
        return [str(self.pvd)] if self.dir else []


def read_pvd_entries(path: Path) -> list[tuple[float, str]]:
    """(time in s, file) of every data set a .pvd collection lists."""
    import xml.etree.ElementTree as ET

    return [(float(d.get("timestep")), d.get("file")) for d in ET.parse(path).getroot().iter("DataSet")]
