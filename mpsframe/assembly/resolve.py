"""Second validation phase: pick each stage and sink by name and check its parameters.

The first phase (``mpsframe.config``) validated the outer structure; here each
``{type: name, ...}`` is looked up in its registry (after loading the scene's plugin
files) and its remaining keys are validated against that implementation's ``Params``.
Errors carry the YAML path and line of the offending key.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

import yaml
from pydantic import ValidationError

from mpsframe.assembly import rundir
from mpsframe.assembly.context import scene_context
from mpsframe.assembly.implied_sinks import IMPLIED_FOR, implied_sinks
from mpsframe.assembly.memory import fluid_lattice_count, fluid_minimum_mib, fluid_state_mib, memory_for_this_run_mib
from mpsframe.assembly.scene_checks import check_scene_geometry
from mpsframe.config import ConfigError, load_config
from mpsframe.config.loader import LineMap, explain_validation_error, format_location
from mpsframe.config.models import Config, downward_g
from mpsframe.geometry.inflow import build_inflow_buffers
from mpsframe.registry import RegistryError, load_plugin_file
from mpsframe.sinks.base import GAUGE_FIELDS, INFLOW_FIELDS, PROBE_FIELDS, SECTION_FIELDS, Sink
from mpsframe.sinks.registry import SINKS
from mpsframe.stages.base import Stage
from mpsframe.stages.kernel.properties import compiled_problem, weight_problem
from mpsframe.stages.registry import REGISTRIES, STAGE_KINDS


@dataclass
class Resolved:
    """A validated scene with its stages and sinks instantiated."""

    config: Config
    stages: dict[str, Stage]
    sinks: list[Sink]
    source: Path | None = None

    def as_dict(self) -> dict[str, Any]:
        """The fully resolved config (defaults filled in), as plain data."""
        data = self.config.model_dump(mode="json")
        for kind, stage in self.stages.items():
            data["numerics"]["stages"][kind] = {"type": stage.name, **stage.params.model_dump(mode="json")}
        data["outputs"] = [{"type": s.name, **s.params.model_dump(mode="json", exclude_none=True)} for s in self.sinks]
        if self.source is not None:  # plugin files stay loadable from the run directory
            base = Path(self.source).resolve().parent
            data["plugins"] = [str(base / f) if not Path(f).is_absolute() else f for f in data.get("plugins", [])]
        return data

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.as_dict(), sort_keys=False)


def load_plugins(cfg: Config, base_dir: Path, lines: LineMap, source: str) -> None:
    for k, entry in enumerate(cfg.plugins):
        path = Path(entry)
        if not path.is_absolute():
            path = base_dir / path
        try:
            load_plugin_file(path)
        except RegistryError as exc:
            raise ConfigError(f"invalid config: {format_location(('plugins', k), lines, source)}: {exc}.") from None


def _unknown_parameter_hint(err: ValidationError, impl, loc: tuple, retyped: frozenset) -> str:
    """For an unknown key in a stage's section: the parameters that stage has, and, when
    ``--set`` changed the section's ``type`` (the old type's parameters stay behind), the
    override that replaces the whole section instead."""
    if not any(e["type"] == "extra_forbidden" for e in err.errors()):
        return ""
    names = ", ".join(impl.Params.model_fields) or "none"
    hint = f" The {impl.kind} '{impl.name}' takes: {names}."
    dotted = ".".join(str(p) for p in loc)
    if dotted in retyped:
        hint += (f" --set {dotted}.type= keeps the section's other keys; to switch the stage, give the "
                 f"whole section: --set \"{dotted}={{type: {impl.name}}}\".")
    return hint


def _instantiate(registry, choice, loc: tuple, lines: LineMap, source: str, retyped: frozenset = frozenset()):
    try:
        impl = registry.get(choice.type)
    except RegistryError as exc:
        raise ConfigError(f"invalid config: {format_location(loc + ('type',), lines, source)}: {exc}.") from None
    try:
        params = impl.Params.model_validate(choice.params())
    except ValidationError as err:
        raise ConfigError(explain_validation_error(err, lines, source, prefix=loc, model=impl.Params)
                          + _unknown_parameter_hint(err, impl, loc, retyped)) from None
    return impl(params)


def _check_inflows_fit(cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError for an inflow whose face holds no lattice point outside the solids at
    this l0, or whose face is closer than l0 to the domain's end behind it: the fluid
    that has just crossed the face may stand up to half a spacing behind it."""
    n = cfg.numerics
    g = [float(c) for c in cfg.physics.gravity]
    for k, f in enumerate(cfg.scene.inflows):
        if f.entry == "critical" and downward_g(g) is None:
            raise ConfigError(f"invalid config: {format_location(('scene', 'inflows', k, 'entry'), lines, source)}: "
                              f"inflow '{f.name}' enters at its critical depth, which needs gravity along the last "
                              f"axis, pointing down (physics.gravity is {g}); use entry 'face'.")
    buffers = build_inflow_buffers(cfg.scene, n.l0, n.wall_layers, n.dummy_layers, n.wall_clearance * n.l0, downward_g(g))
    dom = cfg.scene.domain
    for k, (f, b) in enumerate(zip(cfg.scene.inflows, buffers)):
        where = format_location(("scene", "inflows", k), lines, source)
        if not b.per_layer:
            raise ConfigError(f"invalid config: {where}: the face of inflow '{f.name}' holds no lattice point "
                              f"outside the solids at l0 = {n.l0:g} m; widen its min/max or lower numerics.l0.")
        behind = f.at - dom.min[f.axis] if f.sign > 0 else dom.max[f.axis] - f.at
        if behind < n.l0 * (1 - 1e-9):
            bound = "min" if f.sign > 0 else "max"
            raise ConfigError(f"invalid config: {where}: inflow '{f.name}' at {f.at:g} m is {behind:g} m from "
                              f"scene.domain.{bound} behind it; the fluid that enters needs at least l0 = {n.l0:g} m "
                              f"there (move the domain's {'xyz'[f.axis]} {bound} back).")


def _check_lattice_fits(cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError where numerics.l0 gives more fluid particles than this machine can hold
    (l0 = 1e-9 typed for 1e-3, or 0.002 for 0.02): refused before the lattice is generated,
    which would otherwise take minutes to hours and then run out of memory."""
    have = memory_for_this_run_mib()
    if have is None:
        return
    l0 = cfg.numerics.l0
    state = fluid_state_mib(cfg.scene, l0)
    need, what = fluid_minimum_mib(cfg), "whose state, neighbour lists and pressure equation take at least"
    if state > have:  # the plainer number, where it is enough
        need, what = state, "whose positions, velocities and pressures alone take about"
    if need > have:
        raise ConfigError(
            f"invalid config: {format_location(('numerics', 'l0'), lines, source)}: l0 = {l0:g} m fills the "
            f"fluid blocks with about {fluid_lattice_count(cfg.scene, l0):.3g} particles, {what} "
            f"{need / 1024:.3g} GiB, more than the {have / 1024:.1f} GiB this machine has available; numerics.l0 "
            "is in m (the shipped configs use 0.005 to 0.06), and the particles go as l0^-D."
        )


def _check_the_kernel(kernel: Stage, cfg: Config, lines: LineMap, source: str) -> None:
    """ConfigError where the kernel stage's weight is not an MPS kernel (a plugin's, say;
    stages/kernel/properties.py), checked at the largest radius the scene uses it at."""
    ctx = scene_context(cfg)
    where = format_location(("numerics", "stages", "kernel"), lines, source)
    named = f"the kernel '{kernel.name}' ({REGISTRIES['kernel'].origin_of(kernel.name)})"
    try:
        weight = kernel.build(ctx)
        problem = compiled_problem(weight) or weight_problem(weight, max(ctx.re_n, ctx.re_grad, ctx.re_lap))
    except Exception as exc:  # a plugin's build or weight that raises
        raise ConfigError(f"invalid config: {where}: {named} failed: {type(exc).__name__}: {exc}.") from None
    if problem:
        raise ConfigError(f"invalid config: {where}: {named} {problem}.")


def _check_outputs_write_apart(cfg: Config, sinks: list[Sink], lines: LineMap, source: str) -> None:
    """ConfigError where an output's file or folder lies outside the run directory, or
    where two outputs (one the run adds on its own included), or an output and the run's
    own files, would write the same file or one inside the other's folder: the second to
    open truncated the first, and both wrote rows into one CSV."""
    claimed: list[tuple[tuple[str, ...], str]] = [
        ((name,), "the run itself") for name in (rundir.CONFIG_FILE, rundir.SUMMARY_FILE, rundir.FINAL_STATE_FILE)]
    claimed.append(((rundir.REPORT_DIR,), "`mpsframe report` (its default folder)"))
    for sink in implied_sinks(cfg, sinks):
        claimed += [(PurePosixPath(path).parts, f"the {sink.name} output the run adds for scene.{IMPLIED_FOR[sink.name]}")
                    for path in sink.run_dir_paths().values()]
    for k, sink in enumerate(sinks):
        for key, path in sink.run_dir_paths().items():
            where = format_location(("outputs", k, key), lines, source)
            given = PurePosixPath(path)
            if given.is_absolute() or ".." in given.parts or not given.parts:
                raise ConfigError(f"invalid config: {where}: '{path}' is not inside the run directory; give a name "
                                  "relative to it (every output writes into the run's own folder).")
            parts = tuple(p for p in given.parts if p != ".")
            for other, whose in claimed:
                n = min(len(parts), len(other))
                if parts[:n] == other[:n]:
                    raise ConfigError(
                        f"invalid config: {where}: the output '{sink.name}' would write '{path}', where "
                        f"{whose} writes '{'/'.join(other)}'; give it a {key} of its own.")
            claimed.append((parts, f"outputs.{k} ('{sink.name}')"))


def _check_series_sinks_have_sites(cfg: Config, sinks: list[Sink], lines: LineMap, source: str) -> None:
    """ConfigError for an output that would write only gauge (section, inflow) series in a
    scene without gauges (sections, probes, inflows), or a ``gauge_velocity``,
    ``discharge``, ``pressures`` or ``inflows`` option without them: the file would hold
    nothing but times."""
    for k, sink in enumerate(sinks):
        wanted = sink.fields_wanted()
        for fields, sites, key in ((GAUGE_FIELDS, cfg.scene.gauges, "gauges"),
                                   (SECTION_FIELDS, cfg.scene.sections, "sections"),
                                   (PROBE_FIELDS, cfg.scene.probes, "probes"),
                                   (INFLOW_FIELDS, cfg.scene.inflows, "inflows")):
            if wanted and wanted <= fields and not sites:
                raise ConfigError(
                    f"invalid config: {format_location(('outputs', k), lines, source)}: the output '{sink.name}' "
                    f"writes {key[:-1]} series only, and scene.{key} is empty; add {key} to the scene or remove "
                    "this output."
                )
        for option, sites, key, what in (("discharge", cfg.scene.sections, "sections", "to measure a discharge through"),
                                         ("pressures", cfg.scene.probes, "probes", "to record a pressure at"),
                                         ("inflows", cfg.scene.inflows, "inflows", "to report"),
                                         ("gauge_velocity", cfg.scene.gauges, "gauges", "to measure a velocity at")):
            if getattr(sink.params, option, None) and not sites:
                raise ConfigError(
                    f"invalid config: {format_location(('outputs', k, option), lines, source)}: the scene has no "
                    f"{key} {what}; add scene.{key} or remove {option}."
                )


def resolve(cfg: Config, lines: LineMap | None = None, source: str = "config", base_dir: Path | None = None,
            retyped: frozenset = frozenset()) -> Resolved:
    """Load plugins, then instantiate every stage and sink of ``cfg``.  ``retyped``: the
    dotted sections whose ``type`` a ``--set`` override changed (for error hints)."""
    lines = lines or {}
    load_plugins(cfg, base_dir or Path.cwd(), lines, source)
    stages = {
        kind: _instantiate(REGISTRIES[kind], getattr(cfg.numerics.stages, kind), ("numerics", "stages", kind), lines, source,
                           retyped)
        for kind in STAGE_KINDS
    }
    sinks = [_instantiate(SINKS, out, ("outputs", k), lines, source, retyped) for k, out in enumerate(cfg.outputs)]
    _check_the_kernel(stages["kernel"], cfg, lines, source)
    for kind, stage in stages.items():
        problem = stage.scene_problem(cfg)
        if problem:
            raise ConfigError(
                f"invalid config: {format_location(('numerics', 'stages', kind), lines, source)}: "
                f"the {kind} stage '{stage.name}' {problem}."
            )
    _check_series_sinks_have_sites(cfg, sinks, lines, source)
    _check_outputs_write_apart(cfg, sinks, lines, source)
    check_scene_geometry(cfg, lines, source)
    _check_lattice_fits(cfg, lines, source)  # first: the inflows' check builds their lattice
    _check_inflows_fit(cfg, lines, source)
    if cfg.numerics.laplacian != "standard" and stages["solver"].requires_symmetric:
        raise ConfigError(
            f"invalid config: {format_location(('numerics', 'laplacian'), lines, source)}: the corrected Laplacian "
            f"gives a non-symmetric PPE matrix, which the solver '{stages['solver'].name}' cannot solve; "
            "choose numerics.stages.solver.type: pbicgstab (or bicgstab, gmres)."
        )
    return Resolved(cfg, stages, sinks)


def resolve_file(path: Path, overrides: list[str] | tuple[str, ...] = (),
                 flags: dict[str, str] | None = None) -> Resolved:
    """Read, override and fully validate a scene file (both phases).  ``flags``: for an
    override a command-line flag made, the flag as the user typed it (for error messages)."""
    path = Path(path)
    cfg, _, lines = load_config(path, overrides, flags)
    keys = [item.split("=", 1)[0].strip() for item in overrides]
    retyped = frozenset(key[:-len(".type")] for key in keys if key.endswith(".type"))
    res = resolve(cfg, lines, path.name, path.resolve().parent, retyped)
    res.source = path
    return res
