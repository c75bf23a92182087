"""Tests of the extended-stability pair ``"rk3x"`` of simcore.integrator (4 stages, order 3,
embedded order 2, FSAL).

The pair is built in this project (simcore.integrator.tableau), so there is no published
tableau to compare with; it is checked instead against its construction in exact arithmetic
(the order conditions it meets and the ones it misses, its stability polynomial's free
coefficient c₄ = 1/42), its stability limits computed from that polynomial independently of
the kernel, and the kernel against the convergence order of fixed steps, a NumPy twin of one
step, the FSAL count of rhs calls, and the bearing model against Dormand-Prince at a tight
tolerance.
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
    fixed_step_decay,
    numpy_twin,
    order_residuals,
    ray_boundary,
    stability_coefficients,
)
from oscillator import run_osc

from simcore.integrator.controller import RK3X_ERROR_EXPONENT
from simcore.integrator.explicit import EXPLICIT_TABLEAUS
from simcore.integrator.tableau import (
    RK3X_A,
    RK3X_B,
    RK3X_B2,
    RK3X_C,
    RK3X_E,
    RK3X_ERROR_ORDER,
    RK3X_N_STAGES,
    RK3X_ORDER,
    RK3X_P,
)

F = Fraction
S = 5
A_EXACT = [[F(0)] * S,
           [F(1, 3), F(0), F(0), F(0), F(0)],
           [F(-1, 3), F(1), F(0), F(0), F(0)],
           [F(4, 7), F(-1, 7), F(4, 7), F(0), F(0)],
           [F(1, 8), F(3, 8), F(3, 8), F(1, 8), F(0)]]
B_EXACT = [F(1, 8), F(3, 8), F(3, 8), F(1, 8), F(0)]
B2_EXACT = [F(7, 32), F(9, 32), F(9, 32), F(3, 32), F(1, 8)]
C_EXACT = [F(0), F(1, 3), F(2, 3), F(1), F(1)]
C4 = F(1, 42)  # the stability polynomial's z⁴ coefficient


# ---------------------------------------------------------------------------------------------
# Tableau
# ---------------------------------------------------------------------------------------------


def test_tableau_floats_are_the_exact_fractions():
    assert (RK3X_N_STAGES, RK3X_ORDER, RK3X_ERROR_ORDER) == (5, 3, 2)
    np.testing.assert_array_equal(RK3X_A, np.array(A_EXACT, dtype=float))
    np.testing.assert_array_equal(RK3X_B, np.array(B_EXACT, dtype=float))
    np.testing.assert_array_equal(RK3X_B2, np.array(B2_EXACT, dtype=float))
    np.testing.assert_array_equal(RK3X_C, np.array(C_EXACT, dtype=float))
    e_exact = [B_EXACT[i] - B2_EXACT[i] for i in range(S)]
    np.testing.assert_array_equal(RK3X_E, np.array(e_exact, dtype=float))
    # FSAL: the last stage is evaluated at the propagated solution.
    np.testing.assert_array_equal(RK3X_A[-1], RK3X_B)
    assert RK3X_C[-1] == 1.0
    assert EXPLICIT_TABLEAUS["rk3x"].error_exponent == RK3X_ERROR_EXPONENT


def _residuals(b, order):
    """Residuals of the order conditions up to ``order`` for the weights b on this tableau."""
    return order_residuals(A_EXACT, C_EXACT, b, order)


def test_order_conditions_exact():
    for i in range(S):
        assert sum(A_EXACT[i]) == C_EXACT[i]  # row sums are the nodes
    # Order 3, and of the order-4 conditions exactly the construction's: Σbc³ and Σbcac met,
    # Σbac² = 1/24 + (1 + 2·a43)/72 and Σbaac = c₄ instead of 1/12 and 1/24.
    res = _residuals(B_EXACT, 4)
    assert all(res[k] == 0 for k in ("b", "bc", "bc2", "bac", "bc3", "bcac"))
    assert res["bac2"] + F(1, 12) == F(1, 24) + (1 + 2 * F(4, 7)) / 72
    assert res["baac"] + F(1, 24) == C4
    # The embedded solution: order 2 exactly, BS32's residuals on the order-3 conditions.
    emb = _residuals(B2_EXACT, 3)
    assert emb["b"] == 0 and emb["bc"] == 0
    assert (emb["bc2"], emb["bac"]) == (F(1, 24), F(1, 48))
    assert B2_EXACT[-1] == F(1, 8)
    assert RK3X_ERROR_EXPONENT == pytest.approx(1.0 / 3.0, abs=1e-15)


def test_stability_polynomial_coefficients_exact():
    """R(z) = Σ_k (b^T A^(k-1) 1) z^k: 1, 1, 1/2, 1/6 (order 3) and c₄ = 1/42; A is
    nilpotent of index 4 on the first four stages, so there is no z⁵ term."""
    assert stability_coefficients(A_EXACT, B_EXACT, 5) == [1, 1, F(1, 2), F(1, 6), C4, 0]


def test_stability_limits_extend_the_real_axis():
    """Against Bogacki-Shampine (R = 1 + z + z²/2 + z³/6): per rhs call (4 against 3) the
    real-axis limit grows from 2.513/3 = 0.84 to 4.40/4 = 1.10, and on the rays of the
    bearing's contact modes (94.5-102.7°) it stays within 8% of rk23's (0.66-0.74 against
    0.70-0.80). The kernel's own polynomial (simcore.apps.profile from the float tableau)
    agrees with the exact one."""
    from simcore.apps import profile as prof

    tab = EXPLICIT_TABLEAUS["rk3x"]
    c = prof.stability_polynomial(tab.a, tab.a[-1])
    np.testing.assert_allclose(c, [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 42.0], rtol=1e-14,
                               atol=1e-16)
    bs = np.array([1.0, 1.0, 0.5, 1.0 / 6.0])
    real = ray_boundary(c, math.pi)
    # The real-axis limit is where R(-x) returns to +1 (R(-x) = -1 has no real root): x = 0 or
    # x³ - 7x² + 21x - 42 = 0, whose real root is 4.3963.
    x = float(np.real([r for r in np.roots([1.0, -7.0, 21.0, -42.0]) if abs(r.imag) < 1e-9][0]))
    assert x == pytest.approx(4.3963, abs=1e-4)
    assert real == pytest.approx(x, abs=1e-3)
    assert prof.stability_limit(math.pi, c) == pytest.approx(real, abs=1e-3)
    assert real / 4 > 1.3 * ray_boundary(bs, math.pi) / 3
    for deg in (94.5, 98.0, 102.7):
        ang = math.radians(deg)
        assert ray_boundary(c, ang) / 4 > 0.92 * ray_boundary(bs, ang) / 3, deg


def test_dense_output_order_conditions_for_every_theta():
    """b_i(θ) satisfies the order-3 conditions with θ-scaled right-hand sides, exactly, at
    several θ; b_i(0) = 0, b_i(1) = b_i."""
    p_exact = [[F(1), F(-13, 8), F(3, 4)], [F(0), F(9, 8), F(-3, 4)],
               [F(0), F(9, 8), F(-3, 4)], [F(0), F(3, 8), F(-1, 4)], [F(0), F(-1), F(1)]]
    np.testing.assert_array_equal(RK3X_P, np.array(p_exact, dtype=float))
    assert_hermite_dense_output(p_exact, A_EXACT, B_EXACT, C_EXACT)


# ---------------------------------------------------------------------------------------------
# Kernel
# ---------------------------------------------------------------------------------------------

def test_fixed_step_global_convergence_order_3():
    assert_fixed_step_order_3("rk3x")


def test_one_step_matches_a_numpy_twin():
    assert_one_step_matches("rk3x", numpy_twin(A_EXACT, C_EXACT), calls_per_step=4)


def test_adaptive_accuracy_and_fsal_count():
    assert_adaptive_accuracy_and_fsal_count("rk3x", calls_per_step=4)


def test_stiff_real_decay_is_stable_where_rk23_is_not():
    """y' = λy with λ = -1e5 1/s at fixed h = 4e-5 s (hλ = -4.0): inside rk3x's real interval
    (4.40), outside rk23's (2.51). Over 50 steps rk3x decays as |R(-4)|^50 (|R(-4)| = 3/7),
    rk23 grows (|R(-4)| = 17/3)."""
    out = {method: fixed_step_decay(method, -1e5, 4e-5, 50) for method in ("rk3x", "rk23")}
    r4 = abs(1 - 4 + 16 / 2 - 64 / 6 + 256 / 42)
    assert r4 == pytest.approx(3 / 7, rel=1e-12)
    assert out["rk3x"] == pytest.approx(r4 ** 50, rel=1e-9)
    assert out["rk3x"] < 1e-4 and out["rk23"] > 1e20


def test_rk3x_takes_no_blocks():
    from simcore.errors import InputError

    with pytest.raises(InputError, match="rk3x"):
        run_osc(1.0, [1.0, 0.0], 1.0, rtol=1e-3, atol=1e-6, fs_out_hz=10.0, method="rk3x",
                stiff_blocks=[[0, 1]])


# ---------------------------------------------------------------------------------------------
# The bearing model
# ---------------------------------------------------------------------------------------------


def test_bearing_model_agrees_with_dormand_prince():
    assert_bearing_agrees_with_dormand_prince("rk3x", housing_rms_share=0.02)
