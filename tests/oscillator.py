"""The harmonic oscillator the integrator tests share: its jitted right-hand side, closed form,
a run helper and the convergence slope.

One module so that the numba specialisations of the kernel for ``osc`` are the same function
in every test file (each distinct (rhs, observe, post_step) triple compiles the kernel once).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from simcore.integrator import integrate


@njit
def osc(t, y, params, work, dydt):
    """x'' = -omega^2 x as y = (x, v); omega = params[0] [rad/s]."""
    dydt[0] = y[1]
    dydt[1] = -params[0] * params[0] * y[0]


def osc_exact(omega, t, x0=1.0, v0=0.0):
    """Closed form of x'' = -omega^2 x: returns (x, v)."""
    c = np.cos(omega * t)
    s = np.sin(omega * t)
    return x0 * c + v0 / omega * s, -x0 * omega * s + v0 * c


def run_osc(omega, y0, t_end, **kw):
    """:func:`simcore.integrator.integrate` of :func:`osc` from ``y0`` over (0, t_end) [s];
    one output sample per run unless ``fs_out_hz`` is given."""
    kw.setdefault("fs_out_hz", 1.0 / t_end)
    return integrate(osc, np.asarray(y0, dtype=np.float64), (0.0, t_end),
                     params=np.array([omega]), **kw)


def slope(h, err):
    """Least-squares slope of log(err) against log(h): the observed order [-]."""
    return float(np.polyfit(np.log(h), np.log(err), 1)[0])
