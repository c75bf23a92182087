"""Explicit adaptive Dormand-Prince 5(4) integrator, jitted with numba.

Solves ``y' = f(t, y)`` for a few hundred float64 states with the Dormand & Prince (1980)
embedded Runge-Kutta pair RK5(4)7M: a 7-stage, FSAL ("first same as last") method that
advances with the 5th-order solution (local extrapolation) and controls the step with the
difference to the embedded 4th-order solution. Samples are produced on a uniform output grid
with the free 4th-order continuous extension of the pair (Hairer, Nørsett & Wanner, *Solving
Ordinary Differential Equations I*, 2nd ed. 1993, Sect. II.6, and the dense output of
Hairer's ``DOPRI5`` code).

Kernel interface
----------------
The model supplies numba-jitted functions that are passed to the jitted kernel as
first-class arguments (numba compiles one specialisation of the kernel per combination):

``rhs(t, y, params, work, dydt) -> None``
    Writes ``f(t, y)`` into ``dydt`` in place. ``params`` and ``work`` are 1-D float64 arrays
    owned by the model (parameters and scratch space); the integrator only passes them on.
``observe(t, y, params, work, out_row) -> None``
    Writes derived quantities of the (interpolated) state at an output time into one row of
    the output array.
``post_step(t, y, params, work) -> None``
    Called after every accepted step; may modify ``y`` in place (e.g. renormalise
    quaternions) and record per-step information in ``work`` (e.g. an event log). It must
    be a projection that changes ``y`` only by O(local error): the FSAL stage ``f(t, y)``
    computed *before* the projection is reused as the first stage of the next step, and the
    samples inside the step are taken from the unprojected interpolant, both of which are
    consistent only to that order.

The loop of :func:`_integrate_kernel` does not allocate: all work arrays are allocated once
when it starts.

Caching
-------
The small array helpers use ``cache=True`` when numba can cache (and silently fall back to
no caching when it cannot, e.g. on a read-only install). The kernel and the initial-step
selection take jitted functions as arguments and are *not* cached on purpose: numba (0.68)
never gets a cache hit for a function whose signature contains a dispatcher type, and
writes one more ``.nbc`` file into ``__pycache__`` on every new process. Everything also runs
as plain Python with ``NUMBA_DISABLE_JIT=1`` (slowly).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import numpy as np
from numba import config as _numba_config
from numba import njit
from numba.extending import is_jitted

from simcore.errors import InputError

__all__ = [
    "DEFAULT_MAX_STEPS",
    "DP54_A",
    "DP54_B",
    "DP54_B4",
    "DP54_C",
    "DP54_E",
    "DP54_ERROR_ORDER",
    "DP54_N_STAGES",
    "DP54_ORDER",
    "DP54_P",
    "ERROR_EXPONENT",
    "LAST_STEP_STRETCH",
    "MAX_FACTOR",
    "MAX_NONFINITE_REJECTS",
    "MIN_FACTOR",
    "PI_BETA1",
    "PI_BETA2",
    "PI_ERR_PREV_FLOOR",
    "SAFETY",
    "STATUS_MAX_STEPS",
    "STATUS_MESSAGES",
    "STATUS_NAMES",
    "STATUS_NONFINITE",
    "STATUS_STEP_UNDERFLOW",
    "STATUS_SUCCESS",
    "IntegrationResult",
    "integrate",
    "noop_post_step",
    "observe_state",
    "status_message",
]


def _jit_cached(func):
    """``njit(cache=True)``, or plain ``njit`` when numba has no writable cache location."""
    try:
        return njit(cache=True, nogil=True)(func)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return njit(cache=False, nogil=True)(func)


# ---------------------------------------------------------------------------------------------
# Butcher tableau of Dormand & Prince (1980), RK5(4)7M.
# ---------------------------------------------------------------------------------------------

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

for _arr in (DP54_A, DP54_B, DP54_B4, DP54_C, DP54_E, DP54_P):
    _arr.setflags(write=False)
del _arr

# ---------------------------------------------------------------------------------------------
# Step-size controller.
#
# After an accepted step with error norm err_n (<= 1) the next step is
#     h_{n+1} = h_n * clip(SAFETY * err_n**(-PI_BETA1) * err_{n-1}**(PI_BETA2),
#                          MIN_FACTOR, MAX_FACTOR),
# a PI controller (Gustafsson 1991; Hairer & Wanner 1996, Sect. IV.2) with the gains of
# Hairer's DOPRI5 (beta = 0.04, alpha = 1/5 - 0.75*beta = 0.17). The integral part damps the
# step-size oscillation that a pure I controller shows when the step is limited by stability
# rather than accuracy -- the regime of stiff-ish contact dynamics -- at the price of slightly
# slower growth. After a rejected step h is multiplied by
#     max(MIN_FACTOR, SAFETY * err**(-ERROR_EXPONENT))
# (the classical I controller, no integral part), and the first accepted step after a
# rejection may not grow.
# ---------------------------------------------------------------------------------------------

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
with ``STATUS_NONFINITE``."""

DEFAULT_MAX_STEPS = 10_000_000
"""Default bound on the number of attempted (accepted + rejected) steps [-]."""

_EPS = float(np.finfo(np.float64).eps)
_FIXED_STEP_STRETCH = 1.0 + 1e-9  # fixed-step mode: absorb round-off in t on the last step

# ---------------------------------------------------------------------------------------------
# Status codes.
# ---------------------------------------------------------------------------------------------

STATUS_SUCCESS = 0
"""Reached t_end."""

STATUS_STEP_UNDERFLOW = 1
"""The step size would have gone below h_min (or below round-off of t)."""

STATUS_NONFINITE = 2
"""The rhs returned a non-finite value, or the state (or post_step) became non-finite."""

STATUS_MAX_STEPS = 3
"""The number of attempted steps reached max_steps."""

STATUS_NAMES = ("SUCCESS", "STEP_UNDERFLOW", "NONFINITE", "MAX_STEPS")
"""Name of each status code (indexed by the code)."""

STATUS_MESSAGES = {
    STATUS_SUCCESS: "integration reached t_end",
    STATUS_STEP_UNDERFLOW: "step size fell below h_min (or below the round-off of t); "
    "the problem may be singular or far too stiff for an explicit method",
    STATUS_NONFINITE: "the right-hand side or the state became non-finite (NaN or inf)",
    STATUS_MAX_STEPS: "the number of attempted steps reached max_steps",
}
"""Human-readable message for each status code."""


def status_message(code: int) -> str:
    """Return ``"NAME: message"`` for an integrator status code.

    Parameters
    ----------
    code : int
        One of the ``STATUS_*`` constants.

    Returns
    -------
    str
        The status name and a one-line explanation.

    Raises
    ------
    ValueError
        If ``code`` is not a known status code.
    """
    try:
        c = operator.index(code)
    except TypeError:
        raise InputError(f"code: must be an integer status code (got {code!r})") from None
    if c not in STATUS_MESSAGES:
        raise InputError(f"code: unknown integrator status code {c}; legal: 0..3")
    return f"{STATUS_NAMES[c]}: {STATUS_MESSAGES[c]}"


# ---------------------------------------------------------------------------------------------
# Helpers supplied to users and tests.
# ---------------------------------------------------------------------------------------------


@_jit_cached
def observe_state(t, y, params, work, out_row):
    """Observer that copies the state into the output row (``n_observe = y.size``).

    Parameters
    ----------
    t : float
        Sample time [s].
    y : ndarray of float64, shape (n,)
        Interpolated state [model units].
    params, work : ndarray of float64
        Model parameters and scratch space (unused).
    out_row : ndarray of float64, shape (n,)
        Receives a copy of ``y``.
    """
    for i in range(y.shape[0]):
        out_row[i] = y[i]


@_jit_cached
def noop_post_step(t, y, params, work):
    """Post-step hook that does nothing.

    Parameters
    ----------
    t : float
        Time at the end of the accepted step [s].
    y : ndarray of float64, shape (n,)
        State at ``t`` (left unchanged).
    params : ndarray of float64
        Model parameters (unused).
    """


# ---------------------------------------------------------------------------------------------
# Jitted array helpers (no function arguments: cacheable).
# ---------------------------------------------------------------------------------------------


@_jit_cached
def _all_finite(x):
    """True if every element of the 1-D array ``x`` is finite."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


@_jit_cached
def _rms_norm_scaled(x, y_a, y_b, rtol, atol):
    """RMS of x_i / (atol_i + rtol * max(|y_a_i|, |y_b_i|)) [-]."""
    n = x.shape[0]
    acc = 0.0
    for i in range(n):
        sc = atol[i] + rtol * max(abs(y_a[i]), abs(y_b[i]))
        r = x[i] / sc
        acc += r * r
    return math.sqrt(acc / n)


@_jit_cached
def _dense_weights(theta, q):
    """Fill ``q[i] = b_i(theta) = sum_m P[i, m] theta**(m+1)`` (Horner)."""
    for i in range(DP54_N_STAGES):
        q[i] = theta * (
            DP54_P[i, 0] + theta * (DP54_P[i, 1] + theta * (DP54_P[i, 2] + theta * DP54_P[i, 3]))
        )


@_jit_cached
def _dense_eval(theta, h, y, K, q, y_out):
    """Dense output: ``y_out = y + h * sum_i b_i(theta) K[i]``."""
    _dense_weights(theta, q)
    n = y.shape[0]
    for i in range(n):
        y_out[i] = y[i]
    for s in range(DP54_N_STAGES):
        w = h * q[s]
        if w != 0.0:
            for i in range(n):
                y_out[i] += w * K[s, i]


@_jit_cached
def _stage_state(s, h, y, K, y_out):
    """``y_out = y + h * sum_{j<s} A[s, j] K[j]`` (the argument of stage s)."""
    n = y.shape[0]
    for i in range(n):
        y_out[i] = y[i]
    for j in range(s):
        w = h * DP54_A[s, j]
        if w != 0.0:
            for i in range(n):
                y_out[i] += w * K[j, i]


@_jit_cached
def _step_error(h, K, err):
    """``err = h * sum_i E[i] K[i]`` (local error estimate, state units)."""
    n = err.shape[0]
    for i in range(n):
        err[i] = 0.0
    for s in range(DP54_N_STAGES):
        w = h * DP54_E[s]
        if w != 0.0:
            for i in range(n):
                err[i] += w * K[s, i]


# ---------------------------------------------------------------------------------------------
# Jitted kernel (takes jitted functions: deliberately not cached, see module docstring).
# ---------------------------------------------------------------------------------------------


@njit(cache=False, nogil=True)
def _select_initial_step(rhs, t0, y0, f0, t_end, rtol, atol, params, work, y1, f1):
    """Initial step size of Hairer, Nørsett & Wanner (1993), Sect. II.4 (as scipy).

    Costs one rhs evaluation (written into ``f1``; ``y1`` is scratch). Returns the step [s];
    the caller clips it to [h_min, h_max].
    """
    n = y0.shape[0]
    interval = t_end - t0
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol[i] + rtol * abs(y0[i])
        d0 += (y0[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    if d0 < 1e-5 or d1 < 1e-5:
        h_a = 1e-6
    else:
        h_a = 0.01 * d0 / d1
    h_a = min(h_a, interval)
    for i in range(n):
        y1[i] = y0[i] + h_a * f0[i]
    rhs(t0 + h_a, y1, params, work, f1)
    d2 = 0.0
    for i in range(n):
        sc = atol[i] + rtol * abs(y0[i])
        d2 += ((f1[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h_a
    if not math.isfinite(d2):
        return h_a  # the trial evaluation failed: start small, the step loop will cope
    if d1 <= 1e-15 and d2 <= 1e-15:
        h_b = max(1e-6, h_a * 1e-3)
    else:
        h_b = (0.01 / max(d1, d2)) ** ERROR_EXPONENT
    return min(100.0 * h_a, h_b, interval)


@njit(cache=False, nogil=True)
def _integrate_kernel(rhs, observe, post_step, t0, y0, t_end, rtol, atol, h0, h_min, h_max,
                      max_steps, fixed_step, params, work, t_out0, fs_out, out):
    """Integrate ``y' = rhs(t, y)`` from t0 to t_end with Dormand-Prince 5(4).

    No input validation (see :func:`integrate`). Allocates its work arrays once, then runs an
    allocation-free loop.

    Parameters
    ----------
    rhs : jitted function
        ``rhs(t, y, params, work, dydt) -> None``.
    observe : jitted function
        ``observe(t, y, params, work, out_row) -> None``.
    post_step : jitted function
        ``post_step(t, y, params, work) -> None``; a projection changing y by O(local
        error), which may also log into ``work``.
    t0 : float
        Initial time [s].
    y0 : ndarray of float64, shape (n,)
        Initial state [model units]; not modified.
    t_end : float
        Final time [s], > t0.
    rtol : float
        Relative tolerance [-], > 0.
    atol : ndarray of float64, shape (n,)
        Absolute tolerance per component [state units], > 0.
    h0 : float
        Initial step [s]; <= 0 selects it automatically (ignored: must be > 0 if fixed_step).
    h_min : float
        Smallest step [s] (>= 0) below which the run stops with STATUS_STEP_UNDERFLOW.
    h_max : float
        Largest step [s] (may be inf); the last step may exceed it by 1 %.
    max_steps : int
        Bound on attempted (accepted + rejected) steps [-].
    fixed_step : bool
        If True take steps of exactly h0 (the last one shortened to end on t_end), with no
        error control; h_min and h_max are ignored.
    params, work : ndarray of float64, shape (*,)
        Passed unchanged to rhs, observe and post_step.
    t_out0 : float
        First output time [s], >= t0.
    fs_out : float
        Output sample rate [Hz]; output times are ``t_k = t_out0 + k / fs_out``.
    out : ndarray of float64, shape (n_out, n_observe)
        Row k receives ``observe(t_k, y(t_k))``; every t_k must lie in [t0, t_end].

    Returns
    -------
    status : int
        A ``STATUS_*`` code.
    t_last : float
        Time of the last accepted step [s] (t_end on success).
    y_last : ndarray of float64, shape (n,)
        State at t_last (always finite).
    h_next : float
        Step size proposed for the next step [s].
    n_steps : int
        Accepted steps.
    n_rejected : int
        Rejected steps (error too large, or a non-finite stage).
    n_rhs : int
        rhs evaluations.
    n_out_written : int
        Rows of ``out`` written, starting at row 0 (all of them on success).
    """
    n = y0.shape[0]
    n_out = out.shape[0]

    # --- the only allocations ---------------------------------------------------------------
    K = np.empty((DP54_N_STAGES, n), dtype=np.float64)
    y = np.empty(n, dtype=np.float64)
    y_new = np.empty(n, dtype=np.float64)
    y_stage = np.empty(n, dtype=np.float64)  # stage argument / error estimate / interpolant
    q = np.empty(DP54_N_STAGES, dtype=np.float64)

    for i in range(n):
        y[i] = y0[i]
    t = t0
    n_steps = 0
    n_rejected = 0
    n_rhs = 0
    k_out = 0

    rhs(t, y, params, work, K[0])
    n_rhs += 1
    if not _all_finite(K[0]):
        return STATUS_NONFINITE, t, y, 0.0, n_steps, n_rejected, n_rhs, k_out

    # Output samples at t0 itself (t_out0 == t0).
    while k_out < n_out:
        tk = t_out0 + k_out / fs_out
        if tk > t:
            break
        observe(tk, y, params, work, out[k_out])
        k_out += 1

    if fixed_step:
        h = h0
    else:
        if h0 > 0.0:
            h = h0
        else:
            h = _select_initial_step(rhs, t, y, K[0], t_end, rtol, atol, params, work,
                                     y_stage, K[1])
            n_rhs += 1
        h = min(max(h, h_min), h_max)

    err_prev = PI_ERR_PREV_FLOOR
    rejected_last = False
    nonfinite_last = False
    n_nonfinite = 0

    while t < t_end:
        if n_steps + n_rejected >= max_steps:
            return STATUS_MAX_STEPS, t, y, h, n_steps, n_rejected, n_rhs, k_out

        # Step-size floor: h_min, and the round-off of t.
        if not fixed_step:
            h_floor = max(h_min, 10.0 * _EPS * abs(t))
            if h < h_floor or h <= 0.0 or t + h == t:
                if nonfinite_last:
                    return STATUS_NONFINITE, t, y, h, n_steps, n_rejected, n_rhs, k_out
                return STATUS_STEP_UNDERFLOW, t, y, h, n_steps, n_rejected, n_rhs, k_out

        # Step to t_end exactly if that is within the stretch allowance.
        stretch = _FIXED_STEP_STRETCH if fixed_step else LAST_STEP_STRETCH
        if t + stretch * h >= t_end:
            h_try = t_end - t
            t_new = t_end
        else:
            h_try = h
            t_new = t + h

        # --- stages 2..6, each checked for finiteness ---------------------------------------
        finite = True
        for s in range(1, DP54_N_STAGES - 1):
            _stage_state(s, h_try, y, K, y_stage)
            rhs(t + DP54_C[s] * h_try, y_stage, params, work, K[s])
            n_rhs += 1
            if not _all_finite(K[s]):
                finite = False
                break
        if finite:
            # 5th-order solution (B == last row of A) and the FSAL stage.
            _stage_state(DP54_N_STAGES - 1, h_try, y, K, y_new)
            if _all_finite(y_new):
                rhs(t_new, y_new, params, work, K[DP54_N_STAGES - 1])
                n_rhs += 1
                finite = _all_finite(K[DP54_N_STAGES - 1])
            else:
                finite = False

        err_norm = 0.0
        if finite and not fixed_step:
            _step_error(h_try, K, y_stage)
            err_norm = _rms_norm_scaled(y_stage, y, y_new, rtol, atol)
            finite = math.isfinite(err_norm)  # finite stages, but the error may overflow

        if not finite:
            if fixed_step:
                return STATUS_NONFINITE, t, y, h, n_steps, n_rejected, n_rhs, k_out
            n_rejected += 1
            n_nonfinite += 1
            nonfinite_last = True
            rejected_last = True
            if n_nonfinite >= MAX_NONFINITE_REJECTS:
                return STATUS_NONFINITE, t, y, h, n_steps, n_rejected, n_rhs, k_out
            h = h_try * MIN_FACTOR
            continue

        if err_norm > 1.0:
            # --- reject ----------------------------------------------------------------------
            n_rejected += 1
            n_nonfinite = 0
            nonfinite_last = False
            rejected_last = True
            h = h_try * max(MIN_FACTOR, SAFETY * err_norm ** (-ERROR_EXPONENT))
            continue

        # --- accept: samples from the (unprojected) interpolant on (t, t_new] ---------------
        while k_out < n_out:
            tk = t_out0 + k_out / fs_out
            if tk > t_new:
                break
            _dense_eval((tk - t) / h_try, h_try, y, K, q, y_stage)
            observe(tk, y_stage, params, work, out[k_out])
            k_out += 1

        post_step(t_new, y_new, params, work)
        if not _all_finite(y_new):
            return STATUS_NONFINITE, t, y, h, n_steps, n_rejected, n_rhs, k_out

        y, y_new = y_new, y
        for i in range(n):
            K[0, i] = K[DP54_N_STAGES - 1, i]  # FSAL
        t = t_new
        n_steps += 1
        n_nonfinite = 0
        nonfinite_last = False

        if not fixed_step:
            # PI controller (see the constants above).
            if err_norm == 0.0:
                factor = MAX_FACTOR
            else:
                factor = SAFETY * err_norm ** (-PI_BETA1) * err_prev ** PI_BETA2
                factor = min(MAX_FACTOR, max(MIN_FACTOR, factor))
            if rejected_last:
                factor = min(factor, 1.0)
            # Grow from the step actually taken unless it was shortened to hit t_end.
            h = max(h_try, h) * factor if t_new == t_end else h_try * factor
            h = min(h, h_max)
            err_prev = max(err_norm, PI_ERR_PREV_FLOOR)
            rejected_last = False

    return STATUS_SUCCESS, t, y, h, n_steps, n_rejected, n_rhs, k_out


# ---------------------------------------------------------------------------------------------
# Public wrapper.
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IntegrationResult:
    """Outcome of :func:`integrate`.

    Attributes
    ----------
    status : int
        A ``STATUS_*`` code (``STATUS_SUCCESS`` = 0 on success).
    message : str
        ``status_message(status)``.
    t : float
        Time of the last accepted step [s] (``t_end`` on success).
    y : ndarray of float64, shape (n,)
        State at ``t`` [model units]; finite even on failure (the last good state).
    out_t : ndarray of float64, shape (n_out,)
        Output times ``t_out0 + k / fs_out_hz`` [s].
    out : ndarray of float64, shape (n_out, n_observe)
        Observed quantities at ``out_t``; rows from ``n_out_valid`` on are NaN (not reached).
    n_steps : int
        Accepted steps.
    n_rejected : int
        Rejected steps.
    n_rhs : int
        Right-hand-side evaluations.
    n_out_valid : int
        Number of leading rows of ``out`` that were written.
    h_next : float
        Step size proposed for a continuation [s].
    """

    status: int
    message: str
    t: float
    y: np.ndarray
    out_t: np.ndarray
    out: np.ndarray
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_out_valid: int
    h_next: float

    @property
    def success(self) -> bool:
        """True if the integration reached ``t_end``."""
        return self.status == STATUS_SUCCESS


def _check_function(name, fn):
    if not callable(fn):
        raise TypeError(f"{name}: must be a numba @njit function (got {type(fn).__name__})")
    if not _numba_config.DISABLE_JIT and not is_jitted(fn):
        raise TypeError(f"{name}: must be a numba @njit function (got a plain Python callable)")


def _check_count(name, value):
    """An integer >= 1, or InputError naming ``name``."""
    try:
        value = operator.index(value)
    except TypeError:
        raise InputError(f"{name}: must be an integer (got {value!r})") from None
    if value < 1:
        raise InputError(f"{name}: must be >= 1 (got {value})")
    return value


def _check_real(name, value, *, allow_inf=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: must be a real number (got {value!r})") from None
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise InputError(f"{name}: must be finite (got {v})")
    return v


def _check_float64_vector(name, arr, *, contiguous_in_place=False, finite=True):
    """Validate a 1-D float64 array. With contiguous_in_place the array itself is returned."""
    if contiguous_in_place:
        if not isinstance(arr, np.ndarray):
            raise InputError(f"{name}: must be a numpy.ndarray (got {type(arr).__name__})")
        a = arr
    else:
        a = np.asarray(arr)
    if a.dtype != np.float64:
        raise InputError(f"{name}: must have dtype float64 (got {a.dtype})")
    if a.ndim != 1:
        raise InputError(f"{name}: must be 1-D (got shape {a.shape})")
    if contiguous_in_place and not a.flags.c_contiguous:
        raise InputError(f"{name}: must be C-contiguous (it is passed to the model in place)")
    if finite and not np.all(np.isfinite(a)):
        raise InputError(f"{name}: must be finite (contains NaN or inf)")
    return a


def _n_grid(t_out0, t_end, fs):
    """Number of grid points t_out0 + k / fs (k >= 0) that are <= t_end."""
    n = math.floor((t_end - t_out0) * fs) + 1
    n = max(n, 1)
    while t_out0 + n / fs <= t_end:
        n += 1
    while n > 1 and t_out0 + (n - 1) / fs > t_end:
        n -= 1
    return n


def integrate(rhs, y0, t_span, *, rtol, atol, fs_out_hz, params=None, work=None,
              observe=None, n_observe=None, t_out0=None, h0=0.0, h_min=0.0, h_max=math.inf,
              max_steps=DEFAULT_MAX_STEPS, post_step=None, fixed_step=False):
    """Integrate ``y' = rhs(t, y)`` with adaptive Dormand-Prince 5(4) and sample a uniform grid.

    Parameters
    ----------
    rhs : numba @njit function
        ``rhs(t, y, params, work, dydt) -> None``, writes dy/dt into ``dydt``.
    y0 : array_like of float64, shape (n,)
        Initial state [model units]; finite. Not modified.
    t_span : tuple of float
        ``(t0, t_end)`` [s], finite, ``t_end > t0``.
    rtol : float
        Relative tolerance [-], finite and > 0.
    atol : float or array_like, shape () or (n,)
        Absolute tolerance per component [state units], finite and > 0; broadcast to y0.
        The error norm is the RMS of ``err_i / (atol_i + rtol * max(|y_i|, |y_new_i|))``.
    fs_out_hz : float
        Output sample rate [Hz], finite and > 0.
    params, work : ndarray of float64, shape (*,), optional
        Model parameters and scratch space, passed in place (must be 1-D, C-contiguous
        float64; ``params`` must be finite). Default: empty arrays.
    observe : numba @njit function, optional
        ``observe(t, y, params, work, out_row) -> None``. Default :func:`observe_state`.
    n_observe : int, optional
        Length of ``out_row`` [-]. Required with ``observe``; default ``n`` otherwise.
    t_out0 : float, optional
        First output time [s], in ``[t0, t_end]``. Default ``t0``.
    h0 : float, optional
        Initial step [s]; ``<= 0`` (default) selects it as in Hairer et al. (1993).
    h_min : float, optional
        Smallest allowed step [s], >= 0 (default 0: only the round-off floor of t applies).
    h_max : float, optional
        Largest step [s], > 0 and >= h_min (default inf). The last step may exceed it by 1 %.
    max_steps : int, optional
        Bound on attempted (accepted + rejected) steps [-], >= 1.
    post_step : numba @njit function, optional
        ``post_step(t, y, params, work) -> None`` after each accepted step; may modify ``y`` in
        place but must be a projection that changes it only by O(local error) (e.g. quaternion
        renormalisation). Default :func:`noop_post_step`.
    fixed_step : bool, optional
        Take steps of exactly ``h0`` (> 0 required) with no error control (for convergence
        studies); ``h_min`` and ``h_max`` are then ignored.

    Returns
    -------
    IntegrationResult
        Status, last good time and state, the sampled output and counters. Failures are
        reported through ``status`` (never an exception, never silent garbage).

    Raises
    ------
    ValueError
        (:class:`simcore.errors.InputError`) for an invalid array or number, naming it.
    TypeError
        If ``rhs``, ``observe`` or ``post_step`` is not a numba @njit function.
    """
    _check_function("rhs", rhs)
    if observe is None:
        observe = observe_state
    else:
        _check_function("observe", observe)
        if n_observe is None:
            raise InputError("n_observe: is required when observe is given")
    if post_step is None:
        post_step = noop_post_step
    else:
        _check_function("post_step", post_step)

    y0 = np.array(_check_float64_vector("y0", y0), dtype=np.float64, order="C", copy=True)
    n = y0.shape[0]
    if n == 0:
        raise InputError("y0: must have at least one element (got shape (0,))")

    try:
        t0_raw, t_end_raw = t_span
    except (TypeError, ValueError):
        raise InputError(f"t_span: must be a pair (t0, t_end) (got {t_span!r})") from None
    t0 = _check_real("t_span[0] (t0)", t0_raw)
    t_end = _check_real("t_span[1] (t_end)", t_end_raw)
    if not t_end > t0:
        raise InputError(f"t_span: t_end must be > t0 (got t0={t0}, t_end={t_end})")

    rtol = _check_real("rtol", rtol)
    if not rtol > 0.0:
        raise InputError(f"rtol: must be > 0 (got {rtol})")

    try:
        atol_arr = np.asarray(atol, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"atol: must be a real number or array (got {atol!r})") from None
    try:
        # Always a fresh, writable, C-contiguous copy: one numba type for every caller.
        atol_arr = np.array(np.broadcast_to(atol_arr, y0.shape), dtype=np.float64, copy=True)
    except ValueError:
        raise InputError(
            f"atol: shape {atol_arr.shape} does not broadcast to y0's shape {y0.shape}"
        ) from None
    if not np.all(np.isfinite(atol_arr)) or not np.all(atol_arr > 0.0):
        raise InputError("atol: every component must be finite and > 0")

    fs = _check_real("fs_out_hz", fs_out_hz)
    if not fs > 0.0:
        raise InputError(f"fs_out_hz: must be > 0 (got {fs})")
    t_out0 = t0 if t_out0 is None else _check_real("t_out0", t_out0)
    if not t0 <= t_out0 <= t_end:
        raise InputError(f"t_out0: must lie in [t0, t_end] = [{t0}, {t_end}] (got {t_out0})")

    n_observe = _check_count("n_observe", n if n_observe is None else n_observe)

    params = np.empty(0) if params is None else params
    work = np.empty(0) if work is None else work
    params = _check_float64_vector("params", params, contiguous_in_place=True)
    work = _check_float64_vector("work", work, contiguous_in_place=True, finite=False)
    if not work.flags.writeable:
        raise InputError("work: must be writeable (it is the model's scratch space)")

    h0 = _check_real("h0", h0)
    h_min = _check_real("h_min", h_min)
    if h_min < 0.0:
        raise InputError(f"h_min: must be >= 0 (got {h_min})")
    h_max = _check_real("h_max", h_max, allow_inf=True)
    if not h_max > 0.0 or h_max < h_min:
        raise InputError(f"h_max: must be > 0 and >= h_min (got h_max={h_max}, h_min={h_min})")
    fixed_step = bool(fixed_step)
    if fixed_step and not h0 > 0.0:
        raise InputError(f"h0: must be > 0 when fixed_step=True (got {h0})")
    max_steps = _check_count("max_steps", max_steps)

    n_out = _n_grid(t_out0, t_end, fs)
    out_t = t_out0 + np.arange(n_out, dtype=np.float64) / fs
    out = np.full((n_out, n_observe), np.nan, dtype=np.float64)

    status, t_last, y_last, h_next, n_steps, n_rejected, n_rhs, n_out_valid = _integrate_kernel(
        rhs, observe, post_step, t0, y0, t_end, rtol, atol_arr, h0, h_min, h_max,
        np.int64(max_steps), fixed_step, params, work, t_out0, fs, out,
    )
    status = int(status)
    return IntegrationResult(
        status=status,
        message=status_message(status),
        t=float(t_last),
        y=np.asarray(y_last),
        out_t=out_t,
        out=out,
        n_steps=int(n_steps),
        n_rejected=int(n_rejected),
        n_rhs=int(n_rhs),
        n_out_valid=int(n_out_valid),
        h_next=float(h_next),
    )
