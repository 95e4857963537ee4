"""Hysteresis of saltation: the fluid and the impact threshold (docs/experiments.md).

One model run with a staged u*(t): transport is brought to steady state
above the fluid threshold u*c (``start`` x u*c), u* is stepped down stage by
stage (``down`` x u*c) and then back up (``up`` x u*c). Each stage runs in
chunks of one steady-state window until the flux and airborne mass agree
within ``run.tolerance`` over the last two windows (steady), transport has
died out, or ``stage_duration`` has passed. A stage *sustains transport* when
it ends steady with flux > 0; a stage that ends with the flux still falling
is dying out. When fewer than ``extinction_density`` grains per m2 remain in
flight the population is extinct: the remaining grains are laid on the bed
(counted as landed and kept, so the grain budget still balances), since a
continuum remnant of 1e-20 grains per m2 must not regrow on the way up.

The impact threshold is the lowest stage u* that sustains transport on the
way down; transport restarts on the way up only above the fluid threshold,
where aerodynamic entrainment returns (source: sustained down to about
0.75-0.8 u*c).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr

from ..config import Config
from ..errors import InputError, require_range
from ..io import provenance
from ..progress import ProgressCallback

DEFAULT_DOWN = (0.95, 0.9, 0.85, 0.8, 0.75, 0.7, 0.65, 0.6, 0.55, 0.5)
DEFAULT_UP = (0.6, 0.7, 0.8, 0.9, 0.95, 1.05, 1.2, 1.5)


def _close(a: float, b: float, tol: float) -> bool:
    return (a == 0.0 and b == 0.0) or (b > 0.0 and abs(b - a) <= tol * b)


def _check_loop(start: float, down: Sequence[float], up: Sequence[float], stage_duration: float,
                extinction_density: float) -> tuple[list[float], list[int]]:
    """The loop's stage factors (in units of u*c) and directions, checked."""
    require_range("start", start, 1.0, 10.0)
    require_range("stage_duration", stage_duration, 0.0, 1e5, unit="s")
    require_range("extinction_density", extinction_density, 0.0, 1e6, low_open=False, unit="m-2")
    factors = [float(start)] + [require_range("down", f, 0.0, 10.0) for f in down] + [require_range("up", f, 0.0, 10.0) for f in up]
    if not down:
        raise InputError("down", list(down), "at least one stage below the start")
    return factors, [0] + [-1] * len(down) + [1] * len(up)


def _loop_model(config: Config, ustars: np.ndarray, extinction_density: float, initial: float | None = None):
    """The model of a loop: the configuration's time step (set by the start stage's u*), the top bin by the
    largest u*; ``initial``: u* (m s-1) of a grain-free start in balance with it (default the start stage's)."""
    from ..model import SaltationModel

    return SaltationModel(
        config.updated({"wind.shear_velocity": float(ustars[0]), "run.extinction_density": float(extinction_density)}),
        max_shear_velocity=float(ustars.max()), initial_shear_velocity=initial,
    )


def _run_stages(m, config: Config, ustars: np.ndarray, first: int, stage_duration: float, extinction_density: float,
                progress: ProgressCallback | None = None, total: int | None = None) -> dict[str, Any]:
    """Run the stages ``first, first + 1, ...`` of a loop (u* ``ustars``, m s-1) on the model ``m``, each as
    the module docstring says; returns the per-stage results and the time series, with the model's step
    numbers (``step`` of each sample, ``end_step`` of each stage) so that a part run on its own model can be
    placed after the stages before it."""
    tol = config.run.tolerance
    w = m.window
    steps: list[np.ndarray] = []
    qs: list[np.ndarray] = []
    us: list[np.ndarray] = []
    st_q, st_m, st_sus, st_end = [], [], [], []
    total = total or first + len(ustars)
    for j, u in enumerate(ustars):
        k = first + j
        dur = max(stage_duration, config.run.duration) if k == 0 else stage_duration
        # long enough for the three-window steady-state test (coarse grains hop for longer)
        nmax = max(4 * w, int(math.ceil(dur / m.dt)))
        q_stage: list[np.ndarray] = []
        m_stage: list[np.ndarray] = []
        nrun = 0
        steady = extinct = False
        while nrun < nmax:
            n0 = m.step_count
            rec = m.advance(np.full(min(w, nmax - nrun), float(u)))
            nrun += rec.time.size
            steps.append(n0 + 1 + np.arange(rec.time.size))
            qs.append(rec.mass_flux)
            us.append(rec.shear_velocity)
            q_stage.append(rec.mass_flux)
            m_stage.append(rec.airborne_mass)
            if m.airborne_grains < extinction_density:
                # the model lays a population thinner than run.extinction_density on the bed
                extinct = True
                break
            if len(q_stage) >= 3:
                q1, q2 = q_stage[-2].mean(), q_stage[-1].mean()
                m1, m2 = m_stage[-2].mean(), m_stage[-1].mean()
                q0 = q_stage[-3].mean()
                if _close(q1, q2, tol) and _close(m1, m2, tol) and _close(q0, q1, 2 * tol):
                    steady = True
                    break
        q_last = float(q_stage[-1].mean())
        if extinct:
            q_last = 0.0
        st_q.append(q_last)
        st_m.append(0.0 if extinct else float(m_stage[-1].mean()))
        st_sus.append(int(steady and q_last > 0.0))
        st_end.append(m.step_count)
        if progress is not None:
            progress((k + 1) / total, f"stage {k + 1}/{total}: u* = {u:.3g} m s-1, q = {q_last:.3g}")
    m.check_invariants()
    return {"step": np.concatenate(steps), "mass_flux": np.concatenate(qs), "shear_velocity": np.concatenate(us),
            "stage_mass_flux": np.array(st_q), "stage_airborne_mass": np.array(st_m),
            "stage_sustained": np.array(st_sus), "end_step": np.array(st_end, dtype=np.int64),
            "at_rest": m.airborne_grains == 0.0, "dt": m.dt}


def _after(first: dict[str, Any], then: dict[str, Any]) -> dict[str, Any]:
    """Two parts of a loop as one: ``then`` (run on its own model from rest) placed after ``first``."""
    n = int(first["end_step"][-1])
    out = {k: np.concatenate([first[k], then[k] + (n if k in ("step", "end_step") else 0)])
           for k in ("step", "mass_flux", "shear_velocity", "stage_mass_flux", "stage_airborne_mass",
                     "stage_sustained", "end_step")}
    return {**out, "at_rest": then["at_rest"], "dt": first["dt"]}


def _continued(first: dict[str, Any], more: dict[str, Any]) -> dict[str, Any]:
    """Two parts of a loop run one after the other on the same model, as one."""
    out = {k: np.concatenate([first[k], more[k]]) for k in more if k not in ("at_rest", "dt")}
    return {**out, "at_rest": more["at_rest"], "dt": first["dt"]}


def _loop_dataset(config: Config, ustars: np.ndarray, direction: Sequence[int], uc: float, run: dict[str, Any],
                  stage_duration: float, extinction_density: float) -> xr.Dataset:
    """The Dataset of one loop (see :func:`hysteresis`) from the results of its stages."""
    dt = run["dt"]
    st_q = run["stage_mass_flux"]
    sus = run["stage_sustained"]
    dirs = np.array(direction)
    d_idx = np.where(dirs <= 0)[0]
    imp = lo = math.nan
    # walk down while transport is sustained
    for i in d_idx[1:]:
        if sus[i]:
            imp = float(ustars[i])
        else:
            lo = float(ustars[i])
            break
    if math.isnan(imp) and sus[0]:
        imp = float(ustars[0])
    restart = math.nan
    for i in np.where(dirs > 0)[0]:
        if st_q[i] > 0.0 and sus[i]:
            restart = float(ustars[i])
            break
    ds = xr.Dataset(
        {
            "stage_shear_velocity": ("stage", ustars),
            "stage_mass_flux": ("stage", st_q),
            "stage_airborne_mass": ("stage", run["stage_airborne_mass"]),
            "stage_sustained": ("stage", sus.astype(np.int32)),
            "stage_direction": ("stage", dirs.astype(np.int32)),
            # the model's own clock: step number times the step
            "stage_end_time": ("stage", np.array([int(n) * dt for n in run["end_step"]])),
            "mass_flux": ("time", run["mass_flux"]),
            "shear_velocity": ("time", run["shear_velocity"]),
        },
        coords={"stage": np.arange(len(ustars)), "time": run["step"] * dt},
    )
    ds.attrs.update(
        {
            "title": "saltation hysteresis: u* stepped down through the thresholds and back up",
            "fluid_threshold_shear_velocity": uc,
            "impact_threshold_shear_velocity": imp,
            "impact_threshold_lower_bound": lo,
            "threshold_ratio": imp / uc if math.isfinite(imp) else math.nan,
            "restart_shear_velocity": restart,
            "stage_duration": float(stage_duration),
            "extinction_density": float(extinction_density),
        }
    )
    return provenance(ds, "hysteresis", config)


def _half(config: Config, ustars: np.ndarray, nd: int, half: str, stage_duration: float,
          extinction_density: float, progress: ProgressCallback | None = None) -> dict[str, Any]:
    """One half of a loop (u* ``ustars``, m s-1; the first ``nd`` stages are the start and the way down).

    ``half = "down"``: the start and the way down on a fresh model; where the
    way down leaves grains in the air, the way up continues on the same
    model and the whole loop is returned. ``half = "up"``: the way up from
    rest, on a model with a grain-free bed in balance with the last u* of
    the way down. A run whose ``end_step`` has ``nd`` stages is a way down
    only, to be followed by :func:`_after` with the way up.
    """
    total = len(ustars)
    if half == "down":
        m = _loop_model(config, ustars, extinction_density)
        run = _run_stages(m, config, ustars[:nd], 0, stage_duration, extinction_density, progress, total)
        if total > nd and not run["at_rest"]:  # grains still in the air: the way up continues from here
            run = _continued(run, _run_stages(m, config, ustars[nd:], nd, stage_duration, extinction_density,
                                              progress, total))
        return run
    m = _loop_model(config, ustars, extinction_density, initial=float(ustars[nd - 1]))
    return _run_stages(m, config, ustars[nd:], nd, stage_duration, extinction_density, progress, total)


def _whole(down: dict[str, Any], up, nd: int, total: int) -> dict[str, Any]:
    """The loop from its way down (from :func:`_half`) and ``up()``, the way up from rest, called only when
    the way down ended at rest (a way down that did not already carries the way up)."""
    if total > nd and down["end_step"].size == nd:
        return _after(down, up())
    return down


def hysteresis(
    config: Config | None = None,
    start: float = 1.5,
    down: Sequence[float] = DEFAULT_DOWN,
    up: Sequence[float] = DEFAULT_UP,
    stage_duration: float = 12.0,
    extinction_density: float = 1e-3,
    progress: ProgressCallback | None = None,
) -> xr.Dataset:
    """Step u* down through the thresholds and back up; steady flux per stage.

    When transport has died out by the end of the way down (no grain in the
    air: the usual case, the last stage being below the impact threshold),
    the way up starts from rest, on a model of its own with a grain-free bed
    in balance with the last u* of the way down: the state the way down
    left but for the memory of the wind's relaxation (the steady fluxes of
    the way up agree with those of one model stepped through the loop to a
    few parts in 1e5, far inside ``run.tolerance``). The two halves are
    then independent (:func:`hysteresis_loops` runs them at once). Otherwise
    the way up continues from where the way down stopped.

    Parameters
    ----------
    config : Config, optional
        Sand, air and numerics (``wind.shear_velocity`` is not used).
    start : float
        First stage, in units of the fluid threshold u*c (> 1).
    down, up : sequences of float
        Stage u* in units of u*c, in order (down then up).
    stage_duration : float
        Longest time of one stage, s (the first stage gets ``run.duration``
        if longer).
    extinction_density : float
        Airborne grains per m2 below which transport is extinct.
    progress : callable, optional
        ``progress(fraction, message)`` after each stage.

    Returns
    -------
    xarray.Dataset
        Along ``stage``: ``stage_shear_velocity`` (m s-1),
        ``stage_mass_flux`` (kg m-1 s-1, mean over the stage's last window),
        ``stage_airborne_mass`` (kg m-2), ``stage_sustained`` (0/1),
        ``stage_direction`` (-1 down, +1 up, 0 start), ``stage_end_time`` (s);
        along ``time``: ``mass_flux``, ``shear_velocity``. Attributes
        ``fluid_threshold_shear_velocity``, ``impact_threshold_shear_velocity``
        (m s-1, lowest sustaining u* on the way down; NaN if none),
        ``impact_threshold_lower_bound`` (m s-1, the next lower stage),
        ``threshold_ratio`` (1), ``restart_shear_velocity`` (m s-1, lowest u*
        on the way up with transport again).
    """
    from ..model import model_scales

    config = config or Config()
    factors, direction = _check_loop(start, down, up, stage_duration, extinction_density)
    uc = model_scales(config).fluid_threshold_shear_velocity
    ustars = np.array(factors) * uc
    nd = 1 + len(down)
    down = _half(config, ustars, nd, "down", stage_duration, extinction_density, progress)
    run = _whole(down, lambda: _half(config, ustars, nd, "up", stage_duration, extinction_density, progress), nd,
                 len(ustars))
    return _loop_dataset(config, ustars, direction, uc, run, stage_duration, extinction_density)


#: per-loop results stored along ``grain_diameter`` by :func:`hysteresis_loops`
LOOP_ATTRIBUTES = (
    "fluid_threshold_shear_velocity", "impact_threshold_shear_velocity", "impact_threshold_lower_bound",
    "threshold_ratio", "restart_shear_velocity",
)
#: per-stage results stored along (``grain_diameter``, ``stage``)
STAGE_VARIABLES = ("stage_shear_velocity", "stage_mass_flux", "stage_airborne_mass", "stage_sustained", "stage_end_time")


def hysteresis_task(params: dict, seed: int) -> xr.Dataset:
    """Sweep task: one :func:`hysteresis` loop, or one half of it (``params["half"]``: ``"down"``, the start
    and the way down; ``"up"``, the way up from rest); ``params`` holds ``config`` (JSON dump) and the keyword
    arguments of :func:`hysteresis`.

    The loop is deterministic; the configuration's own seed is kept, so that
    the loop's file records the configuration the user gave. A half returns
    its stages' results and time series with the model's step numbers
    (see :func:`_half_dataset`); a way down that leaves grains in the air
    goes on with the way up on its own model, and returns the whole loop.
    """
    from ..model import model_scales

    cfg = Config.from_dict(dict(params["config"]))
    kw = {k: params[k] for k in ("start", "down", "up", "stage_duration", "extinction_density")}
    half = params.get("half")
    if half is None:
        return hysteresis(cfg, **kw)
    factors, _ = _check_loop(**kw)
    ustars = np.array(factors) * model_scales(cfg).fluid_threshold_shear_velocity
    nd = 1 + len(kw["down"])
    return _half_dataset(_half(cfg, ustars, nd, half, kw["stage_duration"], kw["extinction_density"]))


def _half_dataset(run: dict[str, Any]) -> xr.Dataset:
    """A half loop's results (from :func:`_run_stages`) as a Dataset, the sweep engine's result type."""
    ds = xr.Dataset({
        "step": ("sample", run["step"]), "mass_flux": ("sample", run["mass_flux"]),
        "shear_velocity": ("sample", run["shear_velocity"]),
        **{k: ("stage", run[k]) for k in ("stage_mass_flux", "stage_airborne_mass", "stage_sustained", "end_step")},
    })
    ds.attrs.update({"at_rest": int(bool(run["at_rest"])), "dt": float(run["dt"])})
    return ds


def _half_run(ds: xr.Dataset) -> dict[str, Any]:
    """The inverse of :func:`_half_dataset`."""
    out: dict[str, Any] = {k: ds[k].values for k in ("step", "mass_flux", "shear_velocity", "stage_mass_flux",
                                                       "stage_airborne_mass", "stage_sustained", "end_step")}
    return {**out, "at_rest": bool(ds.attrs["at_rest"]), "dt": float(ds.attrs["dt"])}


def hysteresis_loops(
    config: Config | None,
    diameters: Sequence[float],
    start: float = 1.5,
    down: Sequence[float] = DEFAULT_DOWN,
    up: Sequence[float] = DEFAULT_UP,
    stage_duration: float = 12.0,
    extinction_density: float = 1e-3,
    progress: ProgressCallback | None = None,
    workers: int | None = 1,
    scheduler: Any = None,
    parts_dir: str | None = None,
) -> xr.Dataset:
    """One :func:`hysteresis` loop per grain diameter, each in two tasks of the sweep engine.

    A loop is sequential (each stage starts from the state the previous one
    left), but its way up starts from rest when transport has died out on
    the way down (see :func:`hysteresis`): the way down (with the start) and
    the way up are run as independent tasks, the longer first. Where the
    way down leaves grains in the air, its task goes on with the way up
    (the other task's result is then not used), so the numbers are those of
    :func:`hysteresis` either way, for any number of workers.

    Parameters
    ----------
    config : Config, optional
        Sand, air and numerics; ``grain.diameter`` is replaced per loop.
    diameters : sequence of float
        Grain diameters, m (distinct, in (0, 0.01]).
    start, down, up, stage_duration, extinction_density :
        As for :func:`hysteresis`.
    progress, workers, scheduler, parts_dir :
        As for :func:`saltation.sweeps.run_sweep` (``workers`` is 1 unless
        given: this process).

    Returns
    -------
    xarray.Dataset
        For one diameter, the :func:`hysteresis` Dataset itself. For several,
        along ``grain_diameter`` (m): the :data:`LOOP_ATTRIBUTES` as
        variables, and the :data:`STAGE_VARIABLES` along
        (``grain_diameter``, ``stage``) with ``stage_direction`` along
        ``stage``.
    """
    from ..model import model_scales
    from ..sweeps import SweepResults, Task
    from ._sweep import model_sweep

    config = config or Config()
    try:
        vals = [float(x) for x in diameters]
    except (TypeError, ValueError):
        raise InputError("--diameter", diameters, "a list of grain diameters in m") from None
    if not vals:
        raise InputError("--diameter", diameters, "at least one grain diameter in m")
    dd = np.array([require_range("--diameter", x, 0.0, 0.01, unit="m") for x in vals])
    if np.unique(dd).size != dd.size:
        raise InputError("--diameter", vals, "distinct grain diameters (a value is repeated)")
    kw = {"start": float(start), "down": [float(x) for x in down], "up": [float(x) for x in up],
          "stage_duration": float(stage_duration), "extinction_density": float(extinction_density)}
    factors, direction = _check_loop(**kw)
    nd = 1 + len(kw["down"])
    cfgs = [config.updated({"grain.diameter": float(d)}) for d in dd]
    tasks = []
    for d, cfg in zip(dd, cfgs):
        params = {"config": cfg.model_dump(mode="json"), **kw}
        # the way down carries the spin-up (the first stage lasts at least run.duration)
        tasks.append(Task(key=("down", float(d)), params={**params, "half": "down"}, cost=nd + 2.0))
        if kw["up"]:
            tasks.append(Task(key=("up", float(d)), params={**params, "half": "up"}, cost=float(len(kw["up"]))))
    halves = model_sweep(tasks, hysteresis_task, config, progress=progress, workers=workers, scheduler=scheduler,
                         parts_dir=parts_dir)
    by_key = {t.key: r for t, r in zip(tasks, halves)}
    loops: dict[float, xr.Dataset] = {}
    for d, cfg in zip(dd, cfgs):
        run = _whole(_half_run(by_key[("down", float(d))]), lambda d=d: _half_run(by_key[("up", float(d))]), nd,
                     len(factors))
        uc = model_scales(cfg).fluid_threshold_shear_velocity
        loops[float(d)] = _loop_dataset(cfg, np.array(factors) * uc, direction, uc, run, stage_duration,
                                        extinction_density)
    counts = halves.counts()
    res = SweepResults(loops[float(d)] for d in dd)
    if len(res) == 1:
        ds = res[0]
        ds.attrs.update(counts)
        return ds
    data: dict[str, Any] = {k: ("grain_diameter", np.array([r.attrs[k] for r in res], dtype=float)) for k in LOOP_ATTRIBUTES}
    for k in STAGE_VARIABLES:
        data[k] = (("grain_diameter", "stage"), np.stack([r[k].values for r in res]))
    data["stage_direction"] = ("stage", res[0]["stage_direction"].values)
    ds = xr.Dataset(data, coords={"grain_diameter": dd, "stage": res[0]["stage"].values})
    ds.attrs.update({
        "title": "saltation hysteresis loops: thresholds against grain diameter",
        "stage_duration": float(stage_duration), "extinction_density": float(extinction_density), **counts,
    })
    return provenance(ds, "hysteresis", config)
