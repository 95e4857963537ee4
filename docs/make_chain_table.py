"""The chain from grain properties to the saltation layer: the steady layer of 250 um sand with each splash.

For each splash function (the fit of this package's 3-D DEM at 250 um,
``dem3d-250um``; the fit of its 2-D DEM, ``DEM_2D`` of
``docs/make_validation.py``; the source's ``anderson-haff``; Kok & Renno's
``kok-renno-2009``) the model runs quartz sand of 0.25 mm on Earth to steady
state at u* = 0.3, 0.45 and 0.6 m/s (the steady runs of
``docs/make_validation.py``) and through the hysteresis loop
(:func:`saltation.experiments.hysteresis.hysteresis`) for the impact
threshold. Nothing is tuned: the table reports what each splash gives.

Writes the table between the ``<!-- chain-table:start -->`` and
``<!-- chain-table:end -->`` markers of ``docs/validation.md`` (which
``docs/make_validation.py`` keeps) and ``docs/chain-table.json``.

Run: ``python docs/make_chain_table.py`` (about 5 min on one core);
``--docs-only`` rewrites the table from ``docs/chain-table.json``;
``--only TEXT`` recomputes only the rows whose label contains TEXT.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS))

import make_validation as mv  # noqa: E402  (its steady runs and its 2-D DEM fit, reused)

import saltation as st  # noqa: E402
from saltation.experiments.hysteresis import hysteresis  # noqa: E402

OUT = DOCS / "validation.md"
RESULTS = DOCS / "chain-table.json"
USTARS = (0.3, 0.45, 0.6)
DIAMETER = 250e-6


def columns(folder: Path) -> list[tuple[str, dict]]:
    """(label, config overrides) of every row of the table."""
    return [
        ("3-D DEM fit at 250 um (`dem3d-250um`)", {"splash": {"model": "dem3d-250um"}}),
        ("2-D DEM fit (1 mm, scaled)", {"splash": {"model": mv._splash_file(mv.DEM_2D, folder)}}),
        ("`anderson-haff` (the source)", {"splash": {"model": "anderson-haff"}}),
        ("`kok-renno-2009`", {"splash": {"model": "kok-renno-2009"}}),
    ]


def compute(only: str | None = None) -> dict:
    """Steady layers and thresholds of every splash (SI units); ``only``: the rows whose label contains it."""
    out: dict = {}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for label, over in columns(Path(tmp)):
            if only is not None and only not in label:
                continue
            runs = [mv.steady(over, DIAMETER, u) for u in USTARS]
            hy = hysteresis(st.Config.from_dict(mv._merge({"grain": {"diameter": DIAMETER}}, over)))
            out[label] = {
                "q": [r["q"] for r in runs], "h": [r["h"] for r in runs], "u2": [r["u2"] for r in runs],
                "tau": [r["tau"] for r in runs], "steady": [bool(r["steady"]) for r in runs],
                "impact_threshold": float(hy.attrs["impact_threshold_shear_velocity"]),
                "threshold_ratio": float(hy.attrs["threshold_ratio"]),
            }
            print(f"{label}: done at {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return out


def _triple(vals, fmt: str, scale: float = 1.0) -> str:
    return " / ".join(format(v * scale, fmt) for v in vals)


def table(res: dict) -> str:
    """Markdown of the chain table."""
    us = " / ".join(f"{u:g}" for u in USTARS)
    lines = [
        "## The chain: grain properties to the saltation layer",
        "",
        "The steady saltation layer of quartz sand of 0.25 mm on Earth with each splash function, from "
        "`python docs/make_chain_table.py`. The 3-D DEM fit comes from grain properties alone "
        "([dem.md](dem.md)); the other splash functions are the 2-D DEM fit, the source's and COMSALT's. "
        f"Where three values are given they are at u* = {us} m/s. Nothing is tuned.",
        "",
        "| splash | q at u* = 0.3 (kg m-1 s-1) | q at 0.45 | q at 0.6 | flux e-folding height (mm) | "
        "wind at 2 mm (m/s) | bed stress / tau_c | impact / fluid threshold |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, r in res.items():
        q = [f"{v:.4f}" + ("" if s else " (not steady)") for v, s in zip(r["q"], r["steady"])]
        lines.append(
            f"| {label} | {q[0]} | {q[1]} | {q[2]} | {_triple(r['h'], '.1f', 1e3)} | {_triple(r['u2'], '.2f')} | "
            f"{_triple(r['tau'], '.2f')} | {r['threshold_ratio']:.2f} |"
        )
    lines += [
        "",
        "Flux e-folding height: the least-squares e-folding height of the mass-flux density above its peak "
        "(`mass_flux_decay_height`); wind at 2 mm: the steady wind speed; bed stress: the fluid shear "
        "stress at the bed over the fluid threshold stress; impact / fluid threshold: the lowest u* that "
        "sustains transport on the way down the hysteresis loop over the fluid threshold u*.",
    ]
    return "\n".join(lines)


def write(res: dict) -> None:
    """Put the table between the markers of docs/validation.md."""
    doc = OUT.read_text()
    a, b = mv.START, mv.END
    if a not in doc or b not in doc:
        raise SystemExit(f"{OUT}: markers {a} ... {b} not found")
    doc = doc[: doc.index(a) + len(a)] + "\n" + table(res) + "\n" + doc[doc.index(b):]
    OUT.write_text(doc)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--docs-only", action="store_true", help="rewrite the table from docs/chain-table.json")
    ap.add_argument("--only", default=None, help="recompute only the rows whose label contains this text, "
                    "keeping the others of docs/chain-table.json (e.g. --only dem3d)")
    args = ap.parse_args()
    if args.docs_only:
        res = json.loads(RESULTS.read_text())
    elif args.only:
        old = json.loads(RESULTS.read_text())
        new = compute(args.only)
        if not new:
            raise SystemExit(f"--only {args.only!r}: no row of the table has it in its label")
        res = {**old, **new}  # the rows keep their order
        RESULTS.write_text(json.dumps(res, indent=1))
    else:
        res = compute()
        RESULTS.write_text(json.dumps(res, indent=1))
    write(res)
    print(table(res))


if __name__ == "__main__":
    main()
