"""Traction laws of the ball-race contacts: the friction coefficient against the slip speed.

A law is an integer code (``TRACTION_*`` in :mod:`simcore.kernels.layout`) with two
coefficients in the parameter vector, so that the law is a runtime choice that does not change
the compiled code.
"""

from __future__ import annotations

import math

from simcore.kernels.jit import kernel
from simcore.kernels.layout import (
    TRACTION_NIU2017,
)


@kernel
def traction_ratio(slip_speed_m_s, law, coefficients):
    """μ(u)/u for a traction law [s/m]: the traction force is -μ(u)/u · dQ · (slip vector).

    Returning μ/u instead of μ keeps the force smooth through u = 0 (no direction to divide by).

    Parameters
    ----------
    slip_speed_m_s : float
        Magnitude u of the local slip velocity [m/s].
    law : int
        TRACTION_NIU2017: μ = c0·min(u/c1, 1) (paper Eq. 18: c0 = 0.08, c1 = 1 m/s);
        TRACTION_COULOMB: μ = c0·u/sqrt(u² + c1²) (regularised Coulomb, c1 the regularisation
        speed).
    coefficients : ndarray
        c0, c1 as above.
    """
    c0 = coefficients[0]
    c1 = coefficients[1]
    if law == TRACTION_NIU2017:
        if slip_speed_m_s < c1:
            return c0 / c1
        return c0 / slip_speed_m_s
    return c0 / math.sqrt(slip_speed_m_s * slip_speed_m_s + c1 * c1)


@kernel
def traction_ratio_terms(law, coefficients):
    """The law as (c0, shift, floor): μ(u)/u = c0/sqrt(max(u² + shift, floor)) [s/m].

    One expression for both laws, without a branch on the slip (the form the right-hand side's
    vectorised traction pass takes): TRACTION_NIU2017 is c0/sqrt(max(u², c1²)), which is c0/c1
    below u = c1 (sqrt(c1²) = c1 exactly in IEEE arithmetic) and c0/u above; TRACTION_COULOMB
    is c0/sqrt(u² + c1²).
    """
    c1 = coefficients[1]
    if law == TRACTION_NIU2017:
        return coefficients[0], 0.0, c1 * c1
    return coefficients[0], c1 * c1, 0.0


@kernel
def traction_ratio_sq(slip_speed_sq, law, coefficients):
    """:func:`traction_ratio` from the squared slip speed u² [m²/s²], in the form of
    :func:`traction_ratio_terms`."""
    c0, shift, floor = traction_ratio_terms(law, coefficients)
    q = slip_speed_sq + shift
    return c0 / math.sqrt(q if q > floor else floor)
