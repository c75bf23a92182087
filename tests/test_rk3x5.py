"""Tests of the heavy presets' pair ``"rk3x5"`` of simcore.integrator (5 stages and an FSAL
sixth, order 3, embedded order 2).

Built in this project (simcore.integrator.tableau), so there is no published tableau to
compare with: checked against its construction in exact arithmetic (Boole's nodes and weights,
the order conditions met and the one of order 4 missed, the stability coefficients c₄ = 3/100
and c₅ = 1/512), its real-axis limit from the polynomial's roots independently of the kernel,
and the kernel against the convergence order of fixed steps, a NumPy twin of one step, the
FSAL count of rhs calls, a stiff decay that rk3x cannot take, and the bearing model against
Dormand-Prince at a tight tolerance.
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
    dot,
    fixed_step_decay,
    numpy_twin,
    order_residuals,
    ray_boundary,
    stability_coefficients,
)

from simcore.integrator.controller import RK3X5_ERROR_EXPONENT
from simcore.integrator.explicit import EXPLICIT_TABLEAUS
from simcore.integrator.tableau import (
    RK3X5_A,
    RK3X5_B,
    RK3X5_B2,
    RK3X5_C,
    RK3X5_E,
    RK3X5_ERROR_ORDER,
    RK3X5_N_STAGES,
    RK3X5_ORDER,
    RK3X5_P,
)

F = Fraction
S = 6
B_EXACT = [F(7, 90), F(32, 90), F(12, 90), F(32, 90), F(7, 90), F(0)]  # Boole's rule
C_EXACT = [F(0), F(1, 4), F(1, 2), F(3, 4), F(1), F(1)]
A_EXACT = [[F(0)] * S,
           [F(1, 4), F(0), F(0), F(0), F(0), F(0)],
           [F(1, 4), F(1, 4), F(0), F(0), F(0), F(0)],
           [F(-195, 1408), F(63, 704), F(1125, 1408), F(0), F(0), F(0)],
           [F(5403, 7700), F(369, 550), F(-963, 1100), F(88, 175), F(0), F(0)],
           B_EXACT]
B2_EXACT = [F(37, 360), F(22, 45), F(-1, 12), F(13, 45), F(7, 90), F(1, 8)]
C4 = F(3, 100)  # the stability polynomial's z⁴ coefficient
C5 = F(1, 512)  # and its z⁵ coefficient


def _r(x):
    """R(x) = 1 + x + x²/2 + x³/6 + c₄x⁴ + c₅x⁵ in closed form (floats)."""
    return 1 + x + x**2 / 2 + x**3 / 6 + float(C4) * x**4 + float(C5) * x**5


# ---------------------------------------------------------------------------------------------
# Tableau
# ---------------------------------------------------------------------------------------------


def test_tableau_floats_are_the_exact_fractions():
    assert (RK3X5_N_STAGES, RK3X5_ORDER, RK3X5_ERROR_ORDER) == (6, 3, 2)
    np.testing.assert_array_equal(RK3X5_A, np.array(A_EXACT, dtype=float))
    np.testing.assert_array_equal(RK3X5_B, np.array(B_EXACT, dtype=float))
    np.testing.assert_array_equal(RK3X5_B2, np.array(B2_EXACT, dtype=float))
    np.testing.assert_array_equal(RK3X5_C, np.array(C_EXACT, dtype=float))
    e_exact = [B_EXACT[i] - B2_EXACT[i] for i in range(S)]
    np.testing.assert_array_equal(RK3X5_E, np.array(e_exact, dtype=float))
    # FSAL: the last stage is evaluated at the propagated solution.
    np.testing.assert_array_equal(RK3X5_A[-1], RK3X5_B)
    assert RK3X5_C[-1] == 1.0
    assert EXPLICIT_TABLEAUS["rk3x5"].error_exponent == RK3X5_ERROR_EXPONENT
    assert RK3X5_ERROR_EXPONENT == pytest.approx(1.0 / 3.0, abs=1e-15)


def test_order_conditions_exact():
    for i in range(S):
        assert sum(A_EXACT[i]) == C_EXACT[i]  # row sums are the nodes
        assert 0 <= C_EXACT[i] <= 1
    # Order 3, and of the order-4 conditions all but Σbaac = 1/24, which is c₄ (the price of
    # the longer real interval); Boole's rule is exact for quintics, so Σbc⁴ = 1/5 too.
    res = order_residuals(A_EXACT, C_EXACT, B_EXACT, 4)
    assert all(res[k] == 0 for k in ("b", "bc", "bc2", "bac", "bc3", "bcac", "bac2"))
    assert res["baac"] + F(1, 24) == C4
    assert dot(B_EXACT, [x ** 4 for x in C_EXACT]) == F(1, 5)
    # The embedded solution: order 2 exactly, rk3x's (BS32's) residuals on the order-3
    # conditions, so that the error estimate sees the third-order error; 1/8 on the FSAL stage,
    # no error weight on stage 5.
    emb = order_residuals(A_EXACT, C_EXACT, B2_EXACT, 3)
    assert emb["b"] == 0 and emb["bc"] == 0
    assert (emb["bc2"], emb["bac"]) == (F(1, 24), F(1, 48))
    assert B2_EXACT[-1] == F(1, 8) and B2_EXACT[4] == B_EXACT[4]


def test_stability_polynomial_coefficients_exact():
    """R(z) = Σ_k (b^T A^(k-1) 1) z^k: 1, 1, 1/2, 1/6 (order 3), c₄ = 3/100 and c₅ = 1/512 =
    b₅·a54·a43·a32·a21; A is nilpotent of index 5 on the first five stages (no z⁶ term)."""
    coef = stability_coefficients(A_EXACT, B_EXACT, 6)
    assert coef == [1, 1, F(1, 2), F(1, 6), C4, C5, 0]
    chain = B_EXACT[4] * A_EXACT[4][3] * A_EXACT[3][2] * A_EXACT[2][1] * A_EXACT[1][0]
    assert chain == C5


def test_real_axis_limit_from_the_roots():
    """The real-axis limit is the smallest x > 0 with |R(-x)| = 1, from the roots of
    R(-x) - 1 = -x·(1 - x/2 + x²/6 - c₄x³ + c₅x⁴) and R(-x) + 1 (numpy.roots): 7.862, 1.79
    times rk3x's 4.3963 (1.43 per rhs call, 5 against 4), where R reaches -1. |R(-x)| stays
    below 1 inside it (a scan), its interior extrema -0.05 and +0.75 (a margin of 0.25 to
    the edge), and the kernel's own polynomial (simcore.apps.profile, from the float
    tableau) agrees."""
    from simcore.apps import profile as prof

    c4, c5 = float(C4), float(C5)
    # Descending powers of x: R(-x) - 1 = x·(-c₅x⁴ + c₄x³ - x²/6 + x/2 - 1), R(-x) + 1.
    plus = np.roots([-c5, c4, -1 / 6, 1 / 2, -1.0])
    minus = np.roots([-c5, c4, -1 / 6, 1 / 2, -1.0, 2.0])
    real_pos = [r.real for r in np.concatenate([plus, minus])
                if abs(r.imag) < 1e-9 and r.real > 1e-9]
    x = min(real_pos)
    assert x == pytest.approx(7.862, abs=1e-3)
    assert _r(-x) == pytest.approx(-1.0, abs=1e-9)  # it ends where R reaches -1
    tab = EXPLICIT_TABLEAUS["rk3x5"]
    c = prof.stability_polynomial(tab.a, tab.a[-1])
    np.testing.assert_allclose(c, [1.0, 1.0, 0.5, 1.0 / 6.0, c4, c5], rtol=1e-14, atol=1e-16)
    assert ray_boundary(c, math.pi) == pytest.approx(x, abs=1e-3)
    assert prof.stability_limit(math.pi, c) == pytest.approx(x, abs=1e-3)
    # Inside: |R| < 1; the interior extrema are where R'(-x) = 0 (numpy.roots of R', the
    # closed form), -0.051 at x = 3.256 and +0.749 at 6.391.
    xs = np.linspace(0.0, x, 20001)[1:-1]
    assert np.all(np.abs(_r(-xs)) < 1.0)
    # R'(z) = 1 + z + z²/2 + 4c₄z³ + 5c₅z⁴ at z = -x, in descending powers of x.
    crit = sorted(r.real for r in np.roots([5 * c5, -4 * c4, 1 / 2, -1.0, 1.0])
                  if abs(r.imag) < 1e-9 and 0 < r.real < x)
    assert len(crit) == 2
    np.testing.assert_allclose([_r(-v) for v in crit], [-0.051, 0.749], atol=1e-3)
    assert max(abs(_r(-v)) for v in crit) < 0.75
    rk3x_limit = float(np.real([r for r in np.roots([1.0, -7.0, 21.0, -42.0])
                                if abs(r.imag) < 1e-9][0]))
    assert (x / 5) / (rk3x_limit / 4) > 1.4


def test_dense_output_order_conditions_for_every_theta():
    """The cubic Hermite interpolant: b_i(θ) meets the order-3 conditions with θ-scaled
    right-hand sides, exactly; b_i(0) = 0, b_i(1) = b_i."""
    b = B_EXACT
    # Rows: [θ, θ², θ³] coefficients of (3θ² - 2θ³)·b_i, plus θ - 2θ² + θ³ on k_1 and
    # θ³ - θ² on k_6.
    p_exact = [[F(1), 3 * b[0] - 2, 1 - 2 * b[0]]] + \
              [[F(0), 3 * b[i], -2 * b[i]] for i in range(1, 5)] + [[F(0), F(-1), F(1)]]
    np.testing.assert_array_equal(RK3X5_P, np.array(p_exact, dtype=float))
    assert_hermite_dense_output(p_exact, A_EXACT, B_EXACT, C_EXACT)


# ---------------------------------------------------------------------------------------------
# Kernel
# ---------------------------------------------------------------------------------------------

def test_fixed_step_global_convergence_order_3():
    assert_fixed_step_order_3("rk3x5")


def test_one_step_matches_a_numpy_twin():
    assert_one_step_matches("rk3x5", numpy_twin(A_EXACT, C_EXACT), calls_per_step=5)


def test_adaptive_accuracy_and_fsal_count():
    assert_adaptive_accuracy_and_fsal_count("rk3x5", calls_per_step=5)


def test_stiff_real_decay_is_stable_where_rk3x_is_not():
    """y' = λy with λ = -1e5 1/s at fixed h = 6e-5 s (hλ = -6.0): inside rk3x5's real interval
    (7.86), outside rk3x's (4.40). Over 50 steps rk3x5 decays as |R(-6)|^50 with |R(-6)| =
    277/400 from the closed form; rk3x grows with its |R(-6)| = 55/7."""
    out = {method: fixed_step_decay(method, -1e5, 6e-5, 50) for method in ("rk3x5", "rk3x")}
    r6 = abs(_r(-6.0))
    assert r6 == pytest.approx(277 / 400, rel=1e-12)
    r6_rk3x = abs(1 - 6 + 36 / 2 - 216 / 6 + 1296 / 42)
    assert r6_rk3x == pytest.approx(55 / 7, rel=1e-12)
    # 50 steps of round-off on a 1e-8 result: 1e-9 relative.
    assert out["rk3x5"] == pytest.approx(r6 ** 50, rel=1e-9)
    assert out["rk3x5"] < 1e-7 and out["rk3x"] > 1e40


# ---------------------------------------------------------------------------------------------
# The bearing model
# ---------------------------------------------------------------------------------------------


def test_bearing_model_agrees_with_dormand_prince():
    """The most loaded ball's inner load within 1% (tests/method_agreement.py). The housing
    signal is not asked for here: over these 4 ms from the quasi-static start it differs from
    the reference by 9.5% of its RMS at rtol 1e-4 (0.35% at 3e-5, 0.07% at 1e-5), set in the
    first 0.3 ms and carried by the anti-alias filter's Q = 27.5 section; rk3x shows the same
    branch at rtol 2e-4 with other PI gains (12%), so it is a property of this start, not of
    the pair (docs/model.md §6, "rk3x5")."""
    assert_bearing_agrees_with_dormand_prince("rk3x5", housing_rms_share=None)
