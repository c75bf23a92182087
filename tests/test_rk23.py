"""Tests of the Bogacki-Shampine 3(2) method ``"rk23"`` of simcore.integrator.

The tableau is checked against an independent source (scipy's ``RK23``) and against the
Runge-Kutta order conditions in exact arithmetic; the kernel against the convergence order of
fixed steps, a NumPy twin of one step, the FSAL count of rhs calls, and the bearing model
against Dormand-Prince at a tight tolerance.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from method_agreement import assert_bearing_agrees_with_dormand_prince
from numba import njit
from oscillator import osc_exact, run_osc, slope

from simcore.integrator import Status, integrate
from simcore.integrator.controller import RK23_ERROR_EXPONENT
from simcore.integrator.explicit import EXPLICIT_TABLEAUS
from simcore.integrator.tableau import (
    BS32_A,
    BS32_B,
    BS32_B2,
    BS32_C,
    BS32_E,
    BS32_ERROR_ORDER,
    BS32_N_STAGES,
    BS32_ORDER,
    BS32_P,
)

F = Fraction
# The tableau in exact arithmetic (Bogacki & Shampine 1989, Table 1).
A_EXACT = [[F(0)] * 4, [F(1, 2), F(0), F(0), F(0)], [F(0), F(3, 4), F(0), F(0)],
           [F(2, 9), F(1, 3), F(4, 9), F(0)]]
B_EXACT = [F(2, 9), F(1, 3), F(4, 9), F(0)]
B2_EXACT = [F(7, 24), F(1, 4), F(1, 3), F(1, 8)]
C_EXACT = [F(0), F(1, 2), F(3, 4), F(1)]


@njit
def _forced(t, y, params, work, dydt):
    """A non-autonomous, nonlinear test problem: y0' = -y0 + sin(3t)·y1, y1' = -y0·y1."""
    dydt[0] = -y[0] + math.sin(3.0 * t) * y[1]
    dydt[1] = -y[0] * y[1]


def _run_osc(omega, t_end, **kw):
    return run_osc(omega, [1.0, 0.0], t_end, method="rk23", **kw)


# ---------------------------------------------------------------------------------------------
# Tableau
# ---------------------------------------------------------------------------------------------


def test_tableau_is_scipys_rk23():
    """The same pair as scipy's RK23 (an independent transcription of Bogacki & Shampine):
    scipy's E is b* - b, ours b - b*; its P is the same Hermite dense output."""
    from scipy.integrate._ivp.rk import RK23

    assert BS32_N_STAGES == RK23.n_stages + 1 and BS32_ORDER == RK23.order
    assert BS32_ERROR_ORDER == RK23.error_estimator_order
    np.testing.assert_allclose(BS32_A[:3, :3], RK23.A, rtol=0, atol=1e-16)
    np.testing.assert_allclose(BS32_A[3, :3], RK23.B, rtol=0, atol=1e-16)
    np.testing.assert_allclose(BS32_C[:3], RK23.C, rtol=0, atol=1e-16)
    np.testing.assert_allclose(BS32_E, -RK23.E, rtol=0, atol=1e-16)
    np.testing.assert_allclose(BS32_P, RK23.P, rtol=0, atol=1e-16)


def test_tableau_floats_are_the_exact_fractions():
    np.testing.assert_array_equal(BS32_A, np.array(A_EXACT, dtype=float))
    np.testing.assert_array_equal(BS32_B, np.array(B_EXACT, dtype=float))
    np.testing.assert_array_equal(BS32_B2, np.array(B2_EXACT, dtype=float))
    np.testing.assert_array_equal(BS32_C, np.array(C_EXACT, dtype=float))
    # e = b - b*, each the correctly rounded fraction (the float difference b - b* is off by
    # its own round-off, 3e-17).
    e_exact = [B_EXACT[i] - B2_EXACT[i] for i in range(4)]
    np.testing.assert_array_equal(BS32_E, np.array(e_exact, dtype=float))
    # FSAL: the last stage is evaluated at the propagated solution.
    np.testing.assert_array_equal(BS32_A[-1], BS32_B)
    assert BS32_C[-1] == 1.0


def _order_conditions(b, c, a, order):
    """The Runge-Kutta order conditions up to order 3 (Hairer, Nørsett & Wanner I, Table
    II.2.1): residuals of Σb = 1, Σbc = 1/2, Σbc² = 1/3, Σb·a·c = 1/6."""
    s = len(b)
    res = [sum(b) - 1]
    if order >= 2:
        res.append(sum(b[i] * c[i] for i in range(s)) - F(1, 2))
    if order >= 3:
        res.append(sum(b[i] * c[i] ** 2 for i in range(s)) - F(1, 3))
        res.append(sum(b[i] * a[i][j] * c[j] for i in range(s) for j in range(s)) - F(1, 6))
    return res


def test_order_conditions_exact():
    # The row sums are the nodes (the conditions below assume it).
    for i in range(4):
        assert sum(A_EXACT[i]) == C_EXACT[i]
    assert all(r == 0 for r in _order_conditions(B_EXACT, C_EXACT, A_EXACT, 3))
    assert all(r == 0 for r in _order_conditions(B2_EXACT, C_EXACT, A_EXACT, 2))
    # The embedded solution is of order 2 exactly: it misses an order-3 condition (else the
    # error estimate would be O(h^4) and the controller's exponent 1/3 wrong).
    assert any(r != 0 for r in _order_conditions(B2_EXACT, C_EXACT, A_EXACT, 3))
    # Order 4 fails for the propagated solution: Σ b c³ = 1/4 is not met.
    assert sum(B_EXACT[i] * C_EXACT[i] ** 3 for i in range(4)) != F(1, 4)
    assert RK23_ERROR_EXPONENT == pytest.approx(1.0 / 3.0, abs=1e-15)


def test_dense_output_order_conditions_for_every_theta():
    """b_i(θ) satisfies the order-3 conditions with θ-scaled right-hand sides (Σ b_i(θ) = θ,
    Σ b_i(θ) c_i = θ²/2, Σ b_i(θ) c_i² = θ³/3, Σ b_i(θ) a_ij c_j = θ³/6), exactly, at
    several θ; and b_i(0) = 0, b_i(1) = b_i."""
    p_exact = [[F(1), F(-4, 3), F(5, 9)], [F(0), F(1), F(-2, 3)], [F(0), F(4, 3), F(-8, 9)],
               [F(0), F(-1), F(1)]]
    np.testing.assert_array_equal(BS32_P, np.array(p_exact, dtype=float))
    for theta in (F(0), F(1, 7), F(1, 3), F(1, 2), F(5, 6), F(1)):
        bt = [sum(p_exact[i][m] * theta ** (m + 1) for m in range(3)) for i in range(4)]
        assert sum(bt) == theta
        assert sum(bt[i] * C_EXACT[i] for i in range(4)) == theta ** 2 / 2
        assert sum(bt[i] * C_EXACT[i] ** 2 for i in range(4)) == theta ** 3 / 3
        assert sum(bt[i] * A_EXACT[i][j] * C_EXACT[j]
                   for i in range(4) for j in range(4)) == theta ** 3 / 6
        if theta == 1:
            assert bt == B_EXACT
        if theta == 0:
            assert all(v == 0 for v in bt)


def test_stability_polynomial_and_limits():
    """R(z) = 1 + z + z²/2 + z³/6 (every 3-stage method of order 3); |R(iy)|² = 1 - y⁴/12 +
    y⁶/36 is 1 at y = √3, the imaginary-axis limit; the real-axis limit is 2.5127
    (Hairer & Wanner II, Fig. IV.2.1: the root of 1 - x + x²/2 - x³/6 = -1)."""
    from simcore.apps import profile as prof

    tab = EXPLICIT_TABLEAUS["rk23"]
    c = prof.stability_polynomial(tab.a, tab.a[-1])
    np.testing.assert_allclose(c, [1.0, 1.0, 0.5, 1.0 / 6.0], rtol=1e-15)
    assert prof.stability_limit(0.5 * math.pi, c) == pytest.approx(math.sqrt(3.0), abs=1e-6)
    x = float(np.real([r for r in np.roots([-1 / 6, 0.5, -1.0, 2.0]) if abs(r.imag) < 1e-12][0]))
    assert prof.stability_limit(math.pi, c) == pytest.approx(x, abs=1e-6)
    assert x == pytest.approx(2.5127, abs=1e-4)


# ---------------------------------------------------------------------------------------------
# Kernel
# ---------------------------------------------------------------------------------------------

OMEGA = 2.0 * math.pi
H_STEPS = np.array([1 / 40, 1 / 80, 1 / 160, 1 / 320])


def test_fixed_step_global_convergence_order_3():
    """Global error at t = 1 is O(h³), and so is the error of the dense output at the step
    midpoints (the global error of y_n plus the O(h⁴) local error of the Hermite cubic)."""
    err_end, err_mid = [], []
    scale = np.array([1.0, OMEGA])
    for h in H_STEPS:
        r = _run_osc(OMEGA, 1.0, fixed_step=True, h0=h, rtol=1e-3, atol=1.0,
                     fs_out_hz=1.0 / h, t_out0=h / 2)
        assert r.status == Status.SUCCESS and r.steps == round(1.0 / h)
        err_end.append(np.max(np.abs(r.y - osc_exact(OMEGA, 1.0)) / scale))
        xm, vm = osc_exact(OMEGA, r.out_t)
        err_mid.append(np.max(np.abs(r.out - np.stack([xm, vm], axis=1)) / scale))
    # Tolerance 0.2 on the slope: the four errors span a factor 512; the pairwise slopes of a
    # clean order-3 method differ from 3 by the next term's share, O(h), a few hundredths.
    assert abs(slope(H_STEPS, err_end) - 3.0) <= 0.2, err_end
    assert abs(slope(H_STEPS, err_mid) - 3.0) <= 0.2, err_mid


def _numpy_step(f, t, y, h):
    """One Bogacki-Shampine step in NumPy with scipy's tableau (independent of ours)."""
    from scipy.integrate._ivp.rk import RK23

    k = np.zeros((4, y.size))
    k[0] = f(t, y)
    for s in range(1, 3):
        k[s] = f(t + RK23.C[s] * h, y + h * (RK23.A[s, :s] @ k[:s]))
    y1 = y + h * (RK23.B @ k[:3])
    return y1


def test_one_step_matches_a_numpy_twin():
    def f(t, y):
        return np.array([-y[0] + math.sin(3.0 * t) * y[1], -y[0] * y[1]])

    y0 = np.array([0.7, 1.3])
    for h in (0.3, 0.05):
        r = integrate(_forced, y0, (0.2, 0.2 + h), rtol=1e-3, atol=1.0, fs_out_hz=1.0 / h,
                      fixed_step=True, h0=h, method="rk23")
        assert r.status == Status.SUCCESS and r.steps == 1
        # Round-off only: the same sums in a different order (1e-15 of O(1) values).
        np.testing.assert_allclose(r.y, _numpy_step(f, 0.2, y0, h), rtol=0, atol=1e-14)
        # 3 rhs calls a step: f(t0) and the three new stages, the last one FSAL.
        assert r.rhs_evals == 1 + 3


def test_adaptive_accuracy_and_fsal_count():
    omega = 2.0 * math.pi * 50.0
    t_end = 0.1
    atol_scale = np.array([1.0, omega])
    errs, steps = [], []
    for rtol in (1e-5, 1e-6):
        r = _run_osc(omega, t_end, rtol=rtol, atol=1e-3 * rtol * atol_scale)
        assert r.status == Status.SUCCESS and r.method == "rk23"
        # f(t0), one call of the initial-step selection, 3 per attempted step.
        assert r.rhs_evals == 3 * (r.steps + r.rejected_steps) + 2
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
    # grows with the ~400 steps; measured ~2e-4).
    assert errs[0] < 1e-3


def test_rk23_takes_no_blocks():
    from simcore.errors import InputError

    with pytest.raises(InputError, match="rk23"):
        run_osc(1.0, [1.0, 0.0], 1.0, rtol=1e-3, atol=1e-6, fs_out_hz=10.0, method="rk23",
                stiff_blocks=[[0, 1]])


# ---------------------------------------------------------------------------------------------
# The bearing model
# ---------------------------------------------------------------------------------------------


def test_bearing_model_agrees_with_dormand_prince():
    # The housing acceleration within 2% RMS as well (tests/method_agreement.py).
    assert_bearing_agrees_with_dormand_prince("rk23", housing_rms_share=0.02)
