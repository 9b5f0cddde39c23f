"""Composing rotations, changing coordinates, angular velocity of a product (seed 001 §2.1.3, §3.1).

The rule of seed 001 §2.1.3: "every new rotation with respect to the current
axis implies multiplication by the corresponding matrix from the right
(direct order), while every new rotation with respect to the fixed (initial)
axis implies multiplication by the corresponding matrix from the left
(reverse order)". `compose` applies it to a list of `Step`s and keeps the
factors in product order, so a page can print the product the way the seed
writes it.

The seed's five-rotation example, theta about current x, phi about current z,
alpha about fixed z, beta about current y, delta about fixed x:

>>> steps = [Step("x", np.radians(30), "current", "θ"), Step("z", np.radians(45), "current", "φ"),
...          Step("z", np.radians(60), "fixed", "α"), Step("y", np.radians(-20), "current", "β"),
...          Step("x", np.radians(10), "fixed", "δ")]
>>> c = compose(steps)
>>> c.formula
'R = Rx(δ) Rz(α) Rx(θ) Rz(φ) Ry(β)'
>>> c.order
(4, 2, 0, 1, 3)
>>> c.R[0].round(4).tolist()
[-0.018, -0.8839, 0.4674]

All angles in rad, rates in rad/s, rotations (3, 3) in K_0 unless stated.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.arm.rotations import inverse_homogeneous, rot_x, rot_y, rot_z

__all__ = [
    "Step",
    "Composition",
    "AngularVelocity",
    "compose",
    "product_formula",
    "angular_velocity",
    "spin",
    "change_of_coordinates",
    "axis_angles",
    "rotation_about",
    "homogeneous_vector",
    "in_frames",
]

Axis = Literal["x", "y", "z"]
About = Literal["current", "fixed"]

_BASIC = {"x": rot_x, "y": rot_y, "z": rot_z}
_UNIT = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]),
         "z": np.array([0.0, 0.0, 1.0])}


@dataclass(frozen=True)
class Step:
    """One basic rotation of a sequence: ``angle`` [rad] about ``axis`` of the current
    frame (``about="current"``) or of the fixed frame K_0 (``about="fixed"``).

    ``symbol`` names the angle in `product_formula` (default "θk" for step k).

    >>> Step("y", 0.5, "fixed").about
    'fixed'
    >>> Step("w", 0.5)
    Traceback (most recent call last):
    ...
    ValueError: Step.axis must be 'x', 'y' or 'z', got 'w'
    """

    axis: Axis
    angle: float
    about: About = "current"
    symbol: str = ""

    def __post_init__(self) -> None:
        if self.axis not in _BASIC:
            raise ValueError(f"Step.axis must be 'x', 'y' or 'z', got {self.axis!r}")
        if self.about not in ("current", "fixed"):
            raise ValueError(f"Step.about must be 'current' or 'fixed', got {self.about!r}")
        angle = float(self.angle)
        if not math.isfinite(angle):
            raise ValueError(f"Step.angle must be a finite angle in rad, got {self.angle!r}")
        object.__setattr__(self, "angle", angle)


@dataclass(frozen=True, eq=False)
class Composition:
    """Result of `compose`.

    R:       (3, 3) the composed rotation R_0_n (K_n in K_0).
    factors: the n basic rotations (3, 3) in product order, R = factors[0] @ ... @ factors[-1].
    order:   for each factor, the index (0-based) of the step it comes from.
    frames:  (n + 1, 3, 3) orientation after 0, 1, ..., n steps (frames[0] = I, frames[n] = R).
    axes:    (n, 3) the turning axis of each step in K_0, where it lies when the step is made
             (a current axis: frames[k] e_axis; a fixed axis: e_axis).
    formula: the product in the seed's notation, e.g. "R = Rx(δ) Rz(α) Rx(θ)".
    """

    R: np.ndarray
    factors: tuple[np.ndarray, ...]
    order: tuple[int, ...]
    frames: np.ndarray
    axes: np.ndarray
    formula: str


@dataclass(frozen=True, eq=False)
class AngularVelocity:
    """Result of `angular_velocity`.

    omega: (3,) omega_0n in K_0 [rad/s], the sum of the terms.
    terms: (n, 3) R_0_{k-1} omega_{k-1,k} for the k-th factor in product order [rad/s].
    order: the step index of each term (as `Composition.order`).
    """

    omega: np.ndarray
    terms: np.ndarray
    order: tuple[int, ...]


def _steps(steps: Sequence[Step | tuple]) -> list[Step]:
    out = [s if isinstance(s, Step) else Step(*s) for s in steps]
    if not out:
        raise ValueError("steps must hold at least one Step (axis, angle, about)")
    return out


def _product_order(steps: Sequence[Step]) -> list[int]:
    """Step indices in product order: current axes append on the right, fixed on the left."""
    order: list[int] = []
    for k, s in enumerate(steps):
        if s.about == "current":
            order.append(k)
        else:
            order.insert(0, k)
    return order


def _symbol(step: Step, k: int) -> str:
    return step.symbol or f"θ{k + 1}"


def product_formula(steps: Sequence[Step | tuple]) -> str:
    """The composed rotation as the seed writes it, e.g. "R = Rx(δ) Rz(α) Rx(θ)".

    Seed 001 §2.1.3, example with three rotations: theta about current x, phi
    about current z, alpha about fixed z gives R_3^0 = R_{z,alpha} R_{x,theta} R_{z,phi}.

    >>> product_formula([("x", 0.1, "current", "θ"), ("z", 0.2, "current", "φ"),
    ...                  ("z", 0.3, "fixed", "α")])
    'R = Rz(α) Rx(θ) Rz(φ)'
    >>> product_formula([("y", 0.1, "current"), ("z", 0.2, "fixed")])
    'R = Rz(θ2) Ry(θ1)'
    """
    steps = _steps(steps)
    return "R = " + " ".join(f"R{steps[k].axis}({_symbol(steps[k], k)})"
                             for k in _product_order(steps))


def compose(steps: Sequence[Step | tuple]) -> Composition:
    """Compose basic rotations about current or fixed axes, seed 001 §2.1.3.

    Step k (rotation F_k about its axis by its angle) updates the orientation
    R_{k-1} reached so far to R_k = R_{k-1} F_k about a current axis and to
    R_k = F_k R_{k-1} about a fixed axis of K_0. The second follows from the
    first with the change of coordinates of the rotation about the fixed axis
    into the current frame, F' = R_{k-1}^T F_k R_{k-1} (`change_of_coordinates`).
    ``steps`` are `Step`s or tuples (axis, angle [rad], about[, symbol]).

    Seed 001 §2.1.3, example with five rotations: theta about current x, phi
    about current z, alpha about fixed z, beta about current y, delta about
    fixed x gives R_5^0 = R_{x,delta} R_{z,alpha} R_{x,theta} R_{z,phi} R_{y,beta}:

    >>> five = [("x", np.radians(30), "current", "θ"), ("z", np.radians(45), "current", "φ"),
    ...         ("z", np.radians(60), "fixed", "α"), ("y", np.radians(-20), "current", "β"),
    ...         ("x", np.radians(10), "fixed", "δ")]
    >>> c = compose(five)
    >>> c.formula, c.order
    ('R = Rx(δ) Rz(α) Rx(θ) Rz(φ) Ry(β)', (4, 2, 0, 1, 3))
    >>> (th, ph, al, be, de) = (s[1] for s in five)
    >>> seed = rot_x(de) @ rot_z(al) @ rot_x(th) @ rot_z(ph) @ rot_y(be)
    >>> bool(np.allclose(c.R, seed, atol=1e-15)), c.R[0].round(4).tolist()
    (True, [-0.018, -0.8839, 0.4674])

    "phi about y_0, then theta about the fixed z_0" equals "theta about z_0,
    then phi about the current y_1":

    >>> a = compose([("y", 0.4, "current"), ("z", 1.1, "fixed")]).R
    >>> b = compose([("z", 1.1, "current"), ("y", 0.4, "current")]).R
    >>> bool(np.allclose(a, b, atol=1e-15)), bool(np.allclose(a, rot_z(1.1) @ rot_y(0.4)))
    (True, True)
    """
    steps = _steps(steps)
    R = np.eye(3)
    frames, axes, basic = [R], [], []
    for s in steps:
        F = _BASIC[s.axis](s.angle)
        basic.append(F)
        if s.about == "current":
            axes.append(R[:, "xyz".index(s.axis)])  # R e_axis
            R = R @ F
        else:
            axes.append(_UNIT[s.axis])
            R = F @ R
        frames.append(R)
    order = _product_order(steps)
    formula = "R = " + " ".join(f"R{steps[k].axis}({_symbol(steps[k], k)})" for k in order)
    return Composition(R=R, factors=tuple(basic[k] for k in order), order=tuple(order),
                       frames=np.array(frames), axes=np.array(axes), formula=formula)


def angular_velocity(steps: Sequence[Step | tuple],
                     rates: Sequence[float] | np.ndarray) -> AngularVelocity:
    """omega_0n of R(t) = F_1 ... F_n when the step angles move at ``rates`` (n,) [rad/s].

    Seed 001 §3.1.4, relative angular velocities add:
    omega_0n = omega_01 + R_0_1 omega_12^1 + ... + R_0_{n-1} omega_{n-1,n}^{n-1},
    with R_0_{k-1} = F_1 ... F_{k-1} the product of the factors to the LEFT of
    factor k in the final product (for fixed-axis steps this is not the
    orientation reached after k-1 steps of the sequence) and
    omega_{k-1,k}^{k-1} = e_axis * (rate of factor k). The result equals
    vee(R_dot R^T) (`spin`).

    One current-axis step about z at 2 rad/s: omega = (0, 0, 2):

    >>> angular_velocity([("z", 0.3, "current")], [2.0]).omega.tolist()
    [0.0, 0.0, 2.0]
    """
    steps = _steps(steps)
    rates = np.asarray(rates, dtype=float).reshape(-1)
    if rates.size != len(steps):
        raise ValueError(f"rates must have one entry per step ({len(steps)}), got {rates.size}")
    order = _product_order(steps)
    left = np.eye(3)
    terms = []
    for k in order:
        s = steps[k]
        terms.append(left @ _UNIT[s.axis] * rates[k])
        left = left @ _BASIC[s.axis](s.angle)
    terms_arr = np.array(terms)
    return AngularVelocity(omega=terms_arr.sum(axis=0), terms=terms_arr, order=tuple(order))


def spin(R: np.ndarray, R_dot: np.ndarray) -> np.ndarray:
    """The spin matrix S = R_dot R^T, (3, 3), (3, 3) -> (3, 3) [rad/s] (seed 001 §3.1.4).

    S is skew-symmetric (S + S^T = 0) and S = S(omega): ``vee(spin(R, R_dot))`` is the
    angular velocity omega in K_0 (Poisson equation R_dot = S R).

    Seed 001 §3.1.3 example, R = Rz(theta): dR/dtheta R^T = S(z_0):

    >>> from app.arm.rotations import vee
    >>> t = 0.7
    >>> dR = np.array([[-np.sin(t), -np.cos(t), 0], [np.cos(t), -np.sin(t), 0], [0, 0, 0]])
    >>> vee(spin(rot_z(t), dR)).round(12).tolist()
    [0.0, 0.0, 1.0]
    """
    return np.asarray(R_dot, dtype=float).reshape(3, 3) @ np.asarray(R, dtype=float).reshape(3, 3).T


def change_of_coordinates(A0: np.ndarray, R_0_1: np.ndarray) -> np.ndarray:
    """A linear map given in K_0, expressed in K_1: A^1 = (R_1^0)^T A^0 R_1^0, (3, 3) -> (3, 3).

    Seed 001 §2.1.3 (boxed): from a^1 = (R_1^0)^-1 a^0 and b^0 = R_1^0 b^1.
    With A^0 = S(a^0) it gives S^1 = S(a^1) (seed 001 §3.1.2).

    A rotation about z_0, seen from a frame turned by 90 deg about y_0, is a
    rotation about -x_1:

    >>> R01 = rot_y(np.pi / 2)
    >>> bool(np.allclose(change_of_coordinates(rot_z(0.3), R01), rot_x(-0.3)))
    True
    """
    R = np.asarray(R_0_1, dtype=float).reshape(3, 3)
    return R.T @ np.asarray(A0, dtype=float).reshape(3, 3) @ R


def axis_angles(k: Sequence[float] | np.ndarray) -> tuple[float, float]:
    """Direction angles (alpha, beta) [rad] of an axis k (3,), seed 001 §2.1.4.

    alpha = atan2(k_y, k_x), beta = atan2(sqrt(k_x^2 + k_y^2), k_z) (the seed's
    Matlab argument order, atan2(y, x)): Rz(alpha) Ry(beta) turns z_0 onto k.

    >>> [round(v, 6) for v in axis_angles([1.0, 1.0, 0.0])]
    [0.785398, 1.570796]
    """
    kx, ky, kz = _unit(k)
    return math.atan2(ky, kx), math.atan2(math.hypot(kx, ky), kz)


def rotation_about(k: Sequence[float] | np.ndarray, theta: float) -> np.ndarray:
    """Rotation by theta [rad] about the axis k (3,) by a change of coordinates, -> (3, 3).

    Seed 001 §2.1.4: R_{k,theta} = Rbar R_{z,theta} Rbar^-1 with
    Rbar = R_{z,alpha} R_{y,beta} (`axis_angles`), which makes k the z axis of
    an auxiliary frame. Equal to Rodrigues' formula (`rotations.angle_axis`).

    k = (1, 1, 1)/sqrt(3), theta = 120 deg permutes the axes x -> y -> z -> x:

    >>> rotation_about([1.0, 1.0, 1.0], 2 * np.pi / 3).round(12) + 0.0
    array([[0., 0., 1.],
           [1., 0., 0.],
           [0., 1., 0.]])
    """
    alpha, beta = axis_angles(k)
    Rbar = rot_z(alpha) @ rot_y(beta)
    return Rbar @ rot_z(theta) @ Rbar.T


def _unit(k: Sequence[float] | np.ndarray) -> np.ndarray:
    k = np.asarray(k, dtype=float).reshape(3)
    norm = float(np.linalg.norm(k))
    if not norm > 0.0:
        raise ValueError(f"the axis k must be a non-zero 3-vector, got {k.tolist()}")
    return k / norm


def homogeneous_vector(v: Sequence[float] | np.ndarray,
                       kind: Literal["position", "free"]) -> np.ndarray:
    """(3,) -> (4,) homogeneous coordinates: a position vector gets w = 1, a free vector w = 0.

    Seed 000 eq. (2.6) / (2.7): T maps a free vector by its rotation only
    (it may be shifted in parallel without change), a position vector also
    by the translation.

    >>> from app.arm.rotations import homogeneous
    >>> T = homogeneous(np.eye(3), [1.0, 0.0, 0.0])
    >>> (T @ homogeneous_vector([0, 2, 0], "free")).tolist()
    [0.0, 2.0, 0.0, 0.0]
    >>> (T @ homogeneous_vector([0, 2, 0], "position")).tolist()
    [1.0, 2.0, 0.0, 1.0]
    """
    if kind not in ("position", "free"):
        raise ValueError(f"kind must be 'position' (w = 1) or 'free' (w = 0), got {kind!r}")
    return np.append(np.asarray(v, dtype=float).reshape(3), 1.0 if kind == "position" else 0.0)


def in_frames(T_0_k: np.ndarray, v0: np.ndarray) -> np.ndarray:
    """Coordinates of one homogeneous vector v^(0) (4,) in each frame K_k, (m, 4, 4) -> (m, 4).

    Seed 000 eq. (2.8): v^(k) = (T_0_k)^-1 v^(0), the inverse taken as
    [[A^T, -A^T p], [0, 1]] (`rotations.inverse_homogeneous`).

    >>> from app.arm.rotations import homogeneous
    >>> Ts = np.array([np.eye(4), homogeneous(rot_z(np.pi / 2), [1.0, 0.0, 0.0])])
    >>> in_frames(Ts, homogeneous_vector([1.0, 1.0, 0.0], "position")).round(12).tolist()
    [[1.0, 1.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]]
    """
    Ts = np.asarray(T_0_k, dtype=float).reshape(-1, 4, 4)
    v = np.asarray(v0, dtype=float).reshape(4)
    return np.array([inverse_homogeneous(T) @ v for T in Ts])
