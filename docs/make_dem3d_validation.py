"""Validate the 3-D DEM against Beladjine et al. (2007) and Rice et al. (1995) / Willetts & Rice (1989).

Runs, with material constants from the literature and nothing fitted to a
splash dataset:

- **PVC beads, 26 m/s** (Beladjine et al. 2007): d = 6 mm, Hertz-Mindlin,
  impact angles 10-90 degrees, 3-D and 2-D on the same set-up;
- **sand, 3.3 m/s** (Rice et al. 1995; Willetts & Rice 1989): a log-normal
  quartz bed of median 0.3 mm (0.25-0.35 mm within one geometric s.d.),
  impact angles 11 and 15 degrees, 3-D and 2-D.

Writes ``docs/dem3d-validation.json``, the figures ``docs/img/dem3d-*.png``
and the tables between the ``<!-- dem3d-validation:start -->`` and
``<!-- dem3d-validation:end -->`` markers of ``docs/dem.md``.

Run: ``python docs/make_dem3d_validation.py [--impacts N] [--beds N] [--workers N] [--only beladjine|sand]``
(``--docs-only`` redraws from the stored results).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from saltation.dem import DemParameters
from saltation.dem.campaign import run_campaign

HERE = Path(__file__).resolve().parent

#: rigid PVC: Young's modulus 3.0 GPa and Poisson ratio 0.38 (mid-range handbook values, e.g. Mark, Physical
#: Properties of Polymers Handbook, 2007: 2.4-4.1 GPa, 0.37-0.40), density 1380 kg m-3 (same source, 1.30-1.45);
#: restitution 0.87 and friction 0.25: cellulose-acetate spheres, the polymer spheres whose collision properties
#: Foerster et al. (1994, Phys. Fluids 6, 1108) measured (Beladjine et al. do not give theirs).
PVC = dict(diameter=6e-3, density=1380.0, contact_model="hertz-mindlin", youngs_modulus=3.0e9, poisson_ratio=0.38,
           restitution=0.87, friction=0.25, time_step_fraction=0.1)
#: quartz sand: density 2650 kg m-3 (quartz, e.g. CRC Handbook of Chemistry and Physics), the source's contact
#: constants (Anderson & Haff 1990: k_n = 1e4 N m-1, e = 0.7, mu = 0.5; the stiffness is far below that of quartz,
#: E = 70-95 GPa, as in most DEM of sand: the contact time, 2.6 us, stays far below the impact time D / V = 90 us,
#: while Hertz contacts with quartz's modulus would need 17 times the steps); median 0.3 mm, geometric s.d. 1.18
#: (0.25-0.35 mm = median / and x 1.18). The bed is poured with contacts 100 times softer (a 10 times longer time
#: step) and settled again with the real ones (``settle_stiffness_ratio``, docs/dem.md).
SAND = dict(diameter=3.0e-4, density=2650.0, size_spread=1.18, time_step_fraction=0.05, settle_stiffness_ratio=0.01)
BELADJINE_ANGLES = (10.0, 20.0, 40.0, 60.0, 90.0)
SAND_ANGLES = (11.0, 15.0)
SAND_SPEED = 3.3


def _campaign(kw: dict, dims: int, speeds, angles, beds: int, impacts: int, workers: int, **extra):
    base = dict(kw)
    base.update(extra)
    if dims == 2:
        base.update(dimensions=2, grains=87)
    else:
        base.update(dimensions=3)
    p = DemParameters(**base)
    t0 = _cpu()
    w0 = time.perf_counter()
    ds = run_campaign(p, speeds, angles, beds, impacts, seed=0, workers=workers)
    return ds, _cpu() - t0, time.perf_counter() - w0


def _cpu() -> float:
    """CPU seconds of this process and of its finished worker processes (``--workers`` > 1 runs the impacts there)."""
    import resource

    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _summary(ds) -> dict:
    out = {}
    for a in ds["angle"].values:
        sel = ds["impact_angle"].values == a
        reb = ds["rebounded"].values[sel] == 1
        rs = ds["rebound_speed"].values[sel][reb] / ds["impact_speed"].values[sel][reb]
        ra = ds["rebound_angle"].values[sel][reb]
        n = ds["ejecta_count"].values[sel]
        par = np.repeat(np.arange(ds.sizes["impact"]), ds["ejecta_count"].values)
        es = ds["ejection_speed"].values[np.isin(par, np.nonzero(sel)[0])]
        out[f"{a:g}"] = {
            "impacts": int(sel.sum()),
            "rebound_probability": float(reb.mean()),
            "restitution": float(rs.mean()) if rs.size else math.nan,
            "restitution_sd": float(rs.std()) if rs.size else math.nan,
            "rebound_angle": float(ra.mean()) if ra.size else math.nan,
            "rebound_angle_sd": float(ra.std()) if ra.size else math.nan,
            "ejecta": float(n.mean()),
            "ejecta_given_one": float(n[n > 0].mean()) if np.any(n > 0) else 0.0,
            "ejection_speed": float(es.mean()) if es.size else math.nan,
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--impacts", type=int, default=8)
    ap.add_argument("--beds", type=int, default=1)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--only", choices=["beladjine", "sand"], default=None)
    ap.add_argument("--docs-only", action="store_true", help="only redraw tables and figures from the stored results")
    ap.add_argument("--results", default=str(HERE / "dem3d-validation.json"), help="JSON file of results (merged)")
    args = ap.parse_args()
    res_path = Path(args.results)
    res = json.loads(res_path.read_text()) if res_path.is_file() else {}
    if args.docs_only:
        write_docs(res)
        return
    runs = []
    if args.only in (None, "beladjine"):
        runs += [("beladjine", d, PVC, (26.0,), BELADJINE_ANGLES) for d in (3, 2)]
    if args.only in (None, "sand"):
        runs += [("sand", d, SAND, (SAND_SPEED,), SAND_ANGLES) for d in (3, 2)]
    for name, d, kw, v, a in runs:
        ds, cpu, wall = _campaign(kw, d, v, a, args.beds, args.impacts, args.workers)
        res[f"{name}-{d}d"] = {
            "summary": _summary(ds), "cpu_s": cpu, "wall_s": wall, "beds": args.beds, "impacts": args.impacts,
            "grains": int(ds.attrs["dem_grains"]), "particle_steps": int(ds.attrs["campaign_particle_steps"]),
        }
        print(name, d, f"{cpu:.0f} s CPU", json.dumps(res[f"{name}-{d}d"]), flush=True)
        old = json.loads(res_path.read_text()) if res_path.is_file() else {}
        old.update({k: v for k, v in res.items() if k == f"{name}-{d}d"})
        res_path.write_text(json.dumps(old, indent=1, sort_keys=True))
        res = {**old, **res}
    write_docs(res)


def _data():
    from saltation.data import read_csv

    return read_csv("splash_beladjine2007_v26.csv"), read_csv("splash_rice1995_sand.csv"), read_csv("rebound_willetts_rice1989.csv")


def write_docs(res: dict) -> None:
    """Tables and figures from the stored results."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bel, rice, wr = _data()
    lines = []
    if "beladjine-3d" in res:
        s3 = res["beladjine-3d"]["summary"]
        s2 = res.get("beladjine-2d", {}).get("summary", {})
        lines += [
            "**PVC beads at 26 m/s against Beladjine et al. (2007)** "
            f"({res['beladjine-3d']['beds']} bed x {res['beladjine-3d']['impacts']} impacts per angle; "
            "restitution e = |v_out| / |v_in|, rebound angle in degrees, ejecta per impact):",
            "",
            "| angle | e exp. | e 3-D | e 2-D | rebound angle exp. | 3-D | 2-D | ejecta exp. | 3-D | 2-D |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for i, a in enumerate(bel["theta_in_deg"]):
            k = f"{float(a):g}"
            r3 = s3.get(k, {})
            r2 = s2.get(k, {})
            lines.append(
                f"| {float(a):g} | {float(bel['e_mean'][i]):.2f} | {r3.get('restitution', math.nan):.2f} | "
                f"{r2.get('restitution', math.nan):.2f} | {float(bel['theta_rebound_deg'][i]):.0f} | "
                f"{r3.get('rebound_angle', math.nan):.0f} | {r2.get('rebound_angle', math.nan):.0f} | "
                f"{float(bel['N_ej_mean'][i]):.0f} | {r3.get('ejecta', math.nan):.1f} | {r2.get('ejecta', math.nan):.1f} |"
            )
        lines.append("")
        fig, axs = plt.subplots(1, 3, figsize=(11, 3.3))
        ang = np.array([float(x) for x in bel["theta_in_deg"]])
        for ax, key, col, lab in zip(axs, ("restitution", "rebound_angle", "ejecta"),
                                     ("e_mean", "theta_rebound_deg", "N_ej_mean"),
                                     ("restitution |v_out|/|v_in|", "rebound angle (deg)", "ejecta per impact")):
            ax.plot(ang, [float(x) for x in bel[col]], "ks", label="Beladjine et al. 2007")
            for s, mk, nm in ((s3, "o-", "3-D DEM"), (s2, "^--", "2-D DEM")):
                if s:
                    ax.plot(ang, [s.get(f"{a:g}", {}).get(key, math.nan) for a in ang], mk, label=nm)
            ax.set_xlabel("impact angle (deg)")
            ax.set_ylabel(lab)
        axs[0].legend(fontsize=7)
        fig.suptitle("PVC beads, d = 6 mm, 26 m/s")
        fig.tight_layout()
        (HERE / "img").mkdir(exist_ok=True)
        fig.savefig(HERE / "img" / "dem3d-beladjine.png", dpi=90)
        plt.close(fig)
        lines += ["![PVC beads at 26 m/s: DEM against Beladjine et al. 2007](img/dem3d-beladjine.png)", ""]
    if "sand-3d" in res:
        s3 = res["sand-3d"]["summary"]
        s2 = res.get("sand-2d", {}).get("summary", {})
        med = [i for i, c in enumerate(rice["impactor"]) if c == "medium"]
        r_e = np.mean([float(rice["e"][i]) for i in med])
        r_th = np.mean([float(rice["theta_re_deg"][i]) for i in med])
        r_th_sd = np.mean([float(rice["theta_re_sd"][i]) for i in med])
        r_n = np.mean([float(rice["N_ej"][i]) for i in med])
        r_v = np.mean([float(rice["vn_code_field"][i]) for i in med])
        wmed = [i for i, c in enumerate(wr["impactor"]) if c == "medium"][0]
        lines += [
            f"**Sand at {SAND_SPEED} m/s against Rice et al. (1995, medium sand, 11-12 deg) and Willetts & Rice "
            f"(1989, medium sand, 11.7 deg)** ({res['sand-3d']['beds']} bed(s) x {res['sand-3d']['impacts']} impacts "
            "per angle):",
            "",
            "| quantity | measured | tolerance | 3-D 11 deg | 3-D 15 deg | 2-D 11 deg | 2-D 15 deg |",
            "|---|---|---|---|---|---|---|",
        ]

        def row(name, meas, key, fmt, lo, hi, tol):
            vals = [s.get(k, {}).get(key, math.nan) for s in (s3, s2) for k in ("11", "15")]
            cells = [format(x, fmt) + (" (in)" if lo <= x <= hi else " (out)") for x in vals]
            lines.append(f"| {name} | {meas} | {tol} | " + " | ".join(cells) + " |")

        e_sd = float(wr["e_sd"][wmed])
        row("restitution", f"{r_e:.2f} (Rice); {float(wr['e'][wmed]):.2f} +- {e_sd:.2f} (W&R)", "restitution", ".2f",
            r_e - e_sd, r_e + e_sd, f"+- 1 s.d. = {e_sd:.2f}")
        row("rebound angle (deg)", f"{r_th:.0f} +- {r_th_sd:.0f} (Rice); {float(wr['theta_re_deg'][wmed]):.0f} +- "
            f"{float(wr['theta_re_sd'][wmed]):.0f} (W&R)", "rebound_angle", ".0f", r_th - r_th_sd, r_th + r_th_sd,
            f"+- 1 s.d. = {r_th_sd:.0f}")
        row("ejecta per impact", f"{r_n:.1f} (Rice)", "ejecta", ".2f", 0.7 * r_n, 1.3 * r_n, "30 %")
        row("ejection speed (m/s)", f"{r_v:.2f} (Rice; field meaning unverified)", "ejection_speed", ".2f", 0.7 * r_v,
            1.3 * r_v, "30 %")
        lines.append("")
        fig, axs = plt.subplots(1, 3, figsize=(11, 3.3))
        for ax, key, meas, lab in zip(axs, ("restitution", "rebound_angle", "ejecta"), (r_e, r_th, r_n),
                                      ("restitution", "rebound angle (deg)", "ejecta per impact")):
            ax.axhline(meas, color="k", ls=":", label="Rice et al. 1995 (medium sand)")
            for s, mk, nm in ((s3, "o", "3-D DEM"), (s2, "^", "2-D DEM")):
                if s:
                    ax.plot([11, 15], [s.get(k, {}).get(key, math.nan) for k in ("11", "15")], mk, label=nm)
            ax.set_xlabel("impact angle (deg)")
            ax.set_ylabel(lab)
        axs[1].errorbar([float(wr["theta_in_deg"][wmed])], [float(wr["theta_re_deg"][wmed])],
                        yerr=[float(wr["theta_re_sd"][wmed])], fmt="ks", label="Willetts & Rice 1989")
        axs[0].errorbar([float(wr["theta_in_deg"][wmed])], [float(wr["e"][wmed])], yerr=[float(wr["e_sd"][wmed])], fmt="ks")
        axs[0].legend(fontsize=7)
        axs[1].legend(fontsize=7)
        fig.suptitle(f"quartz sand 0.25-0.35 mm, {SAND_SPEED} m/s")
        fig.tight_layout()
        (HERE / "img").mkdir(exist_ok=True)
        fig.savefig(HERE / "img" / "dem3d-sand.png", dpi=90)
        plt.close(fig)
        lines += ["![Sand at 3.3 m/s: DEM against Rice et al. 1995 and Willetts & Rice 1989](img/dem3d-sand.png)", ""]
    for k in sorted(res):
        r = res[k]
        lines.append(f"- `{k}`: {r['grains']} grains, {r['beds']} bed(s), {r['impacts']} impacts per angle, "
                     f"{r['cpu_s']:.0f} s of CPU ({r['particle_steps'] / max(r['cpu_s'], 1e-9):.3g} particle-steps/s).")
    text = "\n".join(lines)
    md = HERE / "dem.md"
    doc = md.read_text()
    a, b = "<!-- dem3d-validation:start -->", "<!-- dem3d-validation:end -->"
    if a in doc and b in doc:
        doc = doc[: doc.index(a) + len(a)] + "\n" + text + "\n" + doc[doc.index(b):]
        md.write_text(doc)
    print(text)


if __name__ == "__main__":
    main()
