"""The scene constants every stage is built with (stages.base.BuildContext)."""
from __future__ import annotations

import dataclasses

import numpy as np

from mpsframe.config.models import Config
from mpsframe.core import lattice as lattice_constants
from mpsframe.core.kernels import kernel_id_of
from mpsframe.stages.base import BuildContext


def scene_context(cfg: Config, kernel=None) -> BuildContext:
    """The lattice constants and radii (m) of ``cfg``'s scene; with ``kernel``, the kernel's
    reference number densities and the Laplacian's lambda too."""
    n = cfg.numerics
    l0 = n.l0
    ctx = BuildContext(
        dim=cfg.scene.dimension,
        l0=l0,
        rho=cfg.physics.rho,
        nu=cfg.physics.nu,
        gravity=np.asarray(cfg.physics.gravity, float),
        re_n=n.re_number_density * l0,
        re_grad=n.re_gradient * l0,
        re_lap=n.re_laplacian * l0,
    )
    if kernel is None:
        return ctx
    d = ctx.dim
    return dataclasses.replace(
        ctx,
        kernel=kernel,
        kernel_id=kernel_id_of(kernel),
        n0=lattice_constants.number_density0(d, l0, ctx.re_n, kernel),
        n0_grad=lattice_constants.number_density0(d, l0, ctx.re_grad, kernel),
        n0_lap=lattice_constants.number_density0(d, l0, ctx.re_lap, kernel),
        lam=lattice_constants.laplacian_lambda(d, l0, ctx.re_lap, kernel),
    )
