"""The reference path (DESIGN §3): the same operators run as plain Python under
NUMBA_DISABLE_JIT=1 give the compiled results.  A subprocess evaluates
``lattice_helpers.reference_case`` — neighbour list, number density, Laplacian,
divergence, asymmetry, every registered gradient stage and the PPE assembly, for every
registered kernel in 2D and 3D, on a tiny jittered block on a wall floor — without JIT;
this process evaluates it compiled."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lattice_helpers as H

TESTS = Path(H.__file__).resolve().parent
KERNELS = H.names("kernel")
GRADIENTS = H.names("gradient")


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("refpath") / "nojit.npz"
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")]))
    code = ("import numba.core.config as c; assert c.DISABLE_JIT, 'JIT still on'\n"
            "import lattice_helpers as H\n"
            "from mpsframe.core.operators import compute_number_density as f\n"
            "assert not hasattr(f, 'signatures'), 'compiled dispatcher under NUMBA_DISABLE_JIT'\n"
            f"H.save_reference_cases({str(out)!r}, {KERNELS!r}, {GRADIENTS!r})\n")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return dict(np.load(out))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", KERNELS)
def test_no_jit_matches_jit(reference, kernel, dim):
    jit = H.reference_case(kernel, dim, GRADIENTS)
    for key, val in jit.items():
        ref = reference[f"{kernel}/{dim}/{key}"]
        assert ref.shape == val.shape, key
        if val.dtype.kind in "iu":
            assert np.array_equal(ref, val), key
        else:
            scale = max(np.abs(val).max(), 1e-300)
            assert np.abs(ref - val).max() <= 1e-12 * scale, (key, np.abs(ref - val).max(), scale)
    assert np.abs(jit["n"]).max() > 0 and all(np.abs(jit[f"grad_{g}"]).max() > 0 for g in GRADIENTS)
