"""The shipped 3-D splash fit at 250 um (``dem3d-250um``): its parameters and how its laws meet the DEM at every speed.

Refits ``saltation/data/splash_dem3d_250um.nc`` (the campaign behind the
preset; nothing else is read) with and without the rebound and ejection
thresholds, and writes between the ``<!-- dem3d-fit:start -->`` and
``<!-- dem3d-fit:end -->`` markers of ``docs/dem.md``:

- the fitted parameters with their 95 % bootstrap intervals (200
  replicates, seed 0: the values of the preset);
- per impact speed (all angles together, and at each angle): the DEM's
  rebound fraction and mean ejecta number against the fitted laws, with
  and without the thresholds, so the low-speed end of the family can be
  judged.

Run: ``python docs/make_dem3d_fit.py`` (about 1 min on one core).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from saltation.data import data_path
from saltation.splash.fitting import ATTRIBUTES, fit_splash

DOC = Path(__file__).resolve().parent / "dem.md"
START, END = "<!-- dem3d-fit:start -->", "<!-- dem3d-fit:end -->"
G = 9.81

#: (symbol, unit) of each parameter in the table
SYMBOLS = {
    "rebound_probability_max": ("p_max", ""),
    "rebound_probability_scale": ("v_p", " sqrt(g D)"),
    "rebound_probability_threshold": ("x_r", " sqrt(g D)"),
    "rebound_speed_ratio_mean": ("b", ""),
    "rebound_speed_ratio_angle_slope": ("k_b", ""),
    "rebound_speed_ratio_width": ("c", ""),
    "rebound_angle": ("theta_r", " deg"),
    "ejecta_number_coefficient": ("f", ""),
    "ejecta_number_exponent": ("n_e", ""),
    "ejecta_number_angle_exponent": ("n_a", ""),
    "ejecta_number_threshold": ("x_t", " sqrt(g D)"),
    "ejection_speed_coefficient": ("h", " sqrt(g D)"),
    "ejection_speed_exponent": ("m_e", ""),
    "ejection_angle": ("theta_e", " deg"),
}


def _fmt(v: float) -> str:
    return f"{v:.3g}" if math.isfinite(v) else "-"


def tables(ds: xr.Dataset) -> str:
    """Markdown of the parameter table and the speed-by-speed check."""
    fit = fit_splash(ds, G, n_bootstrap=200, seed=0)
    free = fit_splash(ds, G, n_bootstrap=0, thresholds=False)
    lines = [
        f"Fit of the {fit.n_impacts} impacts and {fit.n_ejecta} ejecta of `splash_dem3d_250um.nc` "
        "(`python docs/make_dem3d_fit.py`; 95 % percentile bootstrap over impacts within each speed and angle, "
        "200 replicates, seed 0):",
        "",
        "| parameter | attribute | value | 95% interval |",
        "|---|---|---|---|",
    ]
    for k, (sym, unit) in SYMBOLS.items():
        lines.append(f"| {sym} | `{ATTRIBUTES[k]}` | {_fmt(fit.values[k])}{unit} | "
                     f"[{_fmt(fit.ci_low[k])}, {_fmt(fit.ci_high[k])}] |")
    s = fit.scale_speed
    V = ds["impact_speed"].values
    A = ds["impact_angle"].values
    reb = ds["rebounded"].values.astype(float)
    n = ds["ejecta_count"].values.astype(float)
    lines += [
        "",
        "Per impact speed, over the three angles (each row 3 x "
        f"{int(np.sum((V == V[0]) & (A == A[0])))} impacts): the DEM's rebound fraction and mean ejecta number "
        "against the fitted laws with the thresholds (the preset) and without them (`thresholds=False`):",
        "",
        "| V (m/s) | V / sqrt(g D) | rebound fraction DEM | fit | fit without threshold | ejecta DEM | fit | "
        "fit without threshold |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for v in np.unique(V):
        sel = V == v
        a = A[sel]
        p_fit = float(np.mean(fit.rebound_probability(np.full(a.size, v))))
        p_free = float(np.mean(free.rebound_probability(np.full(a.size, v))))
        n_fit = float(np.mean(fit.ejecta_number(np.full(a.size, v), a)))
        n_free = float(np.mean(free.ejecta_number(np.full(a.size, v), a)))
        lines.append(f"| {v:g} | {v / s:.1f} | {reb[sel].mean():.2f} | {p_fit:.2f} | {p_free:.2f} | "
                     f"{n[sel].mean():.2f} | {n_fit:.2f} | {n_free:.2f} |")
    lines += [
        "",
        "Ejecta per impact at each angle (DEM / fit with thresholds):",
        "",
        "| V (m/s) | " + " | ".join(f"{a:g} deg" for a in np.unique(A)) + " |",
        "|---|" + "---|" * np.unique(A).size,
    ]
    for v in np.unique(V):
        cells = []
        for a in np.unique(A):
            sel = (V == v) & (A == a)
            cells.append(f"{n[sel].mean():.2f} / {float(fit.ejecta_number(v, a)):.2f}")
        lines.append(f"| {v:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    ds = xr.load_dataset(data_path("splash_dem3d_250um.nc"))
    text = tables(ds)
    doc = DOC.read_text()
    if START not in doc or END not in doc:
        raise SystemExit(f"{DOC}: markers {START} ... {END} not found")
    DOC.write_text(doc[: doc.index(START) + len(START)] + "\n" + text + "\n" + doc[doc.index(END):])
    print(text)


if __name__ == "__main__":
    main()
