"""Figures of the experiments: flux law, hysteresis loop, step response."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from ..physics.fluxlaws import PUBLISHED_LAWS
from .style import FULL_WIDTH, figure_legend, is_narrow, label, new_figure, seconds, styled, time_panels, width_inches


def _ax(ax, width="full", aspect=0.62):
    if ax is None:
        _, ax = new_figure(width, aspect)
    return ax


def _legend(ax, **kw):
    """A legend inside the axes, or below them (two columns) on a narrow figure with many entries."""
    handles, labels = ax.get_legend_handles_labels()
    if is_narrow(ax.figure) and (len(handles) > 5 or max(map(len, labels), default=0) > 30):
        return figure_legend(ax.figure, [ax], ncols=1 if max(map(len, labels)) > 30 else 2)
    return ax.legend(**kw)


@styled
def plot_flux_law(ds: xr.Dataset, ax=None, data: np.ndarray | None = None, data_label: str = "data", laws=None, width="full"):
    """Steady flux q against u* with the fits, the published laws and user data.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`saltation.experiments.flux_law.flux_law`.
    ax : matplotlib Axes, optional
    data : (n, 2) array, optional
        User points (u* in m s-1, q in kg m-1 s-1).
    data_label : str
        Legend label of the user points.
    laws : iterable of str, optional
        Keys of :data:`saltation.physics.fluxlaws.PUBLISHED_LAWS` (default all).
        Laws with a threshold use the fitted impact threshold (else u*c).

    Returns
    -------
    matplotlib Axes
    """
    ax = _ax(ax, width, 1.2 if isinstance(width, str) and width == "column" else 0.62)
    a = ds.attrs
    u = ds["shear_velocity"].values
    q = ds["steady_mass_flux"].values
    ax.plot(u, q, "ko", label="model, steady state", zorder=5)
    umax = float(max(u.max(), data[:, 0].max() if data is not None and len(data) else 0.0))
    uu = np.linspace(1e-3, umax * 1.05, 300)
    ut = a.get("kok_law_threshold_shear_velocity", math.nan)
    if not (isinstance(ut, float) and math.isfinite(ut)):
        ut = float(a.get("fluid_threshold_shear_velocity", 0.0))
    rho, g, D = a.get("air_density", 1.22), a.get("gravity", 9.81), a.get("grain_diameter", 250e-6)
    ws = a.get("settling_velocity", 1.0)
    for i, name in enumerate(laws if laws is not None else PUBLISHED_LAWS):
        law = PUBLISHED_LAWS[name]
        ax.plot(uu, law.evaluate(uu, ut, D, rho, g, ws), lw=1, ls="--", color=f"C{i}", label=law.label)
    C, uc, n = (a.get(k, math.nan) for k in ("power_law_coefficient", "power_law_threshold_shear_velocity", "power_law_exponent"))
    if all(isinstance(x, float) and math.isfinite(x) for x in (C, uc, n)):
        from ..numbers import format_uncertain

        ax.plot(uu, np.where(uu > uc, C * np.clip(uu - uc, 0, None) ** n, 0.0), "k-", lw=1.5,
                label=f"fit C (u* - u*c)$^n$, n = {format_uncertain(n, a.get('power_law_exponent_uncertainty', math.nan))}")
    _fixed_threshold_fits(ax, a, uu)
    if data is not None and len(data):
        ax.plot(data[:, 0], data[:, 1], "s", mfc="none", color="C9", label=data_label)
    if "fluid_threshold_shear_velocity" in a:
        ax.axvline(a["fluid_threshold_shear_velocity"], color="0.5", lw=0.8, ls=":", label="fluid threshold u*c")
    ax.set_xlabel(label("shear_velocity", "shear velocity u*"))
    ax.set_ylabel(label("steady_mass_flux", "steady mass flux q"))
    ax.set_xlim(0, umax * 1.05)
    ax.set_ylim(0, 1.15 * float(np.nanmax(np.concatenate([q, data[:, 1] if data is not None and len(data) else q]))) or None)
    _legend(ax, loc="upper left")
    return ax


def _finite(*xs) -> bool:
    return all(isinstance(x, (float, int)) and math.isfinite(x) for x in xs)


def _fixed_threshold_fits(ax, a: dict, uu: np.ndarray) -> None:
    """The fits with the threshold fixed at the impact threshold u*it, and u*it itself, where the output has them.

    q = C (u* - u*it)^n and q = C' (rho_a / g) u*it (u*^2 - u*it^2), with the
    coefficients of :func:`saltation.experiments.flux_law.fit_fixed_threshold`
    (``*_fixed_threshold_*`` attributes); a fit whose status is not "fitted"
    is not drawn.
    """
    from ..numbers import format_uncertain

    ut = a.get("impact_threshold_shear_velocity", math.nan)
    if not (_finite(ut) and ut > 0):
        return
    above = np.clip(uu - ut, 0.0, None)
    C, n = a.get("power_law_fixed_threshold_coefficient", math.nan), a.get("power_law_fixed_threshold_exponent", math.nan)
    if a.get("power_law_fixed_threshold_fit_status") == "fitted" and _finite(C, n):
        ax.plot(uu, np.where(uu > ut, C * above**n, 0.0), "-.", color="0.25", lw=1.5,
                label=f"fit C (u* - u*it)$^n$, u*it fixed, n = "
                      f"{format_uncertain(n, a.get('power_law_fixed_threshold_exponent_uncertainty', math.nan))}")
    Ck = a.get("kok_law_fixed_threshold_coefficient", math.nan)
    if a.get("kok_law_fixed_threshold_fit_status") == "fitted" and _finite(Ck):
        rho, g = a.get("air_density", 1.22), a.get("gravity", 9.81)
        ax.plot(uu, np.where(uu > ut, Ck * rho / g * ut * (uu**2 - ut**2), 0.0), ":", color="0.25", lw=1.8,
                label=f"fit C' (rho/g) u*it (u*$^2$ - u*it$^2$), u*it fixed, C' = "
                      f"{format_uncertain(Ck, a.get('kok_law_fixed_threshold_coefficient_uncertainty', math.nan))}")
    ax.axvline(ut, color="0.5", lw=0.8, ls="-.", label="impact threshold u*it")


def _draw_loop(ax, u, q, direction, down: dict, up: dict) -> None:
    """One hysteresis loop: the stages down (from the start) and then up (from the last stage down).

    ``down`` and ``up`` are the keywords of the two lines, with ``fmt`` their format string.
    """
    d = np.asarray(direction)
    idown = np.nonzero(d <= 0)[0]
    iup = np.concatenate([idown[-1:], np.nonzero(d > 0)[0]]) if np.any(d > 0) else idown[:0]
    for i, kw in ((idown, down), (iup, up)):
        if i.size:
            kw = dict(kw)
            ax.plot(u[i], q[i], kw.pop("fmt"), **kw)


@styled
def plot_hysteresis(ds: xr.Dataset, ax=None, width="full"):
    """Stage flux against stage u*: the loop through the impact and fluid thresholds."""
    ax = _ax(ax, width, 0.7)
    _draw_loop(ax, ds["stage_shear_velocity"].values, ds["stage_mass_flux"].values, ds["stage_direction"].values,
               {"fmt": "o-", "color": "C3", "label": "stepping down"}, {"fmt": "s--", "color": "C0", "label": "stepping up"})
    a = ds.attrs
    ax.axvline(a["fluid_threshold_shear_velocity"], color="k", ls=":", lw=0.8, label="fluid threshold")
    if math.isfinite(a.get("impact_threshold_shear_velocity", math.nan)):
        ax.axvline(a["impact_threshold_shear_velocity"], color="C3", ls=":", lw=0.8,
                   label=f"impact threshold ({a['threshold_ratio']:.2f} u*c)")
    ax.set_xlabel(label("stage_shear_velocity", "shear velocity u*"))
    ax.set_ylabel(label("stage_mass_flux", "mass flux at the end of the stage q"))
    _legend(ax, loc="upper left")
    return ax


@styled
def plot_hysteresis_loops(ds: xr.Dataset, axes=None, width="full"):
    """One loop per grain diameter (left: stage flux against u* / u*c) and the thresholds against the diameter (right).

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`saltation.experiments.hysteresis.hysteresis_loops` with
        several diameters (variables along ``grain_diameter``).
    """
    if axes is None:  # side by side on a page, one above the other in a column
        narrow = width_inches(width) < 0.75 * FULL_WIDTH
        _, axes = new_figure(width, 1.35, 2, 1) if narrow else new_figure(width, 0.5, 1, 2)
    a0, a1 = axes
    dd = ds["grain_diameter"].values
    uc = ds["fluid_threshold_shear_velocity"].values
    uit = ds["impact_threshold_shear_velocity"].values
    for k, d in enumerate(dd):
        tag = f"D = {d * 1e6:.3g} µm"
        _draw_loop(a0, ds["stage_shear_velocity"].values[k] / uc[k], ds["stage_mass_flux"].values[k],
                   ds["stage_direction"].values, {"fmt": "o-", "color": f"C{k}", "label": f"{tag}, down"},
                   {"fmt": "s--", "color": f"C{k}", "mfc": "none", "label": f"{tag}, up"})
    a0.axvline(1.0, color="k", ls=":", lw=0.8, label="u* = fluid threshold u*c")
    a0.set_xlabel(label("stage_shear_velocity", "u* / u*c", "1"))
    a0.set_ylabel(label("stage_mass_flux", "mass flux q, end of stage"))
    a1.plot(dd * 1e6, uc, "k-o", label="fluid threshold u*c")
    a1.plot(dd * 1e6, uit, "--s", color="C3", label="impact threshold (lowest sustaining u*)")
    a1.set_xlabel(label("grain_diameter", "grain diameter D", "µm"))
    a1.set_ylabel(label("fluid_threshold_shear_velocity", "threshold shear velocity"))
    a1.set_ylim(bottom=0.0)
    figure_legend(a0.figure, axes)
    return axes


@styled
def plot_response(ds: xr.Dataset, ax=None, window: float = 3.0, width="full"):
    """q(t) around the step in u* with the fitted exponential relaxation.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`saltation.experiments.response.step_response`.
    window : float
        Time shown before the step, s.
    """
    from ..numbers import format_uncertain

    ax = _ax(ax, width, 0.62)
    t = seconds(ds["time"])
    t0 = ds.attrs["step_time"]
    sel = t >= t0 - window
    ax.plot(t[sel] - t0, ds["mass_flux"].values[sel], "k-", lw=1, label="model")
    ax.plot(t[sel] - t0, ds["fitted_mass_flux"].values[sel], "C3--", lw=1.5,
            label="exponential fit, T = "
            + format_uncertain(ds.attrs["response_time"], ds.attrs.get("response_time_uncertainty", math.nan), "s"))
    ax.axvline(0.0, color="0.5", ls=":", lw=0.8, label="step in u*")
    ax.set_xlabel(label("time", "time since the step"))
    ax.set_ylabel(label("mass_flux", "mass flux q"))
    ax.set_title(f"u* {ds.attrs['shear_velocity_from']:.3g} → {ds.attrs['shear_velocity_to']:.3g} m s$^{{-1}}$")
    ax.legend(loc="lower right")
    return ax


@styled
def plot_response_times(ds: xr.Dataset, ax=None, width="full"):
    """Response times of steps up and down against the lower u* of each step, with the source's 1-2 s.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`saltation.experiments.response.response_times`
        (``response_time_up``, ``response_time_down`` on ``shear_velocity``, s).
    """
    ax = _ax(ax, width, 0.62)
    u = ds["shear_velocity"].values
    for name, style, lab in (("response_time_up", "o-", "step up"), ("response_time_down", "s--", "step down")):
        err = ds[name + "_uncertainty"].values if name + "_uncertainty" in ds else None
        ax.errorbar(u, ds[name].values, yerr=err, fmt=style, ms=4, capsize=2, label=lab)
    ax.axhspan(1.0, 2.0, color="0.85", label="Anderson & Haff (1990): 1-2 s")
    ax.set_xlabel(label("shear_velocity", "lower shear velocity of the step u*"))
    ax.set_ylabel(label("response_time_up", "response time"))
    ax.set_ylim(bottom=0.0)
    _legend(ax, loc="upper right")
    return ax


def save(ax, path) -> str:
    """Save the figure of ``ax`` to ``path`` and close it; returns the path."""
    from .style import save as _save

    return str(_save(ax.figure, path))


@styled
def plot_forcing_series(ds: xr.Dataset, axes=None, width="full"):
    """Imposed u* (top) and mass flux (bottom) against time, with the thresholds, for a hysteresis or response run."""
    axes, t = time_panels(ds, axes, width, 0.7)
    a0, a1 = axes
    a0.plot(t, ds["shear_velocity"].values, color="C0", label="imposed u*")
    a = ds.attrs
    for key, col, lab in (("fluid_threshold_shear_velocity", "k", "fluid threshold"),
                          ("impact_threshold_shear_velocity", "C3", "impact threshold")):
        v = a.get(key)
        if v is not None and np.isfinite(float(v)):
            a0.axhline(float(v), color=col, ls=":", lw=0.9, label=lab)
    a0.set_ylabel(label("shear_velocity", "u*"))
    a0.legend(loc="upper right", ncols=3)
    a1.plot(t, ds["mass_flux"].values, color="C1", label="dynamic model")
    if "fitted_mass_flux" in ds.data_vars:
        a1.plot(t, ds["fitted_mass_flux"].values, "C3--", lw=0.9, label="exponential fit")
    a1.set_ylabel(label("mass_flux", "mass flux q"))
    a1.set_xlabel(label("time", "time"))
    a1.legend(loc="upper right")
    return axes


@styled
def plot_profile_fit(ds: xr.Dataset, ax=None, width="full"):
    """Measured wind profile (u against log z) with the fitted law of the wall (a ``profile-fit`` output)."""
    from ..numbers import format_uncertain
    from ..wind import log_law

    ax = _ax(ax, width, 0.75)
    z = ds["profile_height"].values
    u = ds["profile_wind_speed"].values
    ax.semilogy(u, z, "o", label="measured")
    if "profile_point_in_saltation_layer" in ds.data_vars:
        inside = ds["profile_point_in_saltation_layer"].values.astype(bool)
        if inside.any():
            ax.semilogy(u[inside], z[inside], "x", color="C3", ms=7, label="inside the saltation layer (not fitted)")
    a = ds.attrs
    us, z0 = a.get("fitted_shear_velocity"), a.get("fitted_roughness_length")
    if us is not None and z0 is not None and np.isfinite(us) and np.isfinite(z0) and z0 > 0:
        zz = np.geomspace(max(float(z0), 1e-6), float(np.nanmax(z)) * 1.5, 100)
        ax.semilogy(log_law(zz, float(us), float(z0)), zz, "k-", lw=0.9,
                    label="law of the wall, u* = " + format_uncertain(us, a.get("fitted_shear_velocity_error", math.nan), "m s$^{-1}$"))
    h = a.get("saltation_layer_height")
    if h is not None and np.isfinite(h):
        ax.axhline(float(h), color="0.5", ls=":", lw=0.8, label="top of the saltation layer")
    ax.set_xlabel(label("profile_wind_speed", "wind speed u"))
    ax.set_ylabel(label("profile_height", "height z"))
    _legend(ax, loc="upper left")
    return ax


@styled
def plot_variables(ds: xr.Dataset, dim: str, width="full", limit: int = 6):
    """Every 1-D numeric variable along ``dim`` (at most ``limit``), one panel each; returns the figure.

    The figure of an output whose kind has no figure of its own (or lacks
    what those figures need). Labels and units come from the variables'
    attributes.
    """
    names = [str(n) for n, v in ds.data_vars.items()
             if v.dims == (dim,) and np.issubdtype(v.dtype, np.number) and np.any(np.isfinite(v.values))][:limit]
    n = max(len(names), 1)
    ncol = 2 if n > 1 else 1
    nrow = int(math.ceil(n / ncol))
    fig, axes = new_figure(width, 0.45 * nrow if ncol == 2 else 0.62, nrow, ncol, squeeze=False)
    x = ds[dim].values if dim in ds.coords else np.arange(ds.sizes[dim])
    xu = ds[dim].attrs.get("units", "1") if dim in ds.coords else "1"
    xl = ds[dim].attrs.get("long_name", dim) if dim in ds.coords else f"{dim} index"
    for ax, name in zip(axes.ravel(), names):
        v = ds[name]
        ax.plot(x, v.values, "o-" if ds.sizes[dim] <= 40 else "-", ms=3, label=v.attrs.get("long_name", name))
        ax.set_ylabel(label(name, v.attrs.get("long_name", name), v.attrs.get("units", "1")))
        ax.set_xlabel(label(dim, xl, xu))
        ax.legend(loc="best")
    for ax in axes.ravel()[len(names):]:
        ax.set_visible(False)
    return fig
