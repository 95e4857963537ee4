"""Grain trajectories for all lift-off classes at once, and their Green's functions.

Forces (Anderson & Haff 1990): weight and drag,

    M dU/dt = M g + 0.5 rho_a C_d(Re) A |U_rel| U_rel,   A = pi D^2/4,
    U_rel = (u(z) - u_p, -w_p),   Re = |U_rel| D / nu.

Each trajectory is integrated with classical fourth-order Runge-Kutta (or
Heun's second-order method) at ``dt = t_hop / steps`` with
``t_hop = 2 w0 / g`` (the source's 100 steps per hop) from z = 0 until it re-impacts the bed, through a wind profile given on
the log-spaced height grid (zero below z0, log law above the grid).

Per class it returns the hop statistics and three Green's functions on the
height cells, per launched grain: the time spent in each cell (s; gives the
concentration), the horizontal speed gained in each cell (m s-1; times the
grain mass, the momentum extracted from the air, i.e. the body force), and
the horizontal distance covered in each cell (m; gives the mass flux
density). Multiplied by a launch rate N (m-2 s-1) and the grain mass M (kg)
and divided by the cell height they give concentration (kg m-3), body force
(N m-3) and mass-flux density (kg m-2 s-1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._trajectory_kernels import (
    N_OPT, O_ALOFT, O_LIFT, O_SIG_U, O_SIG_W, O_SPIN, O_SPIN_TIME, O_TL, integrate_classes,
)
from .physics.drag import DRAG_LAW_CODES

#: integrator name -> order used by the kernel
INTEGRATOR_ORDER = {"rk4": 4, "heun": 2}


@dataclass(frozen=True)
class Hops:
    """Hop statistics and Green's functions of ``ncls`` lift-off classes.

    Attributes
    ----------
    hop_time, hop_length, hop_height : (ncls,) arrays
        s, m, m.
    impact_u, impact_w : (ncls,) arrays
        Impact velocity components, m s-1 (``impact_w`` < 0).
    time_per_cell, speed_gain_per_cell, distance_per_cell : (ncls, nz-1) arrays
        Green's functions per launched grain: s, m s-1, m.
    """

    hop_time: np.ndarray
    hop_length: np.ndarray
    hop_height: np.ndarray
    impact_u: np.ndarray
    impact_w: np.ndarray
    time_per_cell: np.ndarray
    speed_gain_per_cell: np.ndarray
    distance_per_cell: np.ndarray

    @property
    def impact_speed(self) -> np.ndarray:
        """Impact speed, m s-1."""
        return np.hypot(self.impact_u, self.impact_w)

    @property
    def impact_angle(self) -> np.ndarray:
        """Impact angle below the horizontal, degrees."""
        return np.degrees(np.arctan2(-self.impact_w, self.impact_u))


def trajectories(
    w0: np.ndarray,
    u0: np.ndarray,
    z: np.ndarray,
    wind: np.ndarray,
    *,
    diameter: float,
    grain_density: float,
    air_density: float,
    kinematic_viscosity: float,
    g: float,
    shear_velocity: float = 0.0,
    drag_law: str = "ferguson-church",
    steps_per_hop: int = 100,
    von_karman: float = 0.40,
    integrator: str = "heun",
    options: np.ndarray | None = None,
    noise: np.ndarray | None = None,
) -> Hops:
    """Integrate the trajectories of all classes through the wind.

    Parameters
    ----------
    w0, u0 : (ncls,) array
        Vertical (> 0) and horizontal lift-off speeds, m s-1.
    z : (nz,) array
        Geometric height grid, m (``z[0]`` = z0).
    wind : (nz,) or (ncls, nz) array
        Wind speed at the nodes, m s-1: one profile for all, or one per class.
    diameter : float
        Grain diameter, m.
    grain_density, air_density : float
        kg m-3.
    kinematic_viscosity : float
        m2 s-1.
    g : float
        m s-2.
    shear_velocity : float
        u* used to extend the wind above the grid by the log law, m s-1.
    drag_law : str
        Name in :data:`saltation.physics.drag.DRAG_LAW_CODES`.
    steps_per_hop : int
        RK4 steps per vacuum hop time.
    von_karman : float
        k.
    integrator : {"heun", "rk4"}
        Heun's second-order method (the model's default) or classical
        fourth-order Runge-Kutta.
    options : (ncls, N_OPT) array, optional
        Optional forces of each class (:func:`force_options`); weight and
        drag only when not given.
    noise : (ncls, members, maxsteps, 2) array, optional
        Normal numbers of the turbulent fluctuations (:func:`trajectory_noise`).

    Returns
    -------
    Hops

    Examples
    --------
    A vacuum hop (no air) is the parabola: t = 2 w0/g, L = 2 u0 w0/g.

    >>> z = np.geomspace(1e-5, 1.0, 50)
    >>> h = trajectories(np.array([1.0]), np.array([0.5]), z, np.zeros(50), diameter=2.5e-4,
    ...                  grain_density=2650.0, air_density=0.0, kinematic_viscosity=1.5e-5, g=9.81)
    >>> round(float(h.hop_time[0]), 6), round(float(h.hop_length[0]), 6)
    (0.203874, 0.101937)
    """
    w0 = np.ascontiguousarray(w0, dtype=np.float64)
    u0 = np.ascontiguousarray(u0, dtype=np.float64)
    z = np.ascontiguousarray(z, dtype=np.float64)
    ncls = w0.shape[0]
    nz = z.shape[0]
    wind = np.asarray(wind, dtype=np.float64)
    profiles = np.ascontiguousarray(np.broadcast_to(wind, (ncls, nz)))
    T = np.zeros((ncls, nz - 1))
    P = np.zeros((ncls, nz - 1))
    Q = np.zeros((ncls, nz - 1))
    stats = np.zeros((ncls, 6))
    opt = np.ascontiguousarray(force_options(ncls) if options is None else options, dtype=np.float64)
    if noise is None:
        noise = np.zeros((ncls, 1, 1, 2))
    integrate_classes(
        w0, u0, profiles, z, float(shear_velocity), float(von_karman), float(diameter), float(grain_density),
        float(air_density), float(kinematic_viscosity), float(g), DRAG_LAW_CODES[drag_law], int(steps_per_hop),
        INTEGRATOR_ORDER[integrator], T, P, Q, stats, opt, np.ascontiguousarray(noise, dtype=np.float64),
    )
    return Hops(stats[:, 0], stats[:, 1], stats[:, 2], stats[:, 3], stats[:, 4], T, P, Q)


def force_options(
    ncls: int,
    *,
    lift: bool = False,
    spin: np.ndarray | float = 0.0,
    spin_decay_time: float = math.inf,
    turbulence: tuple[float, float] = (0.0, 0.0),
    time_scale: float = 0.0,
    aloft_step_factor: float = 1.0,
) -> np.ndarray:
    """Options vector of the forces beyond weight and drag and of the step control, one row per class.

    Parameters
    ----------
    ncls : int
        Number of classes.
    lift : bool
        Shear lift (Saffman 1965 with Mei 1992).
    spin : float or (ncls,) array
        Spin at lift-off, rad s-1 (> 0: forward, top-spin rotation); Magnus
        force (Rubinow & Keller 1961) when non-zero.
    spin_decay_time : float
        e-folding time of the spin in flight, s.
    turbulence : (float, float)
        Standard deviations of the horizontal and vertical velocity
        fluctuations of the air seen by a grain, in units of u*.
    time_scale : float
        Lagrangian time-scale coefficient c: T_L = c max(z, D) / u*.
    aloft_step_factor : float
        Integration step above the near-bed layer (heights above
        ``NEAR_BED_FRACTION`` = 0.3 of the vacuum hop height) as a multiple
        (>= 1) of the near-bed step t_vac / ``steps_per_hop``; 1: one step
        throughout (the default here; ``trajectory.aloft_step_factor`` of
        the model is 3 by default).

    Returns
    -------
    (ncls, N_OPT) array
    """
    opt = np.zeros((ncls, N_OPT))
    opt[:, O_LIFT] = 1.0 if lift else 0.0
    opt[:, O_SPIN] = spin
    opt[:, O_SPIN_TIME] = spin_decay_time
    opt[:, O_SIG_U], opt[:, O_SIG_W] = turbulence
    opt[:, O_TL] = time_scale
    if not (aloft_step_factor >= 1.0 and math.isfinite(aloft_step_factor)):
        raise ValueError(f"aloft_step_factor must be a finite number >= 1, not {aloft_step_factor!r}")
    opt[:, O_ALOFT] = aloft_step_factor
    return opt


def trajectory_noise(ncls: int, members: int, steps_per_hop: int, seed: int) -> np.ndarray:
    """Standard normal numbers for ``members`` seeded trajectories of each class.

    One pair (horizontal, vertical) per integration step, for the longest
    hop the integrator allows (4 ``steps_per_hop`` + 10 steps); drawn once
    from ``numpy.random.default_rng(seed)``, so the ensemble is a fixed set
    of realisations (reproducible, and smooth in the wind).
    """
    rng = np.random.default_rng(seed)
    return rng.standard_normal((ncls, members, 4 * steps_per_hop + 10, 2))


def vacuum_hop(w0: float, u0: float, g: float) -> tuple[float, float, float]:
    """Analytic vacuum hop: time 2 w0/g (s), length 2 u0 w0/g (m), height w0^2/(2g) (m)."""
    return 2.0 * w0 / g, 2.0 * u0 * w0 / g, w0 * w0 / (2.0 * g)


def hop_time_estimate(w0: np.ndarray, g: float) -> np.ndarray:
    """Vacuum hop time 2 w0 / g (s), an upper bound of the hop time with drag."""
    return 2.0 * np.asarray(w0) / g


def cell_heights(z: np.ndarray) -> np.ndarray:
    """Cell thicknesses (m); cell 0 spans [0, z_1] since it also holds the sublayer below z0."""
    dz = np.diff(z).copy()
    dz[0] = z[1]
    return dz


def cell_centres(z: np.ndarray) -> np.ndarray:
    """Geometric cell centres sqrt(z_c z_{c+1}) (m)."""
    return np.sqrt(z[:-1] * z[1:])


def lift_off_velocity(w0: np.ndarray, angle_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal and vertical lift-off velocity (m s-1) of speed bins given by their vertical speed."""
    a = math.radians(angle_deg)
    return np.asarray(w0) / math.tan(a), np.asarray(w0)
