"""Step control of the trajectories against one step throughout: steady states and step responses.

For ``trajectory.aloft_step_factor`` F (default: 3, the model's default)
against 1 (one step throughout), default sand, prints

1. the steady mass flux and bed stress at u* = 0.3 ... 0.7 m/s and their
   relative differences (the default must keep the flux within 0.5 %);
2. the response to steps of u* 0.4 -> 0.5 and 0.5 -> 0.4 m/s (and
   0.3 -> 0.6 -> 0.3 m/s): the flux 0.1 s after the step and the e-folding
   time of the flux's approach to its new value (linear between steps);
   they must agree within 3 %;
3. the CPU time of each run (this process only), and the load average.

    python benchmarks/bench_gusts_steps.py [--factor 3] [--reuse-tolerance 1e-5]
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np


def model(factor: float, reuse: float, ustar: float, umax: float):
    import saltation as st
    from saltation.model import SaltationModel

    cfg = st.Config.from_dict({"wind": {"shear_velocity": ustar},
                               "trajectory": {"aloft_step_factor": factor, "reuse_tolerance": reuse}})
    return SaltationModel(cfg, max_shear_velocity=umax)


def steady(factor: float, reuse: float, ustar: float) -> tuple[float, float]:
    """Steady flux (kg m-1 s-1) and bed stress (Pa): means over 300 steps after the spin-up."""
    m = model(factor, reuse, ustar, ustar)
    m.spin_up(ustar, 30.0)
    r = m.advance(np.full(300, ustar))
    return float(r.mass_flux.mean()), float(r.bed_shear_stress.mean())


def step(factor: float, reuse: float, a: float, b: float) -> tuple[float, float]:
    """Flux 0.1 s after a step of u* from ``a`` to ``b`` (kg m-1 s-1) and the e-folding time (s)."""
    from saltation.experiments.response import crossing_time

    m = model(factor, reuse, a, max(a, b))
    m.spin_up(a, 30.0)
    q0 = m.mass_flux
    q = m.advance(np.full(m.steps_for(3.0), b)).mass_flux
    # the e-folding time: 1 - 1/e of the change covered, from the step at t = 0 (flux sample k at (k + 1) dt)
    frac = np.concatenate(([0.0], (q - q0) / (q[-1] - q0)))
    t_e = crossing_time(m.dt * np.arange(frac.size), frac, 1.0 - math.exp(-1.0))
    return float(q[int(round(0.1 / m.dt)) - 1]), float(t_e)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--factor", type=float, default=3.0)
    ap.add_argument("--reuse-tolerance", type=float, default=1e-5)
    args = ap.parse_args()
    f, rt = args.factor, args.reuse_tolerance
    print(f"load average at start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; factor {f:g} against 1, "
          f"reuse tolerance {rt:g}")
    for u in (0.3, 0.4, 0.5, 0.6, 0.7):
        t0 = time.process_time()
        q1, s1 = steady(1.0, rt, u)
        t1 = time.process_time()
        qf, sf = steady(f, rt, u)
        t2 = time.process_time()
        print(f"steady u* = {u:.2f} m/s: flux {q1:.6f} / {qf:.6f} kg/m/s ({qf / q1 - 1:+.2e}), bed stress "
              f"{s1:.5f} / {sf:.5f} Pa ({sf / s1 - 1:+.2e}); CPU {t1 - t0:.1f} / {t2 - t1:.1f} s")
    for a, b in ((0.4, 0.5), (0.5, 0.4), (0.3, 0.6), (0.6, 0.3)):
        q1, e1 = step(1.0, rt, a, b)
        qf, ef = step(f, rt, a, b)
        print(f"step {a:.1f} -> {b:.1f} m/s: flux after 0.1 s {q1:.5f} / {qf:.5f} kg/m/s ({qf / q1 - 1:+.2e}); "
              f"e-folding time {e1:.4f} / {ef:.4f} s ({ef / e1 - 1:+.2e})")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
