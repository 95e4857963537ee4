"""Figures of every output of the package, in one style.

Call :func:`saltation.plot` (this module's :func:`plot`) on any output file
or Dataset: it reads the file's kind (``saltation_kind``, see
:mod:`saltation.kinds`) and draws that kind's figures, the same ones the
command wrote beside its output and the report shows::

    import saltation as st
    figs = st.plot("saltation-run.nc")                 # {name: Figure}
    fig = st.plot(ds, "stress-force", width="column")  # one figure, 8.5 cm wide

:data:`FIGURES` lists them. Every figure takes ``width`` (``"column"``,
``"full"`` or inches) and the style of :mod:`saltation.plots.style`. The
non-interactive Agg backend is selected on import, so figures can be
written on machines without a screen.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import sys

from .._startup import collector_paused

with collector_paused():  # the imports make no garbage cycles (see saltation._startup)
    import matplotlib

    if "ipykernel" not in sys.modules:  # notebooks keep their inline backend
        matplotlib.use("Agg")

    import numpy as np  # noqa: E402
    import xarray as xr  # noqa: E402


@dataclass(frozen=True)
class FigureSpec:
    """One figure of one kind of output.

    Attributes
    ----------
    kind : str
        Output kind (see :data:`saltation.kinds.KINDS`).
    name : str
        Short name; the file is ``<stem>-<name>.png``, or ``<stem>.png`` when
        ``name`` is the kind's main figure listed with ``suffix=""``.
    caption : str
        One sentence saying what the figure shows.
    draw : callable or None
        ``draw(ds, width) -> Figure``; None for a figure only the command can
        draw (it needs a simulation not stored in the file): the report then
        shows the PNG the command wrote beside the file.
    needs : tuple of str
        Variables (or global attributes) that must be present.
    suffix : str or None
        File suffix (default ``"-" + name``).
    without : tuple of str
        Dimensions the output must not have (a figure of one hysteresis
        loop is not that of loops along ``grain_diameter``).
    """

    kind: str
    name: str
    caption: str
    draw: Callable[[xr.Dataset, Any], Any] | None
    needs: tuple[str, ...] = ()
    suffix: str | None = None
    without: tuple[str, ...] = ()

    def file_suffix(self) -> str:
        """``-<name>`` or the explicit suffix."""
        return f"-{self.name}" if self.suffix is None else self.suffix

    def available(self, ds: xr.Dataset) -> bool:
        """True if ``ds`` holds what the figure needs (and none of the dimensions it must not have)."""
        if any(d in ds.dims for d in self.without):
            return False
        for n in self.needs:
            if n in ds.variables:
                if ds[n].size == 0:
                    return False
            elif n not in ds.attrs:
                return False
        return True


def _fig(result) -> Any:
    return np.ravel(result)[0].figure


def _run(fn_name: str) -> Callable:
    def draw(ds, width):
        from . import run

        return _fig(getattr(run, fn_name)(ds, width=width))

    return draw


def _exp(fn_name: str) -> Callable:
    def draw(ds, width):
        from . import experiments

        return _fig(getattr(experiments, fn_name)(ds, width=width))

    return draw


def _gust(fn_name: str) -> Callable:
    def draw(ds, width):
        from . import gusts

        return _fig(getattr(gusts, fn_name)(ds, width=width))

    return draw


def _splash_summary(ds, width):
    from .splash import plot_splash_summary

    return plot_splash_summary(ds, _stored_fit(ds), width=width)


def _splash_hist(ds, width):
    from .splash import plot_ejection_speed_distribution

    return _fig(plot_ejection_speed_distribution(ds, width=width))


def _stored_fit(ds: xr.Dataset):
    """The fitted splash function stored in a splash file's attributes, or None."""
    try:
        from ..splash.fitting import FitResult, ATTRIBUTES, OPTIONAL_ATTRIBUTES

        if not all(a in ds.attrs for k, a in ATTRIBUTES.items() if k not in OPTIONAL_ATTRIBUTES):
            return None
        vals = {k: float(ds.attrs.get(a, OPTIONAL_ATTRIBUTES.get(k, np.nan))) for k, a in ATTRIBUTES.items()}
        lo = {k: float(ds.attrs.get(f"{a}_ci_low", np.nan)) for k, a in ATTRIBUTES.items()}
        hi = {k: float(ds.attrs.get(f"{a}_ci_high", np.nan)) for k, a in ATTRIBUTES.items()}
        return FitResult(vals, lo, hi, float(ds.attrs["splash_grain_diameter"]), float(ds.attrs.get("splash_gravity", 9.81)))
    except Exception:  # noqa: BLE001 - an older or foreign file: draw without the fit
        return None


_SPLASH_STATS = ("rebound_probability", "mean_rebound_speed_ratio", "mean_rebound_angle", "mean_ejecta_count",
                 "mean_ejection_speed", "mean_ejection_angle")

#: every figure of every kind, in the order the report shows them
FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec("run", "timeseries", "Mass flux and airborne mass (top) and the impact, launch and aerodynamic "
               "entrainment rates (bottom) against time.", _run("plot_time_series"),
               ("mass_flux", "airborne_mass", "impact_rate", "launch_rate", "aerodynamic_entrainment_rate")),
    FigureSpec("run", "wind-profiles", "Wind speed against height at the start and the end of the run, with the "
               "log law of the apparent roughness z0'.", _run("plot_wind_profiles"),
               ("wind_speed", "initial_wind_speed")),
    FigureSpec("run", "stress-force", "Fluid and grain shear stress (left) and the grain body force (right) against "
               "height at the end of the run.", _run("plot_stress_force"),
               ("fluid_shear_stress", "grain_shear_stress", "grain_body_force", "fluid_threshold_stress")),
    FigureSpec("run", "vertical-profiles", "Grain concentration and mass-flux density against height at the end "
               "of the run.", _run("plot_vertical_profiles"), ("concentration", "mass_flux_density")),
    FigureSpec("run", "liftoff-bins", "Launch rate in each lift-off speed bin against time.",
               _run("plot_liftoff_distribution"), ("launch_rate_by_bin", "bin_vertical_speed")),
    FigureSpec("splash", "splash", "DEM impact statistics against impact speed, one line per impact angle, with "
               "the fitted splash function, the values of Anderson & Haff (1990) and wind-tunnel measurements.",
               _splash_summary, _SPLASH_STATS),
    FigureSpec("splash", "frames", "Snapshots of one DEM impact.", None),
    FigureSpec("splash", "ejection-speeds", "Distribution of the speeds of all ejected grains.", _splash_hist,
               ("ejection_speed",)),
    FigureSpec("fluxlaw", "fluxlaw", "Steady mass flux against u* with the fitted flux laws and published laws.",
               _exp("plot_flux_law"), ("steady_mass_flux",), suffix=""),
    FigureSpec("hysteresis", "hysteresis", "Mass flux at the end of each u* stage: down through the thresholds and "
               "back up.", _exp("plot_hysteresis"),
               ("stage_shear_velocity", "stage_mass_flux", "stage_direction", "fluid_threshold_shear_velocity"), suffix="",
               without=("grain_diameter",)),
    FigureSpec("hysteresis", "loops", "One loop per grain diameter: the mass flux at the end of each stage against u* "
               "in units of that sand's fluid threshold (left), and the fluid and impact thresholds against the grain "
               "diameter (right).", _exp("plot_hysteresis_loops"),
               ("grain_diameter", "stage_shear_velocity", "stage_mass_flux", "stage_direction",
                "fluid_threshold_shear_velocity", "impact_threshold_shear_velocity"), suffix=""),
    FigureSpec("hysteresis", "series", "Imposed u* and mass flux against time through the stages.",
               _exp("plot_forcing_series"), ("mass_flux", "shear_velocity", "time")),
    FigureSpec("response", "response", "Mass flux around the step in u* with the fitted exponential relaxation.",
               _exp("plot_response"), ("mass_flux", "fitted_mass_flux", "step_time", "response_time"), suffix=""),
    FigureSpec("response", "response-times", "Response times of steps up and down against u*, with the 1-2 s of "
               "Anderson & Haff (1990).", _exp("plot_response_times"), ("response_time_up", "response_time_down"),
               suffix=""),
    FigureSpec("gusts", "series", "Imposed u* (top) and the mass flux of the dynamic model, of the flux law on the "
               "instantaneous u* and of the first-order response model (bottom).", _gust("plot_gust_series"),
               ("shear_velocity", "mass_flux", "law_mass_flux", "response_model_mass_flux")),
    FigureSpec("gusts", "spectra", "Spectra of u* and of the mass flux, each normalised by its variance.",
               _gust("plot_gust_spectra"), ("shear_velocity", "mass_flux", "law_mass_flux")),
    FigureSpec("gusts", "window-bias", "Bias of the flux estimated from the flux law on window-averaged u*, "
               "against the window length.", _gust("plot_window_bias"),
               ("averaging_window", "window_flux_bias", "instantaneous_law_ratio", "mean_wind_law_ratio")),
    FigureSpec("profile-fit", "profile", "Measured wind profile and the fitted law of the wall.",
               _exp("plot_profile_fit"), ("profile_height", "profile_wind_speed"), suffix=""),
)


def figures_of(ds: xr.Dataset, kind: str | None = None) -> list[FigureSpec]:
    """The figures of ``ds``'s kind that its contents allow (drawable ones and command-only ones)."""
    from ..kinds import output_kind

    kind = kind or output_kind(ds)
    found = [f for f in FIGURES if f.kind == kind and (f.draw is None or f.available(ds))]
    if any(f.draw is not None for f in found):
        return found
    return found + _generic(ds, kind)


def _generic(ds: xr.Dataset, kind: str) -> list[FigureSpec]:
    """One figure per dimension of every 1-D numeric variable along it: for outputs without figures of their own."""
    out = []
    for dim in ds.dims:
        if ds.sizes[dim] < 2 or not any(v.dims == (dim,) and np.issubdtype(v.dtype, np.number) for v in ds.data_vars.values()):
            continue

        def draw(d, width, dim=dim):
            from .experiments import plot_variables

            return plot_variables(d, str(dim), width=width)

        out.append(FigureSpec(kind, f"variables-{dim}", f"The variables of the file along {dim}.", draw))
    return out


def _open(source) -> xr.Dataset:
    if isinstance(source, xr.Dataset):
        return source
    from ..io import read_netcdf

    return read_netcdf(source)


def plot(source: xr.Dataset | str | os.PathLike, name: str | None = None, width: str | float = "full"):
    """Draw the figures of any output of the package.

    Parameters
    ----------
    source : xarray.Dataset or path
        An output Dataset or netCDF file of any command.
    name : str, optional
        One figure (see :data:`FIGURES`, e.g. ``"stress-force"``); default all.
    width : "column", "full" or float
        Figure width: a journal column (8.5 cm), a page (17.8 cm) or inches.

    Returns
    -------
    matplotlib.figure.Figure or dict of str to Figure
        The named figure, or every figure the file allows, by name.

    Raises
    ------
    saltation.errors.InputError
        If the file is unreadable, or ``name`` is not a figure of its kind.
    """
    from ..errors import InputError
    from ..kinds import output_kind

    ds = _open(source)
    kind = output_kind(ds)
    specs = [f for f in figures_of(ds, kind) if f.draw is not None]
    if name is not None:
        match = [f for f in specs if f.name == name]
        if not match:
            raise InputError("name", name, f"a figure of a {kind} output: {', '.join(f.name for f in specs) or 'none'}")
        return match[0].draw(ds, width)
    return {f.name: f.draw(ds, width) for f in specs}


def write_figures(ds: xr.Dataset, stem: str | os.PathLike, kind: str | None = None, width: str | float = "full",
                  workers: int | None = 1, **draw_kw: Any) -> list[Path]:
    """Write every figure of ``ds`` as ``<stem><suffix>.png``; returns the paths.

    Command-only figures (``draw`` is None) are skipped; the command writes
    them. ``workers``: processes drawing at once (see
    :func:`saltation.plots.style.write_all`).
    """
    from functools import partial

    from .style import write_all

    stem = Path(stem)
    return write_all([(partial(spec.draw, ds, width, **draw_kw), stem.parent / f"{stem.name}{spec.file_suffix()}.png")
                      for spec in figures_of(ds, kind) if spec.draw is not None], workers=workers)
