"""The vtk sink: every .vtp parses (xml.etree) with the right points and values; the
.pvd lists every written time, also while the run is still going."""
from __future__ import annotations

import base64
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest

from mpsframe.sinks.base import ScheduleClock, SinkHost
from mpsframe.sinks.vtk import VtkParams, VtkSink

import _synth as S

_NP = {"Float32": "<f4", "Float64": "<f8", "Int8": "i1", "UInt8": "u1", "Int64": "<i8"}


def decode(da: ET.Element, compressed: bool) -> np.ndarray:
    """A format="binary" DataArray (header_type UInt64) as numpy, by the VTK rules."""
    text = da.text.strip()
    dtype = np.dtype(_NP[da.get("type")])
    if not compressed:
        raw = base64.b64decode(text)
        nbytes = int(np.frombuffer(raw[:8], "<u8")[0])
        data = raw[8:8 + nbytes]
        assert len(data) == nbytes
    else:
        nblocks = int(np.frombuffer(base64.b64decode(text[:12])[:8], "<u8")[0])
        hlen = 8 * (3 + nblocks)
        hchars = -(-hlen // 3) * 4
        header = np.frombuffer(base64.b64decode(text[:hchars]), "<u8")
        body = base64.b64decode(text[hchars:])
        data, pos = b"", 0
        for size in header[3:3 + nblocks]:
            data += zlib.decompress(body[pos:pos + int(size)])
            pos += int(size)
    arr = np.frombuffer(data, dtype)
    ncomp = int(da.get("NumberOfComponents", "1"))
    return arr.reshape(-1, ncomp) if ncomp > 1 else arr


def read_pvd(path):
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


@pytest.mark.parametrize("dim,compression", [(2, "none"), (3, "zlib")])
def test_pvd_lists_every_time_and_vtp_values(tmp_path, dim, compression):
    n, n_frames = 3000, 5
    frames = [S.frame(i, n, dim) for i in range(n_frames)]
    sink = VtkSink(VtkParams(compression=compression, extra_fields=["n", "surface"]))
    assert {"n", "surface"} <= sink.fields_wanted()
    host = SinkHost(sink, ScheduleClock(sink.params))
    host.open(S.run_info(tmp_path, dim, n))
    for fr in frames[:3]:
        host.submit(fr)
    host.close(None)  # a run stopped early: the index is valid and complete so far
    pvd = tmp_path / "vtk" / "particles.pvd"
    assert [t for t, _ in read_pvd(pvd)] == [f.t for f in frames[:3]]

    sink2 = VtkSink(VtkParams(compression=compression, extra_fields=["n", "surface"]))
    S.drive(sink2, S.run_info(tmp_path, dim, n), frames)
    entries = read_pvd(pvd)
    assert [t for t, _ in entries] == [f.t for f in frames]
    assert not list((tmp_path / "vtk").glob("*.tmp"))
    for (t, name), fr in zip(entries, frames):
        root = ET.parse(tmp_path / "vtk" / name).getroot()
        assert root.get("type") == "PolyData" and root.get("header_type") == "UInt64"
        piece = root.find("PolyData/Piece")
        assert int(piece.get("NumberOfPoints")) == n == int(piece.get("NumberOfVerts"))
        assert float(root.find("PolyData/FieldData/DataArray").text) == t
        zc = compression == "zlib"
        want = S.expected_cloud(fr.fields)
        pts = decode(piece.find("Points/DataArray"), zc)
        np.testing.assert_array_equal(pts, np.stack([want["x"], want["y"], want["z"]], 1).astype(np.float32))
        arrays = {d.get("Name"): decode(d, zc) for d in piece.find("PointData")}
        np.testing.assert_array_equal(arrays["velocity"],
                                      np.stack([want["vx"], want["vy"], want["vz"]], 1).astype(np.float32))
        np.testing.assert_array_equal(arrays["pressure"], fr.fields["p"].astype(np.float32))
        np.testing.assert_array_equal(arrays["type"], fr.fields["type"])
        np.testing.assert_array_equal(arrays["n"], fr.fields["n"].astype(np.float32))
        np.testing.assert_array_equal(arrays["surface"], fr.fields["surface"].astype(np.uint8))
        cells = {d.get("Name"): decode(d, zc) for d in piece.find("Verts")}
        np.testing.assert_array_equal(cells["connectivity"], np.arange(n))
        np.testing.assert_array_equal(cells["offsets"], np.arange(1, n + 1))


def test_cloud_types_filter(tmp_path):
    fr = S.frame(0, 1000, 2)
    S.drive(VtkSink(VtkParams(cloud_types=["fluid"])), S.run_info(tmp_path, 2, 1000), [fr])
    piece = ET.parse(tmp_path / "vtk" / "particles_000000.vtp").getroot().find("PolyData/Piece")
    assert int(piece.get("NumberOfPoints")) == int((fr.fields["type"] == 0).sum())
