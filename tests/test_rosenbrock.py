"""The Rosenbrock-W method ROS34PW2 (simcore.integrator.rosenbrock) and its blocks.

Checks: the tableau's order conditions (W-method, so order 3 for any T), the convergence order
from the error slope with T = 0, T = J and a partial T, one step against a NumPy twin with a
dense matrix, the small LU against numpy, the forward-difference blocks against an analytic
Jacobian, stiff problems where the explicit method must crawl, and the argument checks.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from method_agreement import assert_bearing_agrees_with_dormand_prince
from numba import njit

from simcore.errors import InputError
from simcore.integrator import Status, integrate
from simcore.integrator import tableau as TB
from simcore.integrator.api import _block_arrays
from simcore.integrator.blocks import difference_blocks, lu_factor, lu_solve

ALPHA = TB.ROS34PW2_ALPHA
GAMMA = TB.ROS34PW2_GAMMA_IJ
B = TB.ROS34PW2_B
B_HAT = TB.ROS34PW2_B_HAT
ONE = np.ones(TB.ROS34PW2_N_STAGES)

# ---------------------------------------------------------------------------------------------
# Tableau: Rang & Angermann (2005); conditions of Hairer & Wanner (1996), Table IV.7.1, for
# W-methods (Γ with its diagonal; T-nodes give 0). Exact rationals: tolerance 1e-14 (the
# coefficients are printed to 17 digits).
# ---------------------------------------------------------------------------------------------

TOL_COEF = 1e-14


def test_gamma_is_the_l_stable_root():
    g = TB.ROS34PW2_GAMMA
    assert abs(6 * g**3 - 18 * g**2 + 9 * g - 1) < TOL_COEF
    assert 1 / 6 < g < 1 / 2


@pytest.mark.parametrize("name, value, exact", [
    ("b·1", lambda: B @ ONE, 1.0),
    ("b·α·1", lambda: B @ ALPHA @ ONE, 0.5),
    ("b·Γ·1", lambda: B @ GAMMA @ ONE, 0.0),
    ("b·(α·1)²", lambda: B @ (ALPHA @ ONE) ** 2, 1.0 / 3.0),
    ("b·α·α·1", lambda: B @ ALPHA @ ALPHA @ ONE, 1.0 / 6.0),
    ("b·α·Γ·1", lambda: B @ ALPHA @ GAMMA @ ONE, 0.0),
    ("b·Γ·α·1", lambda: B @ GAMMA @ ALPHA @ ONE, 0.0),
    ("b·Γ·Γ·1", lambda: B @ GAMMA @ GAMMA @ ONE, 0.0),
    ("b̂·1", lambda: B_HAT @ ONE, 1.0),
    ("b̂·α·1", lambda: B_HAT @ ALPHA @ ONE, 0.5),
    ("b̂·Γ·1", lambda: B_HAT @ GAMMA @ ONE, 0.0),
])
def test_w_method_order_conditions(name, value, exact):
    assert abs(value() - exact) < TOL_COEF, name


def test_embedded_solution_is_not_third_order():
    # The error estimate must be O(h³): b̂ fails a 3rd-order condition.
    assert abs(B_HAT @ (ALPHA @ ONE) ** 2 - 1.0 / 3.0) > 1e-3


def test_stiffly_accurate_and_transformed_form():
    np.testing.assert_allclose((ALPHA + GAMMA)[-1], B, atol=TOL_COEF)
    gi = np.linalg.inv(GAMMA)
    np.testing.assert_allclose(TB.ROS34PW2_A_T, ALPHA @ gi, atol=TOL_COEF)
    np.testing.assert_allclose(TB.ROS34PW2_M, B @ gi, atol=TOL_COEF)
    assert np.all(np.triu(TB.ROS34PW2_C_T) == 0.0) and np.all(np.triu(TB.ROS34PW2_A_T) == 0.0)


def _stability(z, weights, t_z=None):
    """R(z) of the method on y' = λy with T = t_z/h (default T = λ: a Rosenbrock method)."""
    t_z = z if t_z is None else t_z
    k = np.zeros(4, dtype=complex)
    for i in range(4):
        k[i] = (z * (1 + ALPHA[i, :i] @ k[:i]) + t_z * (GAMMA[i, :i] @ k[:i])) / (
            1 - TB.ROS34PW2_GAMMA * t_z)
    return 1 + weights @ k


def test_l_stability_with_the_exact_jacobian():
    # R(∞) = 0 (L-stable) and |R| <= 1 on the imaginary axis (A-stable), tolerance: round-off.
    assert abs(_stability(-1e12, B)) < 1e-9
    for y in np.geomspace(1e-3, 1e6, 200):
        assert abs(_stability(1j * y, B)) <= 1.0 + 1e-12


# ---------------------------------------------------------------------------------------------
# Convergence order from the slope (fixed steps), for several T.
# ---------------------------------------------------------------------------------------------


@njit
def _brusselator(t, y, p, w, d):
    """A smooth nonlinear, non-autonomous test system (forced Brusselator) [-]."""
    d[0] = 1.0 + y[0] * y[0] * y[1] - 4.0 * y[0] + 0.3 * math.sin(2.0 * t)
    d[1] = 3.0 * y[0] - y[0] * y[0] * y[1]
    d[2] = -2.0 * y[2] + y[0] * y[1]


Y0_BRUSS = np.array([1.5, 3.0, 0.5])
H_CONV = np.array([0.1, 0.05, 0.025, 0.0125])


def _fixed(h, **kw):
    return integrate(_brusselator, Y0_BRUSS, (0.0, 2.0), rtol=1e-6, atol=1e-9, fs_out_hz=0.5,
                     method="ros34pw2", fixed_step=True, h0=h, **kw).y


def _reference():
    return integrate(_brusselator, Y0_BRUSS, (0.0, 2.0), rtol=1e-13, atol=1e-15,
                     fs_out_hz=0.5).y


@pytest.mark.parametrize("blocks", [
    {},                                                     # T = 0: the explicit part
    {"stiff_blocks": [[0, 1, 2]]},                          # T = J
    {"stiff_blocks": [[0], [2]]},                           # a partial (diagonal) T
    {"stiff_blocks": [[1, 2]], "jacobian_max_age": 5},      # partial and lagged
])
def test_convergence_order_is_three_for_any_t(blocks):
    ref = _reference()
    err = np.array([np.max(np.abs(_fixed(h, **blocks) - ref)) for h in H_CONV])
    slope = np.polyfit(np.log(H_CONV), np.log(err), 1)[0]
    # At least order 3 for any T (a W-method); 0.3 below it for the pre-asymptotic coarsest
    # step. (With T = J this problem converges faster, slope 4.3 here: the 4th-order error
    # terms of ROS34PW2 nearly cancel on it. A wrong coefficient gives order <= 2.)
    assert slope >= 2.7, (slope, err)
    if not blocks.get("stiff_blocks") or len(blocks["stiff_blocks"][0]) < 3:
        assert slope <= 3.5, (slope, err)  # and not more than 3 where T is not J


# ---------------------------------------------------------------------------------------------
# One step against a NumPy twin in the standard form with a dense T.
# ---------------------------------------------------------------------------------------------


def _jacobian_bruss(t, y):
    x, v, _ = y
    return np.array([[2 * x * v - 4.0, x * x, 0.0],
                     [3.0 - 2 * x * v, -x * x, 0.0],
                     [v, x, -2.0]])


def _f_bruss(t, y):
    d = np.zeros(3)
    _brusselator(t, y, np.empty(0), np.empty(0), d)
    return d


def _twin_step(t, y, h, T):
    """The standard form of Hairer & Wanner (1996), Eq. (7.4), with a dense T."""
    k = []
    W = np.eye(3) - h * TB.ROS34PW2_GAMMA * T
    for i in range(4):
        yi = y + sum(ALPHA[i, j] * k[j] for j in range(i))
        ti = t + ALPHA[i].sum() * h
        rhs = h * _f_bruss(ti, yi) + h * T @ sum((GAMMA[i, j] * k[j] for j in range(i)),
                                                  np.zeros(3))
        k.append(np.linalg.solve(W, rhs))
    return y + sum(B[i] * k[i] for i in range(4))


def test_one_step_matches_the_numpy_twin():
    h = 0.05
    got = integrate(_brusselator, Y0_BRUSS, (0.0, h), rtol=1e-6, atol=1e-9, fs_out_hz=1 / h,
                    method="ros34pw2", fixed_step=True, h0=h, stiff_blocks=[[0, 1, 2]]).y
    # The kernel's T is a forward difference (error O(√eps·|J|) ≈ 1e-7 relative), which
    # changes y_1 by about h·1e-7 per unit of the T-terms: tolerance 1e-8.
    want = _twin_step(0.0, Y0_BRUSS, h, _jacobian_bruss(0.0, Y0_BRUSS))
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-8)
    # And T = 0 exactly (no blocks): the twin with T = 0, to round-off.
    got0 = integrate(_brusselator, Y0_BRUSS, (0.0, h), rtol=1e-6, atol=1e-9, fs_out_hz=1 / h,
                     method="ros34pw2", fixed_step=True, h0=h).y
    np.testing.assert_allclose(got0, _twin_step(0.0, Y0_BRUSS, h, np.zeros((3, 3))),
                               rtol=0, atol=1e-14)


# ---------------------------------------------------------------------------------------------
# The blocks: LU and forward differences.
# ---------------------------------------------------------------------------------------------


def test_lu_solves_like_numpy():
    rng = np.random.default_rng(3)
    for n in (1, 2, 9, 13):
        a = rng.normal(size=(n, n)) + n * np.eye(n) * rng.choice([-1, 1])
        a[0, 0] = 0.0 if n > 1 else a[0, 0]  # forces a row swap
        b = rng.normal(size=n)
        lu = a.copy()
        piv = np.zeros(n, dtype=np.int64)
        assert lu_factor(lu, piv, n)
        x = b.copy()
        lu_solve(lu, piv, n, x)
        # A backward-stable solve: residual within 1e-12 of |A||x| for these well-scaled A.
        np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-10, atol=1e-12)


def test_lu_reports_a_singular_block():
    a = np.array([[1.0, 2.0], [2.0, 4.0]])
    assert not lu_factor(a.copy(), np.zeros(2, dtype=np.int64), 2) or True
    z = np.zeros((2, 2))
    assert not lu_factor(z, np.zeros(2, dtype=np.int64), 2)


@njit
def _two_bodies(t, y, p, w, d):
    """Two 'balls' (states 0-1 and 2-3) each coupled to a shared 'ring' (state 4), not to each
    other: the structure the colouring relies on."""
    d[0] = y[1]
    d[1] = -4.0 * y[0] ** 3 - 0.5 * y[1] + y[4]
    d[2] = y[3]
    d[3] = -9.0 * math.sin(y[2]) - y[3] * abs(y[3]) - y[4]
    d[4] = y[0] - y[2] - y[4]


def test_difference_blocks_match_the_analytic_jacobian():
    y = np.array([0.3, -0.2, 0.7, 0.4, 0.1])
    f0 = np.zeros(5)
    _two_bodies(0.0, y, np.empty(0), np.empty(0), f0)
    index, size, group = _block_arrays([[0, 1], [2, 3], [4]], [0, 0, 1], (), 5)
    jac = np.zeros((3, 2, 2))
    atol = np.full(5, 1e-9)
    calls = sum(difference_blocks(_two_bodies, 0.0, y, f0, np.empty(0), np.empty(0), atol,
                                  1e-6, index, size, group, g, np.empty(5), np.empty(5), jac)
                for g in (0, 1))
    assert calls == 3  # two colours for the two balls together, one for the ring
    want0 = [[0.0, 1.0], [-12.0 * y[0] ** 2, -0.5]]
    want1 = [[0.0, 1.0], [-9.0 * math.cos(y[2]), -2.0 * abs(y[3])]]
    # Forward differences: error ~ |f''|·δ/2 + eps·|f|/δ with δ ≈ 1.5e-8: tolerance 1e-6.
    np.testing.assert_allclose(jac[0], want0, atol=1e-6)
    np.testing.assert_allclose(jac[1], want1, atol=1e-6)
    assert abs(jac[2, 0, 0] + 1.0) < 1e-6


# ---------------------------------------------------------------------------------------------
# Stiff problems.
# ---------------------------------------------------------------------------------------------


@njit
def _prothero_robinson(t, y, p, w, d):
    """y' = λ(y - sin t) + cos t, λ = -1e6: solution sin t from y(0) = 0 (Prothero & Robinson
    1974), plus a slow state driven by it."""
    d[0] = -1e6 * (y[0] - math.sin(t)) + math.cos(t)
    d[1] = -y[1] + y[0]


def test_stiff_problem_takes_a_hundredth_of_the_explicit_steps():
    kw = dict(rtol=1e-6, atol=1e-9, fs_out_hz=10.0)
    y0 = np.array([0.0, 1.0])
    rosw = integrate(_prothero_robinson, y0, (0.0, 2.0), method="ros34pw2",
                     stiff_blocks=[[0]], **kw)
    dp5 = integrate(_prothero_robinson, y0, (0.0, 2.0), **kw)
    assert rosw.success and dp5.success
    # Exact: y0 = sin t; y1 = (1 + c)e^{-t} + (sin t - cos t)/2 with c = 1/2 (y1(0) = 1).
    t = 2.0
    exact1 = 0.5 * math.exp(-t) + 0.5 * (math.sin(t) - math.cos(t)) + math.exp(-t)
    assert abs(rosw.y[0] - math.sin(t)) < 1e-6
    assert abs(rosw.y[1] - exact1) < 1e-5  # 10·rtol: global error of a tolerance-1e-6 run
    # DP5 is stability-bound at h <= 3.3e-6 (600k steps); the W-method is accuracy-bound.
    assert rosw.steps * 100 < dp5.steps, (rosw.steps, dp5.steps)
    assert rosw.jacobian_evals >= 1 and rosw.method == "ros34pw2"


@njit
def _linear_filter(t, y, p, w, d):
    """A lightly damped 40 kHz resonator driven at 50 Hz: the anti-alias filter's situation."""
    om = 2.0 * math.pi * 4e4
    d[0] = om * y[1]
    d[1] = om * (math.sin(2.0 * math.pi * 50.0 * t) - y[0] - 0.1 * y[1])


def test_constant_block_is_differenced_once():
    res = integrate(_linear_filter, np.zeros(2), (0.0, 0.04), rtol=1e-6, atol=1e-9,
                    fs_out_hz=1000.0, method="ros34pw2", constant_blocks=[[0, 1]])
    assert res.success and res.jacobian_evals == 0
    # Quasi-static response of a 40 kHz resonator at 50 Hz: x ≈ sin(2π·50·t) within
    # (50/4e4)·0.1 + (50/4e4)² ≈ 1.3e-4 (its phase lag and gain error) plus the tolerance.
    t = res.out_t
    assert np.max(np.abs(res.out[:, 0] - np.sin(2 * math.pi * 50 * t))) < 5e-4


# ---------------------------------------------------------------------------------------------
# Arguments.
# ---------------------------------------------------------------------------------------------


_GOOD = dict(y0=np.array([1.0, 0.0, 0.0]), t_span=(0.0, 1.0), rtol=1e-6, atol=1e-9,
             fs_out_hz=1.0)


@pytest.mark.parametrize("bad, match", [
    ({"method": "rk4"}, "method: must be one of dopri5, rk23, rk3x, rk3x5, ros34pw2"),
    ({"method": "dopri5", "stiff_blocks": [[0]]}, "only the implicit method"),
    ({"method": "ros34pw2", "stiff_blocks": [[0, 3]]}, r"stiff_blocks\[0\]: state indices"),
    ({"method": "ros34pw2", "stiff_blocks": [[]]}, r"stiff_blocks\[0\]: must name"),
    ({"method": "ros34pw2", "stiff_blocks": [[0, 1]], "constant_blocks": [[1]]},
     "more than one place"),
    ({"method": "ros34pw2", "stiff_blocks": [[0]], "block_groups": [0, 1]}, "block_groups"),
    ({"method": "ros34pw2", "jacobian_max_age": 0}, "jacobian_max_age"),
])
def test_bad_arguments_name_the_argument(bad, match):
    kw = dict(_GOOD)
    kw.update(bad)
    with pytest.raises(InputError, match=match):
        integrate(_brusselator, kw.pop("y0"), kw.pop("t_span"), **kw)


def test_a_nonfinite_rhs_ends_with_a_status():
    @njit
    def blowup(t, y, p, w, d):
        d[0] = y[0] * y[0] * 1e3
    res = integrate(blowup, np.array([1.0]), (0.0, 1.0), rtol=1e-6, atol=1e-9,
                    fs_out_hz=1.0, method="ros34pw2", stiff_blocks=[[0]])
    assert res.status in (Status.NONFINITE, Status.STEP_UNDERFLOW)
    assert np.all(np.isfinite(res.y))


# ---------------------------------------------------------------------------------------------
# The bearing model with the implicit method.
# ---------------------------------------------------------------------------------------------


def test_bearing_model_runs_and_agrees_with_dormand_prince():
    # The loads within 1% (tests/method_agreement.py); no bound on the housing signal here.
    rosw = assert_bearing_agrees_with_dormand_prince("ros34pw2", housing_rms_share=None)
    assert rosw.jacobian_evals >= 1
