"""The checks that the order-3 explicit pairs' test files share (tests/test_rk23.py,
tests/test_rk3x.py, tests/test_rk3x5.py): exact order-condition residuals and stability
coefficients of a tableau of fractions, a scan of the stability boundary along a ray,
fixed-step convergence of order 3, one step against a NumPy twin, the adaptive run's accuracy,
tolerance proportionality and FSAL count of rhs calls, and a stiff linear decay at fixed step.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from numba import njit
from oscillator import osc_exact, run_osc, slope

from simcore.integrator import Status, integrate

F = Fraction
OMEGA = 2.0 * math.pi
H_STEPS = np.array([1 / 40, 1 / 80, 1 / 160, 1 / 320])


@njit
def forced(t, y, params, work, dydt):
    """A non-autonomous, nonlinear test problem: y0' = -y0 + sin(3t)·y1, y1' = -y0·y1."""
    dydt[0] = -y[0] + math.sin(3.0 * t) * y[1]
    dydt[1] = -y[0] * y[1]


def forced_numpy(t, y):
    """:func:`forced` in NumPy."""
    return np.array([-y[0] + math.sin(3.0 * t) * y[1], -y[0] * y[1]])


# ---------------------------------------------------------------------------------------------
# Exact arithmetic on a tableau of fractions
# ---------------------------------------------------------------------------------------------


def dot(u, v):
    """Σ u_i·v_i (exact for Fractions)."""
    return sum(x * y for x, y in zip(u, v, strict=True))


def mat_vec(a, v):
    """The matrix a (a list of rows) times the vector v."""
    return [dot(row, v) for row in a]


def order_residuals(a, c, b, order):
    """Residuals of the order conditions up to ``order`` (at most 4; Hairer, Nørsett & Wanner
    I, Table II.2.1) for the weights b on the tableau (a, c), keyed by their elementary
    weight: "b" Σb - 1, "bc" Σbc - 1/2, "bc2", "bac", then "bc3", "bcac", "bac2", "baac"."""
    s = len(c)
    ac = mat_vec(a, c)
    c2 = [x * x for x in c]
    res = {"b": sum(b) - 1}
    if order >= 2:
        res["bc"] = dot(b, c) - F(1, 2)
    if order >= 3:
        res["bc2"] = dot(b, c2) - F(1, 3)
        res["bac"] = dot(b, ac) - F(1, 6)
    if order >= 4:
        res["bc3"] = dot(b, [x ** 3 for x in c]) - F(1, 4)
        res["bcac"] = dot(b, [c[i] * ac[i] for i in range(s)]) - F(1, 8)
        res["bac2"] = dot(b, mat_vec(a, c2)) - F(1, 12)
        res["baac"] = dot(b, mat_vec(a, ac)) - F(1, 24)
    return res


def stability_coefficients(a, b, degree):
    """The coefficients of R(z) = 1 + Σ_k (b^T A^(k-1) 1) z^k up to ``degree``, exact."""
    v = [F(1)] * len(b)
    coef = [F(1)]
    for _ in range(degree):
        coef.append(dot(b, v))
        v = mat_vec(a, v)
    return coef


def assert_hermite_dense_output(p_exact, a, b, c):
    """The cubic Hermite dense output ``b_i(θ) = Σ_m p[i][m]·θ^(m+1)`` meets the order-3
    conditions with θ-scaled right-hand sides, exactly, at several θ; b_i(0) = 0, b_i(1) =
    b_i."""
    s = len(c)
    ac = mat_vec(a, c)
    for theta in (F(0), F(1, 7), F(1, 3), F(1, 2), F(5, 6), F(1)):
        bt = [sum(p_exact[i][m] * theta ** (m + 1) for m in range(3)) for i in range(s)]
        assert sum(bt) == theta
        assert dot(bt, c) == theta ** 2 / 2
        assert dot(bt, [x * x for x in c]) == theta ** 3 / 3
        assert dot(bt, ac) == theta ** 3 / 6
        if theta == 1:
            assert bt == list(b)
        if theta == 0:
            assert all(v == 0 for v in bt)


def ray_boundary(coefficients, angle, r_max=10.0, n=200001):
    """Largest r with |R(r·e^{i·angle})| <= 1 on the whole ray up to it (a scan, independent
    of simcore.apps.profile's root search); ``coefficients`` in ascending powers."""
    r = np.linspace(1e-6, r_max, n)
    z = r * np.exp(1j * angle)
    mag = np.abs(np.polyval(np.asarray(coefficients, dtype=float)[::-1], z))
    bad = np.nonzero(mag > 1.0 + 1e-12)[0]
    return r[bad[0] - 1] if bad.size else r_max


@njit
def decay(t, y, params, work, dydt):
    """y' = λ·y with λ = params[0]."""
    dydt[0] = params[0] * y[0]


def fixed_step_decay(method, lam, h, n_steps):
    """|y| after ``n_steps`` fixed steps h of y' = λ·y from y = 1 with ``method``."""
    r = integrate(decay, np.array([1.0]), (0.0, n_steps * h), rtol=1e-3, atol=1.0,
                  fs_out_hz=1.0 / h, params=np.array([lam]), fixed_step=True, h0=h,
                  method=method)
    assert r.status == Status.SUCCESS and r.steps == n_steps
    return abs(r.y[0])


# ---------------------------------------------------------------------------------------------
# The kernel
# ---------------------------------------------------------------------------------------------


def assert_fixed_step_order_3(method: str) -> None:
    """Global error at t = 1 is O(h³), and so is the error of the dense output at the step
    midpoints (the global error of y_n plus the O(h⁴) local error of the Hermite cubic)."""
    err_end, err_mid = [], []
    scale = np.array([1.0, OMEGA])
    for h in H_STEPS:
        r = run_osc(OMEGA, [1.0, 0.0], 1.0, method=method, fixed_step=True, h0=h, rtol=1e-3,
                    atol=1.0, fs_out_hz=1.0 / h, t_out0=h / 2)
        assert r.status == Status.SUCCESS and r.steps == round(1.0 / h)
        err_end.append(np.max(np.abs(r.y - osc_exact(OMEGA, 1.0)) / scale))
        xm, vm = osc_exact(OMEGA, r.out_t)
        err_mid.append(np.max(np.abs(r.out - np.stack([xm, vm], axis=1)) / scale))
    # Tolerance 0.2 on the slope: the four errors span a factor 512; the pairwise slopes of a
    # clean order-3 method differ from 3 by the next term's share, O(h), a few hundredths.
    assert abs(slope(H_STEPS, err_end) - 3.0) <= 0.2, err_end
    assert abs(slope(H_STEPS, err_mid) - 3.0) <= 0.2, err_mid


def numpy_twin(a_exact, c_exact):
    """One explicit FSAL step in NumPy from a tableau of fractions (not the module's floats):
    ``step(f, t, y, h)`` with the propagated weights the last row of ``a_exact``."""
    a = np.array(a_exact, dtype=float)
    c = np.array(c_exact, dtype=float)
    s = len(c_exact)

    def step(f, t, y, h):
        k = np.zeros((s, y.size))
        k[0] = f(t, y)
        for i in range(1, s - 1):
            k[i] = f(t + c[i] * h, y + h * (a[i, :i] @ k[:i]))
        return y + h * (a[s - 1, :s - 1] @ k[:s - 1])

    return step


def assert_one_step_matches(method: str, numpy_step, calls_per_step: int) -> None:
    """One fixed step of :func:`forced` equals ``numpy_step(f, t, y, h)`` (an independent
    NumPy twin) to round-off, with ``calls_per_step`` rhs calls after f(t0)."""
    y0 = np.array([0.7, 1.3])
    for h in (0.3, 0.05):
        r = integrate(forced, y0, (0.2, 0.2 + h), rtol=1e-3, atol=1.0, fs_out_hz=1.0 / h,
                      fixed_step=True, h0=h, method=method)
        assert r.status == Status.SUCCESS and r.steps == 1
        # Round-off only: the same sums in a different order (1e-15 of O(1) values).
        np.testing.assert_allclose(r.y, numpy_step(forced_numpy, 0.2, y0, h), rtol=0,
                                   atol=1e-14)
        # f(t0), then the new stages, the last one FSAL.
        assert r.rhs_evals == 1 + calls_per_step


def assert_adaptive_accuracy_and_fsal_count(method: str, calls_per_step: int) -> None:
    """Five periods of a 50 Hz oscillator at rtol 1e-5 and 1e-6: FSAL call count, tolerance
    proportionality and accuracy."""
    omega = 2.0 * math.pi * 50.0
    t_end = 0.1
    atol_scale = np.array([1.0, omega])
    errs, steps = [], []
    for rtol in (1e-5, 1e-6):
        r = run_osc(omega, [1.0, 0.0], t_end, method=method, rtol=rtol,
                    atol=1e-3 * rtol * atol_scale)
        assert r.status == Status.SUCCESS and r.method == method
        # f(t0), one call of the initial-step selection, calls_per_step per attempted step.
        assert r.rhs_evals == calls_per_step * (r.steps + r.rejected_steps) + 2
        assert r.jacobian_evals == 0 and r.error_share is None
        x, v = osc_exact(omega, r.t)
        errs.append(max(abs(r.y[0] - x), abs(r.y[1] - v) / omega))
        steps.append(r.steps)
    # Tolerance proportionality: a 10× tighter rtol gives a clearly smaller error (ratio
    # about 10 for a method whose error is controlled per unit step; > 4 required) and more
    # steps (10^(1/3) = 2.15× for an order-3 error estimate; > 1.8× required).
    assert errs[1] < errs[0] / 4.0
    assert steps[1] > 1.8 * steps[0]
    # Accuracy: 5 periods at rtol 1e-5 end within 1e-3 of the amplitude (the global error
    # grows with the few hundred steps).
    assert errs[0] < 1e-3
