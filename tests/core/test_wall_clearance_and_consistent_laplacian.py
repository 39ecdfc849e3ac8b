"""The wall clearance (core/boundary.py) and the first-order-consistent PPE Laplacian
(core/ppe.py assemble_ppe_corrected)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mpsframe.core.boundary import enforce_wall_clearance
from mpsframe.core.lattice import laplacian_lambda, number_density0
from mpsframe.core.neighbours import build_neighbour_list
from mpsframe.core.kernels import kernel_id_of
from mpsframe.core.ppe import assemble_ppe_corrected, number_unknowns
from mpsframe.stages.kernel.singularity_free import singularity_free_weight as W

L0 = 0.1


def floor_scene(nx=12, nz=8, layers=4):
    """Fluid on a floor at z = 0: fluid rows at (k + 1/2) l0, walls below."""
    xs = (np.arange(nx) + 0.5) * L0
    fluid = np.array([(x, (k + 0.5) * L0) for x in xs for k in range(nz)])
    wall = np.array([(x, -(k + 0.5) * L0) for x in xs for k in range(layers)])
    x = np.vstack([fluid, wall])
    ptype = np.r_[np.zeros(len(fluid), np.int8), np.ones(len(wall), np.int8)]
    normal = np.zeros_like(x)
    normal[ptype == 1, 1] = 1.0
    depth = np.where(ptype == 1, -x[:, 1], 0.0)
    return x, ptype, normal, depth


def test_clearance_pushes_a_sunk_particle_out_and_stops_it():
    x, ptype, normal, depth = floor_scene()
    v = np.zeros_like(x)
    i = 5 * 8  # a bottom-row fluid particle
    x[i, 1] = 0.1 * L0  # sunk to 0.1 l0 above the floor
    v[i] = (0.3, -1.0)
    start, index = build_neighbour_list(x, 2.5 * L0)
    enforce_wall_clearance(x, v, ptype, normal, depth, start, index, 0.3 * L0, 2 * L0, 0.5 * L0)
    assert math.isclose(x[i, 1], 0.3 * L0, rel_tol=1e-12)
    assert v[i, 1] == 0.0 and v[i, 0] == 0.3  # only the velocity into the wall is removed
    # a particle at the resting distance is left alone
    j = 3 * 8
    assert x[j, 1] == 0.5 * L0


@pytest.mark.parametrize("dim", [2, 3])
def test_clearance_does_not_extend_a_face_past_its_edge(dim):
    """Beside the convex edge of a wall (the end of a dam wall at its gate), a particle
    that is in the open but close to the plane of the wall's face is left alone; one in
    front of the face is kept clear of it.  (Taking each wall particle's plane as
    unbounded, the first was held at 0.3 l0 from a face it was 2 l0 beside, its velocity
    through the gate removed: in the building case the held water piled up at the gate's
    edge until one particle left at 100 m/s.)"""
    from mpsframe.config.models import Scene
    from mpsframe.geometry.lattice import build_particles
    from mpsframe.core.boundary import wall_patch_radius

    l0 = 0.05
    # a wall block x in [0.5, 1] above the height 0.54: its face x = 0.5 ends at an edge,
    # and its first wall particles stand 0.7 l0 above the edge (the lattice is not aligned
    # with it, as at the building's gate)
    lo, hi = [0.5] + [0.0] * (dim - 2) + [0.54], [1.0] + [0.4] * (dim - 2) + [1.0]
    scene = Scene.model_validate({"dimension": dim, "domain": {"min": [0.0] * dim, "max": [1.0] + [0.4] * (dim - 2) + [1.0]},
                                  "fluid": [{"min": [0.0] * dim, "max": [0.1] * dim}],
                                  "solids": [{"type": "box", "min": lo, "max": hi}]})
    walls = build_particles(scene, l0, 2, 0)
    w = walls.type != 0
    mid = [0.2] * (dim - 2)
    beside = np.array([0.495] + mid + [0.5])  # in the open, 0.1 l0 from the face's plane, 0.8 l0 below its edge
    front = np.array([0.495] + mid + [0.75])   # 0.1 l0 in front of the face
    x = np.vstack([beside, front, walls.x[w]])
    ptype = np.r_[np.zeros(2, np.int8), walls.type[w]]
    normal = np.vstack([np.zeros((2, dim)), walls.normal[w]])
    depth = np.r_[0.0, 0.0, walls.depth[w]]
    v = np.zeros_like(x)
    v[:2, 0] = 1.0  # towards +x: through the "gate" below the edge, into the face above it
    start, index = build_neighbour_list(x, 2.5 * l0)
    enforce_wall_clearance(x, v, ptype, normal, depth, start, index, 0.3 * l0, 2 * l0, wall_patch_radius(l0, dim))
    assert np.array_equal(x[0], beside) and v[0, 0] == 1.0
    assert math.isclose(x[1, 0], 0.5 - 0.3 * l0, abs_tol=1e-12) and v[1, 0] == 0.0


def test_corrected_laplacian_is_exact_for_linear_fields_on_a_jittered_lattice():
    x, ptype, normal, depth = floor_scene()
    rng = np.random.default_rng(3)
    fluid = ptype == 0
    x[fluid] += rng.uniform(-0.15, 0.15, size=(fluid.sum(), 2)) * L0
    v = np.zeros_like(x)
    v[fluid] = (0.0, -9.8)  # V* = g dt of fluid at rest (dt = 1 s below)
    re, rg = 3.1 * L0, 2.1 * L0
    n0 = number_density0(2, L0, re, W)
    lam = laplacian_lambda(2, L0, re, W)
    c = 4 / (n0 * lam)
    cg = 2 / number_density0(2, L0, rg, W)
    surface = np.zeros(len(x), bool)  # no Dirichlet rows: every fluid particle is a row
    row_of = np.empty(len(x), np.int64)
    rows, por = number_unknowns(ptype, surface, row_of)
    start, index = build_neighbour_list(x, re + 1e-9)
    g = np.array([0.0, -9.8])
    # at rest the wall model gives P_j - P_i = rho g.r_ij, so the hydrostatic field
    # P = rho g.x is linear across fluid and walls alike
    p_lin = x @ (1000.0 * g)
    source = np.zeros(len(x))
    indptr, ind, data, rhs = assemble_ppe_corrected(x, v, ptype, normal, row_of, por, start, index, kernel_id_of(W), W, re, c, rg, cg,
                                                    0.0, source, 1000.0, g, 1.0, n0, False)
    import scipy.sparse as sp

    A = sp.csr_matrix((data, ind, indptr), shape=(rows, rows))
    resid = A @ p_lin[por] - rhs
    scale = np.abs(data).max() * np.abs(p_lin).max()
    assert np.abs(resid).max() < 1e-10 * scale, np.abs(resid).max() / scale
    # the plain eq. (6) is not exact on the same jittered lattice (so the check can fail)
    from mpsframe.core.ppe import assemble_ppe

    indptr, ind, data, rhs = assemble_ppe(x, v, ptype, normal, row_of, por, start, index, kernel_id_of(W), W, re, c, 0.0, source,
                                          1000.0, g, 1.0, n0)
    A = sp.csr_matrix((data, ind, indptr), shape=(rows, rows))
    assert np.abs(A @ p_lin[por] - rhs).max() > 1e-4 * scale


def _block_3d_with_surface(seed=5):
    """A jittered 3D block on a floor of walls, its top layer a free surface (P = 0)."""
    nx, nz, layers = 7, 6, 2
    ks = np.arange(nx)
    fluid = np.array([((a + 0.5) * L0, (b + 0.5) * L0, (k + 0.5) * L0) for a in ks for b in ks for k in range(nz)])
    wall = np.array([((a + 0.5) * L0, (b + 0.5) * L0, -(k + 0.5) * L0) for a in ks for b in ks for k in range(layers)])
    x = np.vstack([fluid, wall])
    ptype = np.r_[np.zeros(len(fluid), np.int8), np.ones(len(wall), np.int8)]
    normal = np.zeros_like(x)
    normal[ptype == 1, 2] = 1.0
    rng = np.random.default_rng(seed)
    x[ptype == 0] += rng.uniform(-0.15, 0.15, size=((ptype == 0).sum(), 3)) * L0
    surface = (ptype == 0) & (x[:, 2] > (nz - 1) * L0)
    return x, ptype, normal, surface


def _corrected_rows(limited):
    x, ptype, normal, surface = _block_3d_with_surface()
    re = rg = 2.1 * L0
    n0 = number_density0(3, L0, re, W)
    c = 6 / (n0 * laplacian_lambda(3, L0, re, W))
    row_of = np.empty(len(x), np.int64)
    rows, por = number_unknowns(ptype, surface, row_of)
    start, index = build_neighbour_list(x, re + 1e-9)
    v = np.zeros_like(x)
    indptr, ind, data, rhs = assemble_ppe_corrected(x, v, ptype, normal, row_of, por, start, index, kernel_id_of(W), W, re, c, rg,
                                                    3 / n0, 0.0, np.zeros(len(x)), 1000.0, np.array([0.0, 0.0, -9.8]), 1.0, n0, limited)
    import scipy.sparse as sp

    return sp.csr_matrix((data, ind, indptr), shape=(rows, rows))


def test_limited_correction_leaves_no_coupling_negative_and_keeps_the_rest():
    full = _corrected_rows(False)
    limited = _corrected_rows(True)
    import scipy.sparse as sp

    off_full = (full - sp.diags(full.diagonal())).tocoo()
    off_limited = limited - sp.diags(limited.diagonal())
    # below the free surface the full correction turns couplings negative (off-diagonals > 0)
    bad_rows = np.unique(off_full.row[off_full.data > 0])
    assert bad_rows.size > 0
    assert off_limited.data.max() <= 1e-12 * abs(full).max()  # (theta = a/c leaves a - theta c at rounding)
    assert limited.diagonal().min() > 0.0
    # a row without a negative coupling is left exactly as the full correction made it
    ok = np.setdiff1d(np.arange(full.shape[0]), bad_rows)
    assert ok.size > 0
    d = (full - limited)[ok]
    assert abs(d).max() < 1e-12 * abs(full).max()
