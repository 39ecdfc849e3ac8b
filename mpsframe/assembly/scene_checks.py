"""What a scene's geometry must give before anything is built, checked on the config
alone: every solid reaches the domain, the fluid boxes hold particles outside the solids,
and every probe and gauge can see water.  Each refusal is one paragraph naming the key
(a coordinate in mm for m, or in another frame, is the usual cause); ``resolve`` runs
them with the other checks."""
from __future__ import annotations

import numpy as np

from mpsframe.assembly.memory import fluid_lattice_count
from mpsframe.config import ConfigError
from mpsframe.config.loader import LineMap, format_location
from mpsframe.config.models import Config
from mpsframe.geometry.lattice import any_site_outside_solids, layers_held
from mpsframe.geometry.sdf import scene_distance, solid_bounds


# a lattice this large, this empty, is a domain in the wrong unit: the build visits every
# site, at SITES_PER_S measured for a 2D tank on the 2-core development machine (fewer
# around 3D solids), so at least a few minutes of building nothing
SITES_REFUSED = 1e9
FLUID_SHARE_REFUSED = 0.01
SITES_PER_S = 5e6


def check_scene_geometry(cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError for the first of the geometry's problems below, in this order."""
    _check_the_domain_is_not_mostly_empty(cfg, lines, source)
    _check_solids_reach_the_domain(cfg, lines, source)
    _check_the_scene_has_water(cfg, lines, source)
    _check_probes_reach_the_water(cfg, lines, source)
    _check_gauges_see_the_water(cfg, lines, source)


def _check_the_domain_is_not_mostly_empty(cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError for a domain whose lattice (with its wall layers) holds more than
    SITES_REFUSED sites and the fluid (its blocks, and what the inflows bring by the end)
    less than FLUID_SHARE_REFUSED of them: a domain given in mm beside a tank in m.  The
    build visits every site before the first step, and sat in it (32 min for 9.6e9
    sites) saying only that it was still starting."""
    n, domain, run = cfg.numerics, cfg.scene.domain, cfg.run
    margin = (n.wall_layers + n.dummy_layers) * n.l0
    sites = float(np.prod([(hi - lo + 2 * margin) / n.l0 + 1 for lo, hi in zip(domain.min, domain.max)]))
    faces = [(f, float(np.prod(np.subtract(f.max, f.min)))) for f in cfg.scene.inflows]  # the faces as given
    fed = sum(f.volume_by(run.end_time, area) - f.volume_by(run.start_time, area) for f, area in faces)
    fluid = fluid_lattice_count(cfg.scene, n.l0) + fed / n.l0 ** cfg.scene.dimension
    if sites <= SITES_REFUSED or fluid >= FLUID_SHARE_REFUSED * sites:
        return
    extent = " x ".join(f"{hi - lo:g}" for lo, hi in zip(domain.min, domain.max))
    raise ConfigError(
        f"invalid config: {format_location(('scene', 'domain'), lines, source)}: the domain, {extent} m, holds "
        f"{sites:.3g} lattice sites at l0 = {n.l0:g} m, and the fluid fills {100 * fluid / sites:.2g} % of them; "
        f"the build visits every site before the first step (at least {sites / SITES_PER_S / 60:.0f} min at the "
        f"{SITES_PER_S:.0e} sites a second of a 2D tank on 2 cores). Give the domain in m, as the rest of the "
        "scene (a domain in mm beside a tank in m, say), or close around the water.")


def _check_solids_reach_the_domain(cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError for a solid that lies wholly beyond the domain and its wall layers (a
    position in mm for m, a sign slip): it would build no wall particle and the water
    would run where the wall was meant to stand."""
    n, domain = cfg.numerics, cfg.scene.domain
    margin = (n.wall_layers + n.dummy_layers) * n.l0  # the lattice's reach beyond the domain
    for k, solid in enumerate(cfg.scene.solids):
        lo, hi = solid_bounds(solid, cfg.scene.dimension)
        for c, (a, b, d_lo, d_hi) in enumerate(zip(lo, hi, domain.min, domain.max)):
            if b <= d_lo - margin or a >= d_hi + margin:
                raise ConfigError(
                    f"invalid config: {format_location(('scene', 'solids', k), lines, source)}: the {solid.type} "
                    f"spans [{a:g}, {b:g}] m along {'xyz'[c]}, wholly beyond the domain [{d_lo:g}, {d_hi:g}] and its "
                    f"{margin:g} m of wall layers, so it would build no wall particle (the coordinates are in m).")


def _check_the_scene_has_water(cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError where the fluid boxes would build no particle and no inflow feeds the
    scene, so that the run would step its walls alone: no box holds a lattice site at l0
    (a depth typed in mm for m, an l0 larger than the water), or every site lies inside
    a solid, where the build takes the fluid out (a box placed in the wall)."""
    l0, fluid = cfg.numerics.l0, cfg.scene.fluid
    if cfg.scene.inflows or not fluid:
        return
    where = format_location(("scene", "fluid"), lines, source)
    if not any(min(layers_held(b, l0)) > 0 for b in fluid):
        boxes = "; ".join(f"fluid[{k}] is {' x '.join(f'{hi - lo:g}' for lo, hi in zip(b.min, b.max))} m"
                          for k, b in enumerate(fluid))
        raise ConfigError(
            f"invalid config: {where}: no fluid box holds a particle at l0 = {l0:g} m ({boxes}), so the run would "
            "have no water. The lattice puts a particle at each centre (k + 1/2) l0 inside a box: give each box at "
            "least l0 in every extent (the coordinates are in m), or a smaller numerics.l0.")
    if not any(any_site_outside_solids(cfg.scene.solids, b.min, b.max, l0) for b in fluid):
        raise ConfigError(
            f"invalid config: {where}: every lattice site of the fluid box{'es' if len(fluid) > 1 else ''} lies "
            "inside scene.solids, where the build takes the fluid out, so the run would have no water. Move the "
            "fluid out of the solids (the coordinates are in m) or the solid off the water.")


def _check_probes_reach_the_water(cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError for a probe that stands deeper inside a solid than its radius: no fluid
    particle can come within it, and its series would read nothing for the whole run
    (a sensor meant flush with a wall's face, placed by the wall's far side)."""
    scene, l0 = cfg.scene, cfg.numerics.l0
    if not scene.probes or not scene.solids:
        return
    radius = scene.probe_radius * l0
    depth = -scene_distance(scene.solids, np.array([p.position for p in scene.probes], float))
    for k, (probe, d) in enumerate(zip(scene.probes, depth)):
        if d > radius:
            raise ConfigError(
                f"invalid config: {format_location(('scene', 'probes', k), lines, source)}: probe '{probe.name}' at "
                f"{list(probe.position)} stands {d:.3g} m inside a solid, deeper than its radius {radius:g} m "
                f"(scene.probe_radius = {scene.probe_radius:g} l0), so no fluid particle can come within it; put it "
                "on the wall's face (a sensor flush with the wall) or in the water.")


def _check_gauges_see_the_water(cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError for a gauge or section whose window is solid over the whole height of
    the domain (set inside a building or a wall, or in another frame's coordinates): no
    water can pass there, and its series would read 0 for the whole run."""
    scene, l0 = cfg.scene, cfg.numerics.l0
    if not scene.solids:
        return
    sites = [("gauges", k, f"gauge '{g.name}' at {list(g.position)}", [g.position], scene.gauge_window)
             for k, g in enumerate(scene.gauges)]
    for k, sec in enumerate(scene.sections):
        ends = [sec.position] if sec.position is not None else [sec.start, sec.end]
        where = f"at {list(sec.position)}" if sec.position is not None else f"from {list(sec.start)} to {list(sec.end)}"
        sites.append(("sections", k, f"section '{sec.name}' {where}", ends, scene.section_window))
    for key, k, named, ends, window in sites:
        if _window_is_solid(scene, l0, ends, window * l0):
            raise ConfigError(
                f"invalid config: {format_location(('scene', key, k), lines, source)}: {named} stands inside the "
                f"solids over the domain's whole height, across its window of {window * l0:g} m, so no water can "
                "pass there and its series would read 0 for the whole run; check its coordinates (m, in the "
                "scene's frame).")


def _window_is_solid(scene, l0: float, ends: list, w: float, coarse: int = 64) -> bool:
    """Whether every point within ``w`` (m, a square window) of the plan point or segment
    ``ends`` is inside the solids, from the domain's floor to its top, sampled at l0/2:
    first at most ``coarse`` samples along each of the segment and the height (a window
    that sees water is told at once), then all of them, a height at a time."""
    plan_axes = scene.dimension - 1
    a, b = np.asarray(ends[0], float), np.asarray(ends[-1], float)
    fine_along = max(2, int(np.linalg.norm(b - a) / (0.5 * l0)) + 1)
    heights = np.arange(scene.domain.min[-1] + 0.25 * l0, scene.domain.max[-1], 0.5 * l0)
    offsets = np.array(np.meshgrid(*[[-w, 0.0, w]] * plan_axes, indexing="ij")).reshape(plan_axes, -1).T

    def solid(n_along: int, zs: np.ndarray) -> bool:
        centres = a + np.linspace(0.0, 1.0, n_along)[:, None] * (b - a)
        plan = (centres[:, None, :] + offsets[None, :, :]).reshape(-1, plan_axes)
        points = np.column_stack([np.repeat(plan, len(zs), axis=0), np.tile(zs, len(plan))])
        return bool(np.all(scene_distance(scene.solids, points) <= 0))

    step = max(1, len(heights) // coarse)
    if not solid(min(fine_along, coarse), heights[::step]):
        return False
    return all(solid(fine_along, heights[k:k + 1]) for k in range(len(heights)))
