"""The integrators' tableaus: Dormand & Prince (1980) RK5(4)7M, Bogacki & Shampine (1989)
RK3(2), RK3X (a 4-stage order-3 pair with an extended real stability interval, built for
the bearing model) and RK3X5 (its 5-stage sibling with a longer real interval, for the heavy
presets) with their dense output, and the Rosenbrock-W method ROS34PW2 of Rang &
Angermann (2005).

Module constants, read-only, checked against their order conditions in
``tests/test_integrator.py``, ``tests/test_rk23.py``, ``tests/test_rk3x.py``,
``tests/test_rk3x5.py`` and ``tests/test_rosenbrock.py``.
"""

from __future__ import annotations

import numpy as np

DP54_N_STAGES = 7
"""Number of stages (the 7th is f(t + h, y_new), reused as the next step's 1st: FSAL)."""

DP54_ORDER = 5
"""Order of the propagated solution (local extrapolation)."""

DP54_ERROR_ORDER = 4
"""Order of the embedded solution whose difference is the error estimate."""

DP54_C = np.array([0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0], dtype=np.float64)
"""Stage nodes c_i [-] (fractions of the step)."""

DP54_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0,
         0.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0],
    ],
    dtype=np.float64,
)
"""Runge-Kutta matrix a_ij [-], shape (7, 7), strictly lower triangular."""

DP54_B = np.array(
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0],
    dtype=np.float64,
)
"""Weights b_i [-] of the 5th-order solution (equal to the last row of A: FSAL)."""

DP54_B4 = np.array(
    [5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0,
     187.0 / 2100.0, 1.0 / 40.0],
    dtype=np.float64,
)
"""Weights b*_i [-] of the embedded 4th-order solution."""

DP54_E = np.array(
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0,
     -1.0 / 40.0],
    dtype=np.float64,
)
"""Error weights e_i = b_i - b*_i [-]; the local error estimate is h * sum_i e_i k_i."""

DP54_P = np.array(
    [
        [1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0,
         -12715105075.0 / 11282082432.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0,
         87487479700.0 / 32700410799.0],
        [0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0,
         -10690763975.0 / 1880347072.0],
        [0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0,
         701980252875.0 / 199316789632.0],
        [0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0,
         -1453857185.0 / 822651844.0],
        [0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0],
    ],
    dtype=np.float64,
)
"""Dense-output coefficients [-], shape (7, 4), of the free 4th-order continuous extension.

The interpolant on a step from (t, y) with stages k_i is
``y(t + theta*h) = y + h * sum_i b_i(theta) k_i`` with
``b_i(theta) = sum_m P[i, m] * theta**(m + 1)``, so that ``b_i(0) = 0`` and ``b_i(1) = b_i``.
It is the power-basis form of Hairer's DOPRI5 ``CONTD5`` interpolant (Shampine's dense output
with the coefficients d_i of Hairer, Nørsett & Wanner 1993, Sect. II.6): it interpolates
y_n, y_{n+1}, f_n and f_{n+1} and satisfies the order conditions up to order 4 for every theta.
"""


# --- Bogacki-Shampine 3(2) -----------------------------------------------------------------
# Bogacki & Shampine, "A 3(2) pair of Runge-Kutta formulas", Appl. Math. Lett. 2 (1989)
# 321-325: 3 stages of order 3 plus the FSAL stage f(t + h, y_1) that the embedded 2nd-order
# solution uses, so a step costs 3 rhs calls (MATLAB's ode23, scipy's RK23). Its stability
# polynomial is 1 + z + z²/2 + z³/6: |R| <= 1 up to h·|λ| = 2.18 at 96° from the positive real
# axis (a contact mode with damping ratio 0.11), 0.73 a call against Dormand-Prince's 2.72 over
# 6 calls, 0.45 (docs/model.md §6).

BS32_N_STAGES = 4
"""Number of stages (the 4th is f(t + h, y_new), reused as the next step's 1st: FSAL)."""

BS32_ORDER = 3
"""Order of the propagated solution (local extrapolation)."""

BS32_ERROR_ORDER = 2
"""Order of the embedded solution whose difference is the error estimate."""

BS32_C = np.array([0.0, 0.5, 0.75, 1.0], dtype=np.float64)
"""Stage nodes c_i [-] (fractions of the step)."""

BS32_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.75, 0.0, 0.0],
        [2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0],
    ],
    dtype=np.float64,
)
"""Runge-Kutta matrix a_ij [-], shape (4, 4), strictly lower triangular."""

BS32_B = np.array([2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0], dtype=np.float64)
"""Weights b_i [-] of the 3rd-order solution (equal to the last row of A: FSAL)."""

BS32_B2 = np.array([7.0 / 24.0, 1.0 / 4.0, 1.0 / 3.0, 1.0 / 8.0], dtype=np.float64)
"""Weights b*_i [-] of the embedded 2nd-order solution."""

BS32_E = np.array([-5.0 / 72.0, 1.0 / 12.0, 1.0 / 9.0, -1.0 / 8.0], dtype=np.float64)
"""Error weights e_i = b_i - b*_i [-]; the local error estimate is h * sum_i e_i k_i."""

BS32_P = np.array(
    [
        [1.0, -4.0 / 3.0, 5.0 / 9.0],
        [0.0, 1.0, -2.0 / 3.0],
        [0.0, 4.0 / 3.0, -8.0 / 9.0],
        [0.0, -1.0, 1.0],
    ],
    dtype=np.float64,
)
"""Dense-output coefficients [-], shape (4, 3): the cubic Hermite interpolant of y_n, y_{n+1},
f_n = k_1 and f_{n+1} = k_4, in the form of :data:`DP54_P`
(``b_i(theta) = sum_m P[i, m] * theta**(m + 1)``): ``b_i(θ) = (3θ² - 2θ³)·b_i`` plus
``θ - 2θ² + θ³`` for k_1 and ``θ³ - θ²`` for k_4. Of order 3 for every theta, as the method."""


# --- RK3X: a 4-stage pair of order 3 with an extended real stability interval ---------------
# Built here for the bearing model's spectrum (docs/model.md §6, "rk3x"): every explicit method
# of order 3 has R(z) = 1 + z + z²/2 + z³/6 + ..., and with four stages one coefficient is
# free, c₄ = b^T A³ 1. Bogacki-Shampine (three stages) reaches 2.51 on the negative real axis
# and 2.09-2.40 on the rays of the contact modes (94.5-102.7°); c₄ = 1/42 reaches 4.40 and
# 2.65-2.96 (the classical RK4's 1/24: 2.79 and 2.93-2.96). Per rhs call that is 1.10 on the
# real axis against 0.84, and 0.66-0.74 on the rays against 0.70-0.80: the pair for runs whose
# step a stiff real eigenvalue (the traction's, μ_max/u_sat·ΣQ·(1/m + r²/J)) bounds.
# Nodes and weights are the 3/8 rule's (c = 0, 1/3, 2/3, 1; b = 1/8, 3/8, 3/8, 1/8, exact for
# cubics), a32 = 1, and a42, a43 solve Σ b·a·c = 1/6 and Σ b·c·a·c = 1/8 (an order-4
# condition, met) with b₄·a43·a32·a21 = 1/42: a43 = 24/42 = 4/7, a42 = 1 - 2·a43 = -1/7. Of the
# eight order-4 conditions it misses Σ b·a·c² = 1/12 (it has 1/24 + (1 + 2·a43)/72) and
# Σ b·a·a·c = 1/24 (1/42). The 5th stage is f(t + h, y_new) (FSAL). The embedded solution
# (order 2) copies BS32's: the weight 1/8 on the FSAL stage and the same residuals on the two
# order-3 conditions, Σ b*·c² - 1/3 = 1/24 and Σ b*·a·c - 1/6 = 1/48, which fix the other four
# weights. (The trapezoidal rule on f_n and f_{n+1}, residual 1/6, estimated the error four
# times larger and cost 4-29% more steps where the error bounds them.) The dense output is the
# cubic Hermite interpolant of y_n, y_{n+1}, f_n, f_{n+1} (order 3), as for BS32.

RK3X_N_STAGES = 5
"""Number of stages (the 5th is f(t + h, y_new), reused as the next step's 1st: FSAL)."""

RK3X_ORDER = 3
"""Order of the propagated solution (local extrapolation)."""

RK3X_ERROR_ORDER = 2
"""Order of the embedded solution whose difference is the error estimate."""

RK3X_C = np.array([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0], dtype=np.float64)
"""Stage nodes c_i [-] (fractions of the step)."""

RK3X_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0],
        [-1.0 / 3.0, 1.0, 0.0, 0.0, 0.0],
        [4.0 / 7.0, -1.0 / 7.0, 4.0 / 7.0, 0.0, 0.0],
        [1.0 / 8.0, 3.0 / 8.0, 3.0 / 8.0, 1.0 / 8.0, 0.0],
    ],
    dtype=np.float64,
)
"""Runge-Kutta matrix a_ij [-], shape (5, 5), strictly lower triangular."""

RK3X_B = np.array([1.0 / 8.0, 3.0 / 8.0, 3.0 / 8.0, 1.0 / 8.0, 0.0], dtype=np.float64)
"""Weights b_i [-] of the 3rd-order solution (equal to the last row of A: FSAL)."""

RK3X_B2 = np.array([7.0 / 32.0, 9.0 / 32.0, 9.0 / 32.0, 3.0 / 32.0, 1.0 / 8.0],
                   dtype=np.float64)
"""Weights b*_i [-] of the embedded 2nd-order solution."""

RK3X_E = np.array([-3.0 / 32.0, 3.0 / 32.0, 3.0 / 32.0, 1.0 / 32.0, -1.0 / 8.0],
                  dtype=np.float64)
"""Error weights e_i = b_i - b*_i [-]; the local error estimate is h * sum_i e_i k_i."""

RK3X_P = np.array(
    [
        [1.0, -13.0 / 8.0, 3.0 / 4.0],
        [0.0, 9.0 / 8.0, -3.0 / 4.0],
        [0.0, 9.0 / 8.0, -3.0 / 4.0],
        [0.0, 3.0 / 8.0, -1.0 / 4.0],
        [0.0, -1.0, 1.0],
    ],
    dtype=np.float64,
)
"""Dense-output coefficients [-], shape (5, 3), the form of :data:`BS32_P`: the cubic Hermite
interpolant, ``b_i(θ) = (3θ² - 2θ³)·b_i`` plus ``θ - 2θ² + θ³`` for k_1 and ``θ³ - θ²`` for
k_5."""

# --- RK3X5: a 6-stage pair of order 3 with a long real stability interval ------------------
# For the heavy presets (docs/model.md §6, "rk3x5"), whose step a large real eigenvalue (the
# traction creep of one ball's rotation, -0.6e6 to -1.7e6 1/s) bounds. With five stages and an
# FSAL sixth, R(z) = 1 + z + z²/2 + z³/6 + c₄·z⁴ + c₅·z⁵ with c₄ = b^T A³ 1 and c₅ = b^T A⁴ 1
# free. Chosen on the Jacobians' eigenvalues at three paderborn_like and three xjtu_sy_like
# record states (the largest stable step per rhs call against rk3x's, with the eigenvalues
# also turned by ±2° off their rays, and the interior extrema of R on the negative real axis
# kept below 0.9 in magnitude): c₄ = 3/100, c₅ = 1/512. Its real-axis limit is 7.862 (1.572
# a call against rk3x's 4.396/4 = 1.099): R(-x) falls to -0.05 at x = 3.26, rises to 0.75
# at 6.39 and ends where it reaches -1. Per call 1.43 times rk3x's step on both presets, 0.90
# on ims_like (bound by the contact modes of its 16 balls there) and 1.03-1.43 on
# cwru_like_12k.
# Nodes and weights are Boole's rule's (c = 0, 1/4, 1/2, 3/4, 1; b = 7, 32, 12, 32, 7 over 90,
# exact for quintics, so Σ b·c³ = 1/4 and Σ b·c⁴ = 1/5). With a21 = c2 and the row sums fixed,
# six entries of A are left: a32 = 1/4 (chosen for small entries, max |a_ij| = 0.875, among
# the rational a32 that keep the order-5 residuals at 0.015 or below), and a42, a43, a52, a53,
# a54 solve the five conditions Σ b·a·c = 1/6 (order 3), Σ b·c·a·c = 1/8 and Σ b·a·c² = 1/12
# (order 4, met), b^T A² c = c₄ and b₅·a54·a43·a32·c2 = c₅. The only order-4 condition it
# misses is Σ b·a·a·c = 1/24 (it has c₄ = 3/100, the price of the longer interval). The 6th
# stage is f(t + h, y_new) (FSAL). The embedded solution (order 2) copies rk3x's: the weight
# 1/8 on the FSAL stage and BS32's residuals on the two order-3 conditions, Σ b*·c² - 1/3 =
# 1/24 and Σ b*·a·c - 1/6 = 1/48; of the one-parameter family left, b*₅ = b₅ (error weight 0
# on stage 5). The dense output is the cubic Hermite interpolant, as for BS32 and RK3X.

RK3X5_N_STAGES = 6
"""Number of stages (the 6th is f(t + h, y_new), reused as the next step's 1st: FSAL)."""

RK3X5_ORDER = 3
"""Order of the propagated solution (local extrapolation)."""

RK3X5_ERROR_ORDER = 2
"""Order of the embedded solution whose difference is the error estimate."""

RK3X5_C = np.array([0.0, 1.0 / 4.0, 1.0 / 2.0, 3.0 / 4.0, 1.0, 1.0], dtype=np.float64)
"""Stage nodes c_i [-] (fractions of the step): Boole's rule's, then the FSAL stage."""

RK3X5_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 4.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 4.0, 1.0 / 4.0, 0.0, 0.0, 0.0, 0.0],
        [-195.0 / 1408.0, 63.0 / 704.0, 1125.0 / 1408.0, 0.0, 0.0, 0.0],
        [5403.0 / 7700.0, 369.0 / 550.0, -963.0 / 1100.0, 88.0 / 175.0, 0.0, 0.0],
        [7.0 / 90.0, 32.0 / 90.0, 12.0 / 90.0, 32.0 / 90.0, 7.0 / 90.0, 0.0],
    ],
    dtype=np.float64,
)
"""Runge-Kutta matrix a_ij [-], shape (6, 6), strictly lower triangular (each float the
correctly rounded fraction)."""

RK3X5_B = np.array([7.0 / 90.0, 32.0 / 90.0, 12.0 / 90.0, 32.0 / 90.0, 7.0 / 90.0, 0.0],
                   dtype=np.float64)
"""Weights b_i [-] of the 3rd-order solution (Boole's rule; the last row of A: FSAL)."""

RK3X5_B2 = np.array([37.0 / 360.0, 22.0 / 45.0, -1.0 / 12.0, 13.0 / 45.0, 7.0 / 90.0,
                     1.0 / 8.0], dtype=np.float64)
"""Weights b*_i [-] of the embedded 2nd-order solution."""

RK3X5_E = np.array([-1.0 / 40.0, -2.0 / 15.0, 13.0 / 60.0, 1.0 / 15.0, 0.0, -1.0 / 8.0],
                   dtype=np.float64)
"""Error weights e_i = b_i - b*_i [-]; the local error estimate is h * sum_i e_i k_i."""

RK3X5_P = np.array(
    [
        [1.0, -53.0 / 30.0, 38.0 / 45.0],
        [0.0, 16.0 / 15.0, -32.0 / 45.0],
        [0.0, 2.0 / 5.0, -4.0 / 15.0],
        [0.0, 16.0 / 15.0, -32.0 / 45.0],
        [0.0, 7.0 / 30.0, -7.0 / 45.0],
        [0.0, -1.0, 1.0],
    ],
    dtype=np.float64,
)
"""Dense-output coefficients [-], shape (6, 3), the form of :data:`BS32_P`: the cubic Hermite
interpolant, ``b_i(θ) = (3θ² - 2θ³)·b_i`` plus ``θ - 2θ² + θ³`` for k_1 and ``θ³ - θ²`` for
k_6."""

# --- ROS34PW2 ------------------------------------------------------------------------------
# Rang & Angermann, "New Rosenbrock W-methods of order 3 for partial differential algebraic
# equations of index 1", BIT Numer. Math. 45 (2005) 761-787: 4 stages, order 3 for *any*
# matrix T in W = I/(h·γ) - T (a W-method: T may be an approximate, lagged or partial
# Jacobian), embedded order 2, L-stable (R(∞) = 0 for T = J) and stiffly accurate. Written in
# the standard form of Hairer & Wanner (1996), Sect. IV.7, Eq. (7.4):
#     (I - h·γ·T) k_i = h·f(t + α_i·h, y + Σ_{j<i} α_ij k_j) + h·T·Σ_{j<i} γ_ij k_j,
#     y_1 = y + Σ b_i k_i,   embedded ŷ_1 = y + Σ b̂_i k_i,
# and used in the transformed form of Eq. (7.25), where only W is solved with (below).

ROS34PW2_N_STAGES = 4
"""Number of stages (each one right-hand-side evaluation and one solve with W)."""

ROS34PW2_ORDER = 3
"""Order of the propagated solution, for any T (W-method order)."""

ROS34PW2_ERROR_ORDER = 2
"""Order of the embedded solution whose difference is the error estimate."""

ROS34PW2_GAMMA = 4.3586652150845900e-01
"""The diagonal γ [-]: the root of 6γ³ - 18γ² + 9γ - 1 = 0 in (1/6, 1/2) that makes the method
L-stable (Hairer & Wanner 1996, Table IV.6.3's γ for order 3)."""

ROS34PW2_ALPHA = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ],
    dtype=np.float64,
)
"""Stage-argument coefficients α_ij [-], strictly lower triangular."""

ROS34PW2_GAMMA_IJ = np.array(
    [
        [ROS34PW2_GAMMA, 0.0, 0.0, 0.0],
        [-8.7173304301691801e-01, ROS34PW2_GAMMA, 0.0, 0.0],
        [-9.0338057013044082e-01, 5.4180672388095326e-02, ROS34PW2_GAMMA, 0.0],
        [2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01,
         ROS34PW2_GAMMA],
    ],
    dtype=np.float64,
)
"""The matrix Γ = (γ_ij) [-], lower triangular with γ on the diagonal."""

ROS34PW2_B = np.array(
    [2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, ROS34PW2_GAMMA],
    dtype=np.float64,
)
"""Weights b_i [-] of the 3rd-order solution (the last row of α + Γ: stiffly accurate)."""

ROS34PW2_B_HAT = np.array(
    [3.7810903145819369e-01, -9.6042292212423178e-02, 0.5, 2.1793326075422950e-01],
    dtype=np.float64,
)
"""Weights b̂_i [-] of the embedded 2nd-order solution."""

ROS34PW2_C = ROS34PW2_ALPHA.sum(axis=1)
"""Stage times α_i = Σ_j α_ij [-] (fractions of the step). W-methods need no ∂f/∂t term: it is
the time column of T for the autonomised system, which may be zero."""

_GAMMA_INV = np.linalg.inv(ROS34PW2_GAMMA_IJ)  # lower triangular; tril drops its round-off

ROS34PW2_A_T = np.tril(ROS34PW2_ALPHA @ _GAMMA_INV, -1)
"""Transformed stage-argument coefficients a = α·Γ⁻¹ [-]: stage i is evaluated at
``y + Σ_{j<i} a_ij u_j`` with ``u_i = Σ_{j<=i} γ_ij k_j``."""

ROS34PW2_C_T = np.tril(np.diag(np.diag(_GAMMA_INV)) - _GAMMA_INV, -1)
"""Transformed coupling coefficients c = diag(1/γ) - Γ⁻¹ [-], strictly lower triangular:
``(I/(h·γ) - T) u_i = f(t + α_i·h, y + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij / h) u_j``."""

ROS34PW2_M = ROS34PW2_B @ _GAMMA_INV
"""Transformed weights m = b·Γ⁻¹ [-]: ``y_1 = y + Σ m_i u_i``."""

ROS34PW2_M_ERROR = (ROS34PW2_B - ROS34PW2_B_HAT) @ _GAMMA_INV
"""Transformed error weights (b - b̂)·Γ⁻¹ [-]: the local error estimate is Σ e_i u_i."""

del _GAMMA_INV

for _arr in (DP54_A, DP54_B, DP54_B4, DP54_C, DP54_E, DP54_P, BS32_A, BS32_B, BS32_B2, BS32_C,
             BS32_E, BS32_P, RK3X_A, RK3X_B, RK3X_B2, RK3X_C, RK3X_E, RK3X_P, RK3X5_A, RK3X5_B,
             RK3X5_B2, RK3X5_C, RK3X5_E, RK3X5_P, ROS34PW2_ALPHA,
             ROS34PW2_GAMMA_IJ, ROS34PW2_B, ROS34PW2_B_HAT, ROS34PW2_C, ROS34PW2_A_T,
             ROS34PW2_C_T, ROS34PW2_M, ROS34PW2_M_ERROR):
    _arr.setflags(write=False)
del _arr
