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
from order3_checks import (
    assert_adaptive_accuracy_and_fsal_count,
    assert_fixed_step_order_3,
    assert_hermite_dense_output,
    assert_one_step_matches,
)
from oscillator import run_osc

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
    assert_hermite_dense_output(p_exact, A_EXACT, B_EXACT, C_EXACT)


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

def test_fixed_step_global_convergence_order_3():
    assert_fixed_step_order_3("rk23")


def _numpy_step(f, t, y, h):
    """One Bogacki-Shampine step in NumPy with scipy's tableau (independent of ours)."""
    from scipy.integrate._ivp.rk import RK23

    k = np.zeros((4, y.size))
    k[0] = f(t, y)
    for s in range(1, 3):
        k[s] = f(t + RK23.C[s] * h, y + h * (RK23.A[s, :s] @ k[:s]))
    return y + h * (RK23.B @ k[:3])


def test_one_step_matches_a_numpy_twin():
    assert_one_step_matches("rk23", _numpy_step, calls_per_step=3)


def test_adaptive_accuracy_and_fsal_count():
    assert_adaptive_accuracy_and_fsal_count("rk23", calls_per_step=3)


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
