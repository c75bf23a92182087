"""Hertz point contact between a ball and a race groove.

The ball-race contact is an elliptical Hertz contact (Harris & Kotzalas, *Rolling Bearing
Analysis: Essential Concepts*, 5th ed. 2007, Ch. 6). From the principal curvatures of the two
bodies we form the curvature sum Σρ and the curvature difference F(ρ). The ellipticity
κ = a/b follows either from the exact relation with the complete elliptic integrals K(e), E(e)
(``method="exact"``) or from the Brewe-Hamrock curve fits (``method="hamrock-brewe"``, the
default: the seed paper's Tables 4 and 6 match the fits, and the dynamic kernels use them).

Conventions: ``a`` is the semi-major axis, across the groove (transverse to rolling); ``b`` the
semi-minor axis, along the rolling direction; δ the mutual approach of the two bodies;
Q = K·δ^1.5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from simcore.bearing import Bearing, Material
from simcore.errors import InputError

METHODS = ("hamrock-brewe", "exact")
DEFAULT_METHOD = "hamrock-brewe"
RACES = ("inner", "outer")

# Brewe & Hamrock (1977) curve fits, as quoted by Harris & Kotzalas (2007), Sect. 6.4:
#   kappa ≈ KAPPA_COEF·(R_y/R_x)^KAPPA_EXP, E ≈ E_A + E_B·R_x/R_y, F ≈ F_A + F_B·ln(R_y/R_x).
HB_KAPPA_COEF = 1.0339
HB_KAPPA_EXP = 0.6360
HB_E_A = 1.0003
HB_E_B = 0.5968
HB_F_A = 1.5277
HB_F_B = 0.6023


@dataclass(frozen=True)
class Curvature:
    """Curvatures of a ball-race contact.

    Attributes
    ----------
    curvature_sum_per_m : float
        Σρ = sum of the four principal curvatures [1/m].
    curvature_difference : float
        F(ρ), in [0, 1) [-].
    radius_rolling_m : float
        Equivalent radius R_x in the rolling direction [m].
    radius_transverse_m : float
        Equivalent radius R_y across the groove [m].
    """

    curvature_sum_per_m: float
    curvature_difference: float
    radius_rolling_m: float
    radius_transverse_m: float


@dataclass(frozen=True)
class EllipseFactors:
    """Ellipticity and the complete elliptic integrals of a contact.

    Attributes
    ----------
    ellipticity : float
        κ = a/b [-].
    elliptic_e : float
        Complete elliptic integral of the second kind, ℰ [-].
    elliptic_k : float
        Complete elliptic integral of the first kind, ℱ [-].
    """

    ellipticity: float
    elliptic_e: float
    elliptic_k: float


@dataclass(frozen=True)
class ContactResult:
    """Hertz solution of one contact under a given load.

    Attributes
    ----------
    load_n : float
        Normal load Q [N].
    a_m, b_m : float
        Semi-major (transverse) and semi-minor (rolling) axes [m].
    delta_m : float
        Mutual approach δ [m].
    load_deflection_constant : float
        K in Q = K·δ^1.5 [N/m^1.5].
    pmax_pa : float
        Peak pressure 3Q/(2π·a·b) [Pa].
    ellipticity : float
        κ = a/b [-].
    """

    load_n: float
    a_m: float
    b_m: float
    delta_m: float
    load_deflection_constant: float
    pmax_pa: float
    ellipticity: float


def race_curvature(ball_diameter_m: float, pitch_diameter_m: float, groove_factor: float,
                   contact_angle_rad: float, race: str) -> Curvature:
    """Curvature sum and difference of a ball on an inner or outer race groove.

    Parameters
    ----------
    ball_diameter_m : float
        Ball diameter D [m].
    pitch_diameter_m : float
        Pitch diameter d_m [m].
    groove_factor : float
        Groove curvature factor f of that race [-].
    contact_angle_rad : float
        Contact angle α at that race [rad].
    race : {"inner", "outer"}
        Which race.

    Returns
    -------
    Curvature
        Scalars, or arrays shaped like ``contact_angle_rad``.
    """
    d = ball_diameter_m
    gamma = d * np.cos(contact_angle_rad) / pitch_diameter_m
    rho_ball = 2.0 / d
    if race == "inner":
        rho_race_rolling = (2.0 / d) * gamma / (1.0 - gamma)  # convex ring in rolling direction
    elif race == "outer":
        rho_race_rolling = -(2.0 / d) * gamma / (1.0 + gamma)  # concave ring
    else:
        raise InputError(f"race: must be one of {', '.join(RACES)} (got {race!r})")
    rho_race_groove = -1.0 / (groove_factor * d)  # concave groove across the rolling direction
    inv_rx = rho_ball + rho_race_rolling
    inv_ry = rho_ball + rho_race_groove
    total = inv_rx + inv_ry
    difference = (inv_rx - inv_ry) / total
    return Curvature(total, difference, 1.0 / inv_rx, 1.0 / inv_ry)


def _curvature_difference_exact(kappa: float) -> float:
    """F(ρ) implied by an ellipticity κ >= 1 (Harris & Kotzalas Eq. 6.26)."""
    if kappa == 1.0:
        return 0.0
    m = 1.0 - 1.0 / kappa**2  # parameter m = e^2 of scipy's ellipk/ellipe
    e_int = ellipe(m)
    k_int = ellipk(m)
    return ((kappa**2 + 1.0) * e_int - 2.0 * k_int) / ((kappa**2 - 1.0) * e_int)


@np.vectorize
def _exact_kappa(curvature_difference: float) -> float:
    """Root κ of F(κ) = F(ρ); F(κ) rises monotonically from 0 at κ = 1 towards 1."""
    if curvature_difference <= 0.0:
        return 1.0
    return brentq(lambda k: _curvature_difference_exact(k) - curvature_difference, 1.0, 1.0e4,
                  xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)


def ellipse_factors(curvature: Curvature, method: str = DEFAULT_METHOD) -> EllipseFactors:
    """Ellipticity κ and elliptic integrals ℰ, ℱ of a contact.

    Parameters
    ----------
    curvature : Curvature
        From :func:`race_curvature` (or any point contact).
    method : {"hamrock-brewe", "exact"}
        Curve fits, or the root of the exact elliptic-integral relation.

    Returns
    -------
    EllipseFactors
        Scalars or arrays, like the curvature's fields.
    """
    if method == "exact":
        kappa = _exact_kappa(curvature.curvature_difference)
        m = 1.0 - 1.0 / kappa**2
        return EllipseFactors(kappa, ellipe(m), ellipk(m))
    if method == "hamrock-brewe":
        ratio = curvature.radius_transverse_m / curvature.radius_rolling_m
        ratio = np.maximum(ratio, 1.0 / ratio)  # the major axis lies along the larger radius
        return EllipseFactors(HB_KAPPA_COEF * ratio**HB_KAPPA_EXP, HB_E_A + HB_E_B / ratio,
                              HB_F_A + HB_F_B * np.log(ratio))
    raise InputError(f"method: must be one of {', '.join(METHODS)} (got {method!r})")


def compliance(first: Material, second: Material) -> float:
    """Combined elastic compliance η = (1-ν1²)/E1 + (1-ν2²)/E2 [1/Pa]."""
    return ((1.0 - first.poisson_ratio**2) / first.elastic_modulus_pa
            + (1.0 - second.poisson_ratio**2) / second.elastic_modulus_pa)


def solve_contact(load_n: float, curvature: Curvature, compliance_per_pa: float,
                  method: str = DEFAULT_METHOD) -> ContactResult:
    """Hertz solution of an elliptical point contact.

    Parameters
    ----------
    load_n : float
        Normal load Q >= 0 [N].
    curvature : Curvature
        Curvature sum and difference.
    compliance_per_pa : float
        η = (1-ν1²)/E1 + (1-ν2²)/E2 [1/Pa].
    method : {"hamrock-brewe", "exact"}
        How κ, ℰ and ℱ are obtained.

    Returns
    -------
    ContactResult
        a, b, δ, K and p_max (p_max = 0 and a = b = δ = 0 for Q = 0). Fields are floats for
        scalar input and arrays when the load or the curvature is an array.
    """
    load = np.asarray(load_n, dtype=float)
    if not np.all(np.isfinite(load) & (load >= 0.0)):
        raise InputError(f"load-n: must be a finite number >= 0 (got {load_n!r})")
    factors = ellipse_factors(curvature, method)
    kappa, e_int, k_int = factors.ellipticity, factors.elliptic_e, factors.elliptic_k
    a_star = (2.0 * kappa**2 * e_int / math.pi) ** (1.0 / 3.0)
    b_star = (2.0 * e_int / (math.pi * kappa)) ** (1.0 / 3.0)
    delta_star = (2.0 * k_int / math.pi) * (math.pi / (2.0 * kappa**2 * e_int)) ** (1.0 / 3.0)
    sum_rho = curvature.curvature_sum_per_m
    # Length scale per unit load^(1/3): (3·η/(2Σρ))^(1/3).
    scale = (3.0 * compliance_per_pa / (2.0 * sum_rho)) ** (1.0 / 3.0)
    delta_per_load = delta_star * scale**2 * sum_rho / 2.0  # δ = delta_per_load·Q^(2/3)
    stiffness = delta_per_load ** (-1.5)
    q13 = np.cbrt(load)
    a = a_star * scale * q13
    b = b_star * scale * q13
    delta = delta_per_load * q13**2
    with np.errstate(divide="ignore", invalid="ignore"):
        pmax = np.where(load > 0.0, 3.0 * load / (2.0 * math.pi * a * b), 0.0)
    if np.ndim(pmax) == 0:
        return ContactResult(float(load), float(a), float(b), float(delta), float(stiffness),
                             float(pmax), float(kappa))
    return ContactResult(load, a, b, delta, stiffness, pmax, kappa)


def race_contact(bearing: Bearing, race: str, load_n: float, contact_angle_rad: float | None = None,
                 method: str = DEFAULT_METHOD) -> ContactResult:
    """Hertz solution of a ball on the inner or outer race of a bearing.

    Parameters
    ----------
    bearing : Bearing
        Bearing definition.
    race : {"inner", "outer"}
        Which race.
    load_n : float
        Normal load Q [N].
    contact_angle_rad : float, optional
        Contact angle at that race [rad]; defaults to the free contact angle.
    method : {"hamrock-brewe", "exact"}
        How κ, ℰ and ℱ are obtained.

    Returns
    -------
    ContactResult
    """
    g = bearing.geometry
    alpha = g.contact_angle_rad if contact_angle_rad is None else contact_angle_rad
    if race == "inner":
        f, ring = g.inner_groove_factor, bearing.materials.inner_ring
    elif race == "outer":
        f, ring = g.outer_groove_factor, bearing.materials.outer_ring
    else:
        raise InputError(f"race: must be one of {', '.join(RACES)} (got {race!r})")
    curvature = race_curvature(g.ball_diameter_m, g.pitch_diameter_m, f, alpha, race)
    return solve_contact(load_n, curvature, compliance(bearing.materials.ball, ring), method)


def load_deflection_constant(bearing: Bearing, race: str, contact_angle_rad,
                             method: str = DEFAULT_METHOD):
    """K of Q = K·δ^1.5 for a ball on a race at a contact angle (scalar or array) [N/m^1.5]."""
    return race_contact(bearing, race, 0.0, contact_angle_rad, method).load_deflection_constant
