"""Flexible transmission: §7.7's transfer functions, resonance, antiresonance; §5.2's geared link.

Seed 001 §7.7, motor quantities reflected through the gear (see below), link I, motor J:

    p_l(s) = I s^2 + B_l s + k (+ Mgl cos q1_eq),   p_m(s) = J s^2 + B_m s + k,
    Theta_l(s) = k / (p_l p_m - k^2) U(s),          Theta_m(s) = p_l / (p_l p_m - k^2) U(s).

(The seed's Theta_m line is garbled in the extracted text; from J s^2 Theta_m + B_m s
Theta_m + k Theta_m = k Theta_l + U, Theta_m = (k Theta_l + U)/p_m, and with
Theta_l = k Theta_m / p_l this is p_l/(p_l p_m - k^2).) Gravity, linearised at the link
angle q1_eq, adds the stiffness Mgl cos q1_eq to p_l (§8.3.3's model; §7.7 has none).
Without friction and gravity p_l p_m - k^2 = s^2 (I J s^2 + k (I + J)): a rigid-body
double integrator and one resonance, the free spring mode

    omega_r = sqrt(k (J + I) / (J I)),

common to both transfer functions; Theta_m/U also has the zeros of p_l, the
antiresonance omega_a = sqrt(k / I) (the motor stands still while the link swings as
if the motor were locked). Catalogue defaults (`FLEX`, Mgl = 0): 17.88 and 10.95 rad/s.

Seed 001 §5.2 (geared single link) and §7.7's renaming. The motor angle theta_m is r
times the link angle through an ideal gear; with a spring k (theta_m/r - theta_l) in
between,

    J_l theta_l'' + Mgl sin theta_l = k (theta_m/r - theta_l),
    J_m theta_m'' + (k/r)(theta_m/r - theta_l) = u_m.

Reflecting the motor to the link side, theta_m <- theta_m/r, J_m <- r^2 J_m,
B_m <- r^2 B_m, u <- r u_m (multiply the motor equation by r; the extracted seed prints
the torque rule garbled as "u <- theta^2 u"), gives `plant_rhs`'s
I q1'' + Mgl sin q1 + k (q1 - q2) = 0, J q2'' + k (q2 - q1) = u with I = J_l, J = r^2 J_m.
As k -> infinity, q2 = q1 = theta (the holonomic constraint theta_m = r theta_l) and

    (r^2 J_m + J_l) theta'' + Mgl sin theta = r u_m,   i.e. (J + I) theta'' + Mgl sin theta = u,

the spring torque becoming the constraint force F = Mgl sin theta + J_l (r u_m - Mgl sin
theta)/(r^2 J_m + J_l) (§5.2 prints "r_u" for r u_m). §7.7's friction adds (B_l + B_m) theta'.

Public API
----------
``link_polynomial(params, q1_eq=0.0) -> (3,)`` p_l; ``motor_polynomial(params) -> (3,)`` p_m;
``link_tf(params, q1_eq=0.0) -> (num (1,), den (5,))``, ``motor_tf(params, q1_eq=0.0) ->
(num (3,), den (5,))`` (coefficients highest power first, numpy/scipy.signal order);
``undamped_modes(params, q1_eq=0.0) -> (2,)`` [rad/s]; ``resonance(params, q1_eq=0.0)``,
``antiresonance(params, q1_eq=0.0)`` [rad/s] (friction ignored);
``reflect_motor(J_m, B_m, r) -> (J, B)``, ``to_link_side(theta_m, u_m, r) -> (q2, u)``,
``geared_params(*, J_l, J_m, r, k, m, l, B_l=0, B_m=0, g=9.81) -> FlexibleJointParams``;
``rigid_inertia(params)`` I + J; ``rigid_rhs(params, x, u) -> (2,)`` (theta', theta'') of
the rigid limit; ``rigid_spring_torque(params, x, u)`` the constraint force F [N m].
"""

from __future__ import annotations

import numpy as np

from app.robots.flexible_link import FlexibleJointParams

__all__ = ["link_polynomial", "motor_polynomial", "link_tf", "motor_tf", "undamped_modes",
           "resonance", "antiresonance", "reflect_motor", "to_link_side", "geared_params",
           "rigid_inertia", "rigid_rhs", "rigid_spring_torque"]


def link_polynomial(p: FlexibleJointParams, q1_eq: float = 0.0) -> np.ndarray:
    """(3,) p_l(s) = I s^2 + B_l s + k + Mgl cos q1_eq, seed 001 §7.7 (+ §8.3.3 gravity)."""
    return np.array([p.I, p.B_l, p.k + p.Mgl * np.cos(q1_eq)])


def motor_polynomial(p: FlexibleJointParams) -> np.ndarray:
    """(3,) p_m(s) = J s^2 + B_m s + k, seed 001 §7.7."""
    return np.array([p.J, p.B_m, p.k])


def _den(p: FlexibleJointParams, q1_eq: float) -> np.ndarray:
    den = np.polymul(link_polynomial(p, q1_eq), motor_polynomial(p))
    den[-1] -= p.k**2
    return den


def link_tf(p: FlexibleJointParams, q1_eq: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Theta_l/U = k/(p_l p_m - k^2) [rad/(N m)], seed 001 §7.7: (num (1,), den (5,)).

    Seed's expansion (Mgl = 0): J I s^4 + (I B_m + J B_l) s^3 + (k (J + I) + B_m B_l) s^2
    + k (B_m + B_l) s.

    >>> from dataclasses import replace
    >>> from app.robots.flexible_link import FLEX
    >>> num, den = link_tf(replace(FLEX, m=0.0, B_l=0.1, B_m=0.2))
    >>> num.tolist(), den.round(5).tolist()
    ([20.0], [0.01669, 0.04337, 5.35733, 6.0, 0.0])
    """
    return np.array([p.k]), _den(p, q1_eq)


def motor_tf(p: FlexibleJointParams, q1_eq: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Theta_m/U = p_l/(p_l p_m - k^2) [rad/(N m)], seed 001 §7.7 (derived): (num (3,), den (5,)).
    """
    return link_polynomial(p, q1_eq), _den(p, q1_eq)


def undamped_modes(p: FlexibleJointParams, q1_eq: float = 0.0) -> np.ndarray:
    """(2,) frequencies [rad/s] of the poles of p_l p_m - k^2 without friction, ascending.

    omega^2 solves I J w^4 - ((k + c) J + k I) w^2 + c k = 0, c = Mgl cos q1_eq: with
    c = 0 the rigid mode 0 and sqrt(k (J + I)/(J I)); a negative root (c < 0, the link
    above the horizontal) is a real pole pair, reported as nan.

    >>> from app.robots.flexible_link import FLEX
    >>> undamped_modes(FLEX).round(3)
    array([ 4.211, 18.208])
    """
    c = p.Mgl * np.cos(q1_eq)
    lam = np.roots([p.I * p.J, -((p.k + c) * p.J + p.k * p.I), c * p.k]).real
    with np.errstate(invalid="ignore"):
        return np.sort(np.where(lam >= 0, np.sqrt(np.abs(lam)), np.nan))


def resonance(p: FlexibleJointParams, q1_eq: float = 0.0) -> float:
    """The spring mode [rad/s], the upper of `undamped_modes`: sqrt(k (J + I)/(J I)) for Mgl = 0.

    >>> from dataclasses import replace
    >>> from app.robots.flexible_link import FLEX
    >>> round(resonance(replace(FLEX, m=0.0)), 2)
    17.88
    """
    return float(np.nanmax(undamped_modes(p, q1_eq)))


def antiresonance(p: FlexibleJointParams, q1_eq: float = 0.0) -> float:
    """Zeros of Theta_m/U without friction [rad/s]: sqrt((k + Mgl cos q1_eq)/I) (sqrt(k/I)).

    >>> from dataclasses import replace
    >>> from app.robots.flexible_link import FLEX
    >>> round(antiresonance(replace(FLEX, m=0.0)), 2)
    10.95
    """
    stiff = p.k + p.Mgl * np.cos(q1_eq)
    if stiff <= 0:
        raise ValueError(f"k + Mgl cos(q1_eq) must be > 0 for an antiresonance, got {stiff}")
    return float(np.sqrt(stiff / p.I))


def reflect_motor(J_m: float, B_m: float, r: float) -> tuple[float, float]:
    """(J, B) = (r^2 J_m, r^2 B_m): motor inertia and friction seen at the link (§7.7).

    >>> reflect_motor(1e-5, 2e-6, 100.0)
    (0.1, 0.02)
    """
    if not r > 0:
        raise ValueError(f"gear ratio r must be > 0, got {r}")
    return float(r * r * J_m), float(r * r * B_m)


def to_link_side(theta_m, u_m, r: float):
    """(q2, u) = (theta_m / r, r u_m): motor angle [rad] and torque [N m] reflected (§7.7).

    >>> to_link_side(314.0, 0.02, 100.0)
    (3.14, 2.0)
    """
    if not r > 0:
        raise ValueError(f"gear ratio r must be > 0, got {r}")
    return theta_m / r, r * u_m


def geared_params(*, J_l: float, J_m: float, r: float, k: float, m: float, l: float,
                  B_l: float = 0.0, B_m: float = 0.0, g: float = 9.81) -> FlexibleJointParams:
    """The reduced model's parameters from motor-side data (seed 001 §5.2, §7.7).

    J_l link inertia [kg m^2], J_m rotor inertia [kg m^2], r gear ratio, k spring
    [N m/rad] (on the link side), m, l link mass [kg] and centre-of-mass distance [m],
    B_l, B_m viscous friction [N m s/rad] (B_m motor-side).

    >>> p = geared_params(J_l=0.16687, J_m=1e-5, r=100.0, k=20.0, m=2.0, l=0.25)
    >>> round(p.J, 6), p.I
    (0.1, 0.16687)
    """
    J, B = reflect_motor(J_m, B_m, r)
    return FlexibleJointParams(I=J_l, J=J, k=k, m=m, l=l, g=g, B_l=B_l, B_m=B)


def rigid_inertia(p: FlexibleJointParams) -> float:
    """I + J = J_l + r^2 J_m [kg m^2], the inertia of the rigid limit (seed 001 §5.2)."""
    return p.I + p.J


def rigid_rhs(p: FlexibleJointParams, x, u: float) -> np.ndarray:
    """(2,) (theta', theta'') of (I + J) theta'' + (B_l + B_m) theta' + Mgl sin theta = u.

    Seed 001 §5.2: (r^2 J_m + J_l) theta'' + Mgl sin theta = r u_m, the k -> infinity limit
    of `plant_rhs` (u the reflected torque r u_m [N m]); x = (theta, theta') [rad, rad/s].

    >>> from app.robots.flexible_link import FLEX
    >>> rigid_rhs(FLEX, [np.pi / 2, 0.0], 4.905).round(12).tolist()
    [0.0, 0.0]
    """
    th, om = float(x[0]), float(x[1])
    acc = (u - (p.B_l + p.B_m) * om - p.Mgl * np.sin(th)) / rigid_inertia(p)
    return np.array([om, acc])


def rigid_spring_torque(p: FlexibleJointParams, x, u: float) -> float:
    """F = I theta'' + B_l theta' + Mgl sin theta [N m]: the torque the (rigid) transmission
    passes to the link, seed 001 §5.2's constraint force (frictionless:
    F = Mgl sin theta + I (u - Mgl sin theta)/(I + J)); the limit of k (q2 - q1).

    >>> from dataclasses import replace
    >>> from app.robots.flexible_link import FLEX
    >>> p = replace(FLEX, m=0.0)
    >>> round(rigid_spring_torque(p, [0.0, 0.0], 1.0), 4), round(p.I / (p.I + p.J), 4)
    (0.6253, 0.6253)
    """
    th, om = float(x[0]), float(x[1])
    return float(p.I * rigid_rhs(p, x, u)[1] + p.B_l * om + p.Mgl * np.sin(th))
