"""Ejecta against bed depth (with a confidence interval), and against the early stop, 3-D defaults.

Checks of the 3-D set-up with the default settings (``DemParameters(dimensions=3)``:
1 mm spheres, 850 of them, absorbing floor on, T/20, stop at the quiet bed):

- **depth**: the default bed against one twice as deep (1700 spheres), the
  same impacts (speed, angle, aim points) on ``--beds`` beds of each; the
  mean ejecta count should change by less than 10 %. The relative change
  r - 1 = mean(deep) / mean(default) - 1 is given with 90 % and 95 %
  confidence intervals from the standard errors of the two means
  (delta method on log r); the 90 % interval inside +-10 % is the
  equivalence test (two one-sided tests at the 5 % level) that the change is
  smaller than 10 %. Two standard errors are shown: from the impacts
  (impacts independent) and from the bed means (beds as the unit, which
  also holds when beds differ); the verdict uses the larger.
- **early stop**: the same impacts followed to the quiet bed (default) and for
  the full ``impact_duration``; the statistics should not change.

Speed: the default 9 m s-1 (91 sqrt(g D) at 1 mm, near the fastest impact the
overlap limit allows with k_n = 1e4 N m-1) at 11 degrees gives about twice
the ejecta of 6 m s-1 with a smaller relative spread per impact, so fewer
impacts resolve a 10 % change; faster impacts also reach deeper into the bed,
the harder case for depth convergence.

Run: ``python benchmarks/bench_dem3d_depth.py [--impacts 50] [--beds 4] [--workers 2] [--speed 9] [--only default,deep]``
(``--only`` picks among ``default``, ``deep``, ``deeper`` (3400 spheres, about 28 D), ``full`` (no early stop)
and ``open`` (no absorbing floor)).
Beds come from the bed cache when they were made before.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import replace

import numpy as np

Z90 = 1.6448536269514722
Z95 = 1.959963984540054


def stats(ds) -> dict:
    n = ds["ejecta_count"].values
    reb = ds["rebounded"].values == 1
    return {
        "ejecta": float(n.mean()), "ejecta_se": float(n.std(ddof=1) / np.sqrt(n.size)),
        "p_rebound": float(reb.mean()),
        "restitution": float(np.mean(ds["rebound_speed"].values[reb] / ds["impact_speed"].values[reb])),
        "ejection_speed": float(ds["ejection_speed"].values.mean()) if ds.sizes["ejectum"] else float("nan"),
        "follow_ms": 1e3 * float(ds.attrs["campaign_mean_follow_time"]),
    }


def per_bed(ds) -> np.ndarray:
    """Ejecta counts as a (beds, impacts) array."""
    n = ds["ejecta_count"].values
    beds = ds["bed_index"].values
    return np.array([n[beds == b] for b in np.unique(beds)], dtype=float)


def relative_change(a: np.ndarray, b: np.ndarray) -> dict:
    """Relative change of the mean count from ``a`` to ``b`` ((beds, impacts) arrays) with confidence intervals.

    Standard errors of each mean: from the impacts (sd / sqrt(all impacts))
    and from the bed means (sd of bed means / sqrt(beds)); the larger is used.
    The interval is exp(log r +- z se(log r)) - 1 with
    se(log r)^2 = (se_a / m_a)^2 + (se_b / m_b)^2.
    """
    out = {}
    ma, mb = float(a.mean()), float(b.mean())
    se_imp = [float(x.std(ddof=1) / math.sqrt(x.size)) for x in (a, b)]
    se_bed = [float(x.mean(axis=1).std(ddof=1) / math.sqrt(x.shape[0])) if x.shape[0] > 1 else 0.0 for x in (a, b)]
    se = [max(u, v) for u, v in zip(se_imp, se_bed)]
    lr = math.log(mb / ma)
    sl = math.hypot(se[0] / ma, se[1] / mb)
    out.update(change=mb / ma - 1.0, se_impacts=se_imp, se_beds=se_bed, se_log=sl,
               ci90=(math.exp(lr - Z90 * sl) - 1.0, math.exp(lr + Z90 * sl) - 1.0),
               ci95=(math.exp(lr - Z95 * sl) - 1.0, math.exp(lr + Z95 * sl) - 1.0))
    out["within_10"] = bool(-0.1 < out["ci90"][0] and out["ci90"][1] < 0.1)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--impacts", type=int, default=50, help="impacts per bed")
    ap.add_argument("--beds", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--speed", type=float, default=9.0)
    ap.add_argument("--angle", type=float, default=11.0)
    ap.add_argument("--only", default="default,deep", help="comma-separated subset of default, deep, deeper, full, open")
    args = ap.parse_args(argv)
    from saltation.dem import DemParameters, run_campaign

    base = DemParameters(dimensions=3)
    every = {
        "default": ("default (850)", base),
        "deep": ("deep (1700)", replace(base, grains=2 * base.grains)),
        "deeper": ("deeper (3400)", replace(base, grains=4 * base.grains)),
        "full": ("no early stop (850)", replace(base, quiet_after=base.impact_duration)),
        "open": ("no absorbing floor (850)", replace(base, absorbing_floor=False)),
    }
    runs = dict(every[k] for k in args.only.split(","))
    print(f"{args.speed:g} m/s, {args.angle:g} deg, {args.beds} beds x {args.impacts} impacts per set-up, "
          f"{args.workers} worker(s); load average {os.getloadavg()[0]:.1f}", flush=True)
    out, counts = {}, {}
    t_all = time.perf_counter()
    for name, p in runs.items():
        t0 = time.perf_counter()
        c0 = time.process_time()
        ds = run_campaign(p, speeds=[args.speed], angles=[args.angle], beds=args.beds, impacts=args.impacts, seed=0,
                          workers=args.workers)
        out[name] = stats(ds)
        counts[name] = per_bed(ds)
        print(f"{name:26s} " + " ".join(f"{k} {v:.3g}" for k, v in out[name].items())
              + f"  bed means {np.round(counts[name].mean(axis=1), 2).tolist()}"
              + f"  ({time.perf_counter() - t0:.0f} s wall, {time.process_time() - c0:.0f} s CPU in this process)", flush=True)
    for lo, hi in (("default (850)", "deep (1700)"), ("deep (1700)", "deeper (3400)")):
        if lo not in counts or hi not in counts:
            continue
        r = relative_change(counts[lo], counts[hi])
        a, b = counts[lo].mean(), counts[hi].mean()
        print(f"depth doubled, {lo} -> {hi}: ejecta {a:.2f} -> {b:.2f}: change {100 * r['change']:+.1f} %, "
              f"90 % CI [{100 * r['ci90'][0]:+.1f}, {100 * r['ci90'][1]:+.1f}] %, "
              f"95 % CI [{100 * r['ci95'][0]:+.1f}, {100 * r['ci95'][1]:+.1f}] % "
              f"(s.e. of the means from impacts {r['se_impacts'][0]:.2f} / {r['se_impacts'][1]:.2f}, "
              f"from bed means {r['se_beds'][0]:.2f} / {r['se_beds'][1]:.2f})")
        print("within 10 % (90 % CI inside +-10 %, two one-sided tests at 5 %): " + ("yes" if r["within_10"] else "not shown"))
    d = out.get("default (850)", {}).get("ejecta")
    if d is not None and "no early stop (850)" in out:
        q = out["no early stop (850)"]["ejecta"]
        print(f"early stop: ejecta {d:.2f} vs {q:.2f} followed to the end ({100 * (d - q) / q:+.1f} %)")
    print(f"total {time.perf_counter() - t_all:.0f} s wall; load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
