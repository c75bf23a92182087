"""Step-size control of the adaptive integrator: a PI controller and its named constants.

After an accepted step with error norm err_n (<= 1) the next step is::

    h_{n+1} = h_n * clip(SAFETY * err_n**(-PI_BETA1) * err_{n-1}**(PI_BETA2),
                         MIN_FACTOR, MAX_FACTOR)

a PI controller (Gustafsson 1991; Hairer & Wanner 1996, Sect. IV.2) with the gains of Hairer's
DOPRI5 (beta = 0.04, alpha = 1/5 - 0.75*beta = 0.17). The integral part damps the step-size
oscillation that a pure I controller shows when the step is limited by stability rather than
accuracy -- the regime of stiff-ish contact dynamics -- at the price of slightly slower growth.
After a rejected step h is multiplied by ``max(MIN_FACTOR, SAFETY * err**(-ERROR_EXPONENT))``
(the classical I controller, no integral part), and the first accepted step after a rejection
may not grow.
"""

from __future__ import annotations

import numpy as np

from simcore.integrator.tableau import (
    BS32_ERROR_ORDER,
    DP54_ERROR_ORDER,
    RK3X5_ERROR_ORDER,
    RK3X_ERROR_ORDER,
    ROS34PW2_ERROR_ORDER,
)

SAFETY = 0.9
"""Safety factor on the optimal step-size factor [-] (scipy, Hairer)."""

MIN_FACTOR = 0.2
"""Smallest factor by which one step may shrink the step size [-] (scipy, Hairer)."""

MAX_FACTOR = 10.0
"""Largest factor by which one step may grow the step size [-] (scipy, Hairer)."""

ERROR_EXPONENT = 1.0 / (DP54_ERROR_ORDER + 1)
"""1/5: the error estimate is O(h^5) (local error of the 4th-order embedded solution) [-]."""

PI_BETA2 = 0.04
"""PI controller: exponent on the previous accepted error norm [-] (Hairer's DOPRI5 beta)."""

PI_BETA1 = ERROR_EXPONENT - 0.75 * PI_BETA2
"""PI controller: exponent on the current error norm, 1/5 - 0.75*beta2 = 0.17 [-]."""

PI_ERR_PREV_FLOOR = 1e-4
"""Floor on the stored previous error norm, also its initial value [-] (Hairer's DOPRI5)."""

LAST_STEP_STRETCH = 1.01
"""A step is stretched to end exactly on t_end if that needs at most 1 % more [-] (DOPRI5).

This also applies on top of ``h_max``, which is therefore exceeded by at most 1 % on the very
last step; it avoids a last step of round-off size."""

MAX_NONFINITE_REJECTS = 10
"""Consecutive trial steps with a non-finite stage that are retried with h*MIN_FACTOR [-].

A too-large trial step of a contact model may overflow; it is treated as a rejected step.
After this many consecutive failures (a step-size reduction of 0.2**10 ~ 1e-7) the run stops
with ``Status.NONFINITE``."""

EPS = float(np.finfo(np.float64).eps)
"""Machine epsilon of float64; the step may not fall below 10·EPS·|t| [-]."""

FIXED_STEP_STRETCH = 1.0 + 1e-9
"""Fixed-step mode: the last step absorbs the round-off in t [-]."""


# --- Bogacki-Shampine 3(2) ("rk23"): a PI controller for a stability-bound step ------------

RK23_ERROR_EXPONENT = 1.0 / (BS32_ERROR_ORDER + 1)
"""1/3: the error estimate is O(h^3) (local error of the 2nd-order embedded solution) [-]."""

RK23_PI_BETA2 = 0.08
"""PI controller of rk23: exponent on the previous accepted error norm [-]: twice DOPRI5's,
the upper end Hairer's DOPRI5 documents for "more stable" step control. The bearing's step is
stability-bound (a ball's contact mode on the edge of the stability region), where the
controller's damping decides how many steps are rejected."""

RK23_PI_BETA1 = 0.2
"""PI controller of rk23: exponent on the current error norm [-] (0.6/k with k = 3, below
the 1/k - 0.75·beta2 = 0.273 of the DOPRI5 construction). Chosen from the bench cases (0.1 s,
rtol 1e-4, one core; RTF of niu2017 conditions 1-4 and the 6205): (0.273, 0.08) 0.240, 0.212,
0.235, 0.218, 0.200, with 926-3593 rejected steps; (0.2, 0.08) 0.224, 0.219, 0.232, 0.231,
0.236, with 0-2071; (0.15, 0.08) 0.219, 0.202, 0.244, 0.193, 0.277; (0.233, 0.133)
(Gustafsson's 0.7/k, 0.4/k) 0.174, 0.162, 0.159, 0.189, 0.258. (0.2, 0.08) has the best
worst case."""

# --- RK3X: a PI controller for its stability-bound steps -----------------------------------

RK3X_ERROR_EXPONENT = 1.0 / (RK3X_ERROR_ORDER + 1)
"""1/3: the error estimate is O(h^3) (local error of the 2nd-order embedded solution) [-]."""

RK3X_PI_BETA2 = 0.06
"""PI controller of rk3x: exponent on the previous accepted error norm [-]."""

RK3X_PI_BETA1 = 0.13
"""PI controller of rk3x: exponent on the current error norm [-]. Where the step is bound by
the edge of the stability region the controller's gains decide how many steps are rejected;
at a steady step the error norm settles at SAFETY^(1/(beta1 - beta2)), so a small difference
also sets a cautious target where the error binds. Chosen by rhs calls (deterministic) over
0.05 s of the seven bench cases and five cwru_like_12k records (rtol 1e-4): totals (0.12,
0.06) 2.257e5, (0.13, 0.05) 2.266e5, (0.13, 0.06) 2.241e5, (0.13, 0.07) 2.262e5, (0.14,
0.06) 2.267e5, (0.15, 0.06) 2.315e5, (0.15, 0.07) 2.268e5, (0.17, 0.07) 2.379e5, against
rk23's 2.592e5. rk23's (0.2, 0.08) rejected 18-946 steps a case on six of the seven bench
cases."""

# --- RK3X5: the same construction for the 5-call pair of the heavy presets ----------------

RK3X5_ERROR_EXPONENT = 1.0 / (RK3X5_ERROR_ORDER + 1)
"""1/3: the error estimate is O(h^3) (local error of the 2nd-order embedded solution) [-]."""

RK3X5_PI_BETA2 = 0.06
"""PI controller of rk3x5: exponent on the previous accepted error norm [-] (rk3x's)."""

RK3X5_PI_BETA1 = 0.13
"""PI controller of rk3x5: exponent on the current error norm [-] (rk3x's)."""

# --- The Rosenbrock-W method (ROS34PW2): the same PI controller on its error order ----------

ROSW_ERROR_EXPONENT = 1.0 / (ROS34PW2_ERROR_ORDER + 1)
"""1/3: ROS34PW2's error estimate is O(h^3) (local error of the 2nd-order embedded solution)
[-]."""

ROSW_PI_BETA1 = ROSW_ERROR_EXPONENT - 0.75 * PI_BETA2
"""PI controller of the Rosenbrock-W method: exponent on the current error norm,
1/3 - 0.75·beta2 = 0.303 [-] (the same construction as PI_BETA1)."""

JACOBIAN_MAX_AGE = 32
"""Accepted steps after which the Rosenbrock-W method recomputes its Jacobian blocks [-]; also
recomputed after every rejected step taken with an older one. A W-method keeps its order with
any T, so a lagged Jacobian costs stability margin only where the stiff blocks change within
that many steps (a ball entering or leaving the load zone takes hundreds). Measured on the
bench's cwru case at rtol 1e-3 (0.05 s): 3,249 steps at 5.5 rhs calls a step with 32, 2,996 at
7.6 with 8 (RTF 0.233 against 0.152); on niu2017 condition 4, RTF 0.080 against 0.066."""

ERROR_FILTER = True
"""The Rosenbrock-W method filters its error estimate through (I - h·γ·T)⁻¹ before the norm
(see :mod:`simcore.integrator.rosenbrock`)."""
