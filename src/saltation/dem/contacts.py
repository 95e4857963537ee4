"""Contact laws of the grain DEM (2-D disks and 3-D spheres), as small pure functions.

The law is the linear spring-dashpot of Cundall & Strack (1979) with a
history-dependent tangential spring, in the form used by Silbert et al.
(2001) and by LAMMPS (``pair_style granular`` with ``hooke`` normal,
``mass_velocity`` damping and ``linear_history`` tangential models).
For a contact of overlap ``delta`` (m), normal relative velocity ``vn``
(m s-1, negative when approaching) and tangential slip velocity ``vt``
(m s-1):

- normal force (N, positive = repulsive) ``F_n = k_n delta - c_n vn`` with
  ``c_n = 2 zeta sqrt(k_n m_eff)`` and ``zeta`` set from the coefficient of
  restitution ``e`` (:func:`damping_ratio`), so that an isolated binary
  collision leaves with exactly ``e`` times its approach speed (the damped
  half-oscillation of a linear oscillator, no clamping of the tensile part of
  the damping force, as in LAMMPS);
- tangential force ``F_t = -k_t xi - c_t vt`` where ``xi`` (m) is the elastic
  tangential displacement accumulated while the contact lasts
  (``xi <- xi + vt dt``), capped at Coulomb's ``mu max(F_n, 0)``; when it
  slips the spring is reset so that alone it carries the cap
  (``xi = -F_t / k_t``), the spring being "severed" as in Anderson & Haff
  (1990). Rolling is free unless ``rolling_friction`` > 0: ``vt`` is the
  slip velocity of the contact points, so a grain rolling without slipping
  feels no tangential force.

In three dimensions (and, identically, in two) the elastic tangential
displacement is a vector: every step it is first rotated onto the current
tangent plane (projected, then rescaled to its former length), then
incremented by the slip times dt, and reset to the Coulomb cap on slip
(:func:`saltation.dem._kernels.contact_law`, the one implementation).

``contact_model = "hertz-mindlin"`` replaces the springs by Hertz's normal
force ``F_n = 4/3 E* sqrt(R*) delta^(3/2)`` and Mindlin's tangential
stiffness ``k_t = 8 G* sqrt(R* delta)``, with the damping of Tsuji et al.
(1992) in the form of Di Renzo & Di Maio (2004), ``c = 2 sqrt(5/6) beta
sqrt(S m*)``, ``beta = -ln e / sqrt(ln^2 e + pi^2)`` and S = 2 E* sqrt(R*
delta) (normal) or k_t (tangential); for grains of one material
``1/E* = 2 (1 - nu^2) / E`` and ``1/G* = 2 (2 - nu) / G`` with
``G = E / (2 (1 + nu))`` (:func:`effective_moduli`).

The helpers below are compiled with numba where the kernels call them;
they are also plain callables from Python.

References
----------
Cundall, P. A. & Strack, O. D. L. (1979) A discrete numerical model for
granular assemblies. Geotechnique 29, 47-65.
Silbert, L. E. et al. (2001) Granular flow down an inclined plane: Bagnold
scaling and rheology. Phys. Rev. E 64, 051302.
Anderson, R. S. & Haff, P. K. (1990) Saltation and suspension of particulate
matter in air (report; impact model section).
Tsuji, Y., Tanaka, T. & Ishida, T. (1992) Lagrangian numerical simulation of
plug flow of cohesionless particles in a horizontal pipe. Powder Technol. 71,
239-250.
Di Renzo, A. & Di Maio, F. P. (2004) Comparison of contact-force models for
the simulation of collisions in DEM-based granular flow codes. Chem. Eng.
Sci. 59, 525-541.
"""

from __future__ import annotations

import math


def damping_ratio(restitution: float) -> float:
    """Damping ratio zeta of a linear spring-dashpot giving restitution ``e``.

    ``e = exp(-pi zeta / sqrt(1 - zeta^2))``, so
    ``zeta = -ln e / sqrt(pi^2 + ln^2 e)``.

    Parameters
    ----------
    restitution : float
        Coefficient of restitution e in (0, 1] (dimensionless).

    Returns
    -------
    float
        zeta (dimensionless), 0 for ``e = 1``.
    """
    le = math.log(restitution)
    return -le / math.sqrt(math.pi * math.pi + le * le)


def normal_damping(restitution: float, stiffness: float, effective_mass: float) -> float:
    """Dashpot coefficient ``c_n`` (N s m-1) for restitution ``e``.

    ``c_n = 2 zeta sqrt(k_n m_eff)``, with ``m_eff = m_i m_j/(m_i + m_j)``
    (``m/2`` for two identical grains, ``m`` against the fixed floor).

    Parameters
    ----------
    restitution : float
        e in (0, 1].
    stiffness : float
        k_n, N m-1.
    effective_mass : float
        m_eff, kg.
    """
    return 2.0 * damping_ratio(restitution) * math.sqrt(stiffness * effective_mass)


def contact_duration(stiffness: float, effective_mass: float, restitution: float) -> float:
    """Duration (s) of a binary collision of the damped linear spring.

    ``t_c = pi / (omega_0 sqrt(1 - zeta^2))`` with ``omega_0 = sqrt(k_n/m_eff)``.
    """
    z = damping_ratio(restitution)
    return math.pi / (math.sqrt(stiffness / effective_mass) * math.sqrt(1.0 - z * z))


def stiffness_from_contact_time(contact_time: float, effective_mass: float, restitution: float) -> float:
    """Normal stiffness k_n (N m-1) giving a binary-collision duration ``t_c`` (s).

    Inverse of :func:`contact_duration`.
    """
    z = float(damping_ratio(restitution))
    omega0 = math.pi / (contact_time * math.sqrt(1.0 - z * z))
    return effective_mass * omega0 * omega0


def peak_overlap(speed: float, stiffness: float, effective_mass: float, restitution: float) -> float:
    """Largest overlap (m) of a collision at normal approach speed ``speed`` (m s-1).

    For the damped oscillator started at zero overlap with velocity ``v``,
    ``delta_max = (v / omega_0) exp(-zeta phi / sqrt(1 - zeta^2))`` with
    ``phi = arctan(sqrt(1 - zeta^2) / zeta)`` (``phi = pi/2`` undamped).
    """
    z = float(damping_ratio(restitution))
    omega0 = math.sqrt(stiffness / effective_mass)
    if z == 0.0:
        return speed / omega0
    s = math.sqrt(1.0 - z * z)
    phi = math.atan2(s, z)
    return speed / omega0 * math.exp(-z * phi / s)


def effective_moduli(youngs_modulus: float, poisson_ratio: float) -> tuple[float, float]:
    """Effective Young's and shear moduli E*, G* (Pa) of a contact between grains of one material.

    ``1/E* = 2 (1 - nu^2) / E``, ``1/G* = 2 (2 - nu) / G``, ``G = E / (2 (1 + nu))``.
    """
    E = float(youngs_modulus)
    nu = float(poisson_ratio)
    G = E / (2.0 * (1.0 + nu))
    return E / (2.0 * (1.0 - nu * nu)), G / (2.0 * (2.0 - nu))


def hertz_beta(restitution: float) -> float:
    """beta = -ln e / sqrt(ln^2 e + pi^2) of the Hertz-Mindlin damping (0 for e = 1)."""
    return float(damping_ratio(restitution))


def hertz_peak_overlap(speed: float, estar: float, rstar: float, mstar: float) -> float:
    """Largest overlap (m) of an undamped Hertz collision at normal approach speed ``speed`` (m s-1).

    ``delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)`` (Johnson 1985,
    section 11.4); damping only lowers it.
    """
    return (15.0 * mstar * speed * speed / (16.0 * estar * math.sqrt(rstar))) ** 0.4


def hertz_contact_time(speed: float, estar: float, rstar: float, mstar: float) -> float:
    """Duration (s) of an undamped Hertz collision at approach speed ``speed`` (m s-1).

    ``t_c = 2.943 delta_max / v`` (Johnson 1985, section 11.4).
    """
    return 2.9432 * hertz_peak_overlap(speed, estar, rstar, mstar) / speed


def hertz_speed_for_overlap(overlap: float, estar: float, rstar: float, mstar: float) -> float:
    """Approach speed (m s-1) at which an undamped Hertz collision reaches ``overlap`` (m)."""
    return math.sqrt(16.0 * estar * math.sqrt(rstar) * overlap**2.5 / (15.0 * mstar))
