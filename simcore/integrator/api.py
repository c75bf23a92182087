"""The integrator's public wrapper: :func:`integrate` checks its inputs and calls the kernel.

Also the result type and the default observer and post-step hook.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import config as numba_config
from numba.extending import is_jitted

from simcore.errors import InputError
from simcore.integrator.controller import JACOBIAN_MAX_AGE
from simcore.integrator.explicit import EXPLICIT_TABLEAUS, integrate_kernel
from simcore.integrator.rosenbrock import integrate_rosw_kernel
from simcore.integrator.status import Status, status_message
from simcore.jit import cached_njit

DEFAULT_MAX_STEPS = 10_000_000
"""Default bound on the number of attempted (accepted + rejected) steps [-]."""

METHODS = ("dopri5", "rk23", "rk3x", "rk3x5", "ros34pw2")
"""The integration methods: ``"dopri5"``, explicit Dormand-Prince 5(4), ``"rk23"``, explicit
Bogacki-Shampine 3(2), ``"rk3x"``, the explicit 3(2) pair with an extended real stability
interval, and ``"rk3x5"``, its 5-call sibling with a longer real interval for the heavy presets
(all :mod:`simcore.integrator.explicit`), and ``"ros34pw2"``,
the Rosenbrock-W method of Rang & Angermann (2005), linearly implicit in the stiff blocks
(:mod:`simcore.integrator.rosenbrock`)."""

_jit_cached = cached_njit(tuple(sorted(Path(__file__).resolve().parent.glob("*.py"))),
                          nogil=True)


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


@dataclass(frozen=True)
class IntegrationResult:
    """Outcome of :func:`integrate`.

    Attributes
    ----------
    status : Status
        How the run ended (``Status.SUCCESS`` = 0 on success).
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
    steps : int
        Accepted steps.
    rejected_steps : int
        Rejected steps.
    rhs_evals : int
        Right-hand-side evaluations.
    n_out_valid : int
        Number of leading rows of ``out`` that were written.
    h_next : float
        Step size proposed for a continuation [s].
    method : str
        The method that ran (one of :data:`METHODS`).
    jacobian_evals : int
        Evaluations of the refreshed Jacobian blocks (0 for the explicit methods); their rhs calls
        are counted in ``rhs_evals``.
    error_share : ndarray of float64, shape (n,), or None
        ``"ros34pw2"``: each component's share of the squared scaled error over the attempted
        steps [-] (sums to 1): the states that bound the step. None for the explicit methods.
    """

    status: Status
    message: str
    t: float
    y: np.ndarray
    out_t: np.ndarray
    out: np.ndarray
    steps: int
    rejected_steps: int
    rhs_evals: int
    n_out_valid: int
    h_next: float
    method: str = "dopri5"
    jacobian_evals: int = 0
    error_share: np.ndarray | None = None

    @property
    def success(self) -> bool:
        """True if the integration reached ``t_end``."""
        return self.status is Status.SUCCESS


def _check_function(name, fn):
    if not callable(fn):
        raise TypeError(f"{name}: must be a numba @njit function (got {type(fn).__name__})")
    if not numba_config.DISABLE_JIT and not is_jitted(fn):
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


def _block_arrays(stiff_blocks, block_groups, constant_blocks, n):
    """The block arrays of :mod:`simcore.integrator.blocks` (index, size, group), or
    InputError naming the argument."""
    blocks = []
    group_ids = []
    for name, group in (("stiff_blocks", stiff_blocks), ("constant_blocks", constant_blocks)):
        try:
            group = [list(block) for block in group]
        except TypeError:
            raise InputError(f"{name}: must be a sequence of sequences of state indices "
                             f"(got {group!r})") from None
        if name == "stiff_blocks":
            if block_groups is None:
                ids = [0] * len(group)
            else:
                try:
                    ids = [operator.index(g) for g in block_groups]
                except TypeError:
                    raise InputError(f"block_groups: must be integers (got "
                                     f"{block_groups!r})") from None
                if len(ids) != len(group) or min(ids, default=0) < 0:
                    raise InputError(f"block_groups: one group id >= 0 per stiff block "
                                     f"({len(group)}; got {block_groups!r})")
        else:
            ids = [-1] * len(group)
        for b, block in enumerate(group):
            if not block:
                raise InputError(f"{name}[{b}]: must name at least one state index")
            try:
                block = [operator.index(i) for i in block]
            except TypeError:
                raise InputError(f"{name}[{b}]: state indices must be integers (got "
                                 f"{block!r})") from None
            if min(block) < 0 or max(block) >= n:
                raise InputError(f"{name}[{b}]: state indices must lie in [0, {n}) (got "
                                 f"{min(block)}..{max(block)})")
            blocks.append(block)
            group_ids.append(ids[b])
    every = [i for block in blocks for i in block]
    if len(set(every)) != len(every):
        raise InputError("stiff_blocks, constant_blocks: a state index appears in more than "
                         "one place")
    max_size = max((len(b) for b in blocks), default=0)
    index = np.full((len(blocks), max_size), -1, dtype=np.int64)
    for b, block in enumerate(blocks):
        index[b, :len(block)] = block
    return (index, np.array([len(b) for b in blocks], dtype=np.int64),
            np.array(group_ids, dtype=np.int64))


def _check_breakpoints(breakpoints, t0, t_end) -> np.ndarray:
    """``breakpoints`` as a float64 array: finite, strictly increasing, inside (t0, t_end)."""
    try:
        arr = np.array(breakpoints, dtype=np.float64, copy=True).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"breakpoints: must be a sequence of times [s] (got {breakpoints!r})"
                         ) from None
    if not np.all(np.isfinite(arr)):
        raise InputError("breakpoints: every time must be finite")
    if arr.size and not (arr[0] > t0 and arr[-1] < t_end):
        raise InputError(f"breakpoints: every time must lie strictly inside t_span = "
                         f"({t0}, {t_end}) (got {arr[0]}..{arr[-1]})")
    if np.any(np.diff(arr) <= 0.0):
        raise InputError("breakpoints: the times must be strictly increasing")
    return np.ascontiguousarray(arr)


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
              max_steps=DEFAULT_MAX_STEPS, post_step=None, fixed_step=False,
              method="dopri5", stiff_blocks=(), block_groups=None, constant_blocks=(),
              jacobian_max_age=JACOBIAN_MAX_AGE, breakpoints=()):
    """Integrate ``y' = rhs(t, y)`` with an adaptive embedded method and sample a uniform grid.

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
    method : str, optional
        One of :data:`METHODS` (default ``"dopri5"``).
    stiff_blocks : sequence of sequences of int, optional
        ``"ros34pw2"`` only: groups of state indices whose Jacobian block the method treats
        implicitly, refreshed along the run. No index may appear twice.
    block_groups : sequence of int, optional
        The colour group (0, 1, ...) of each of ``stiff_blocks`` (default: all 0). The blocks
        of a group are differenced together, so no block's rows may depend on the states of
        another block of its group (see :mod:`simcore.integrator.blocks`).
    constant_blocks : sequence of sequences of int, optional
        ``"ros34pw2"`` only: blocks as ``stiff_blocks`` whose Jacobian is constant (the rows
        are linear in the block's states), differenced once at the start.
    jacobian_max_age : int, optional
        ``"ros34pw2"`` only: accepted steps between refreshes of the stiff blocks, >= 1.
    breakpoints : sequence of float, optional
        Times strictly inside ``t_span``, strictly increasing, where ``rhs`` is not smooth
        (one of its derivatives jumps, e.g. where a prescribed input starts) [s]. No step
        crosses one: the step that would is shortened to end on it, so that each step sees a
        smooth rhs and keeps its order (scipy's ``tcrit``, diffrax's ``jump_ts``). With
        ``fixed_step`` the step before each is shortened too. Default: none.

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
    if method not in METHODS:
        raise InputError(f"method: must be one of {', '.join(METHODS)} (got {method!r})")
    jacobian_max_age = _check_count("jacobian_max_age", jacobian_max_age)
    block_index, block_size, block_group = _block_arrays(stiff_blocks, block_groups,
                                                         constant_blocks, n)
    if method in EXPLICIT_TABLEAUS and block_size.size:
        raise InputError("stiff_blocks, constant_blocks: only the implicit method "
                         f"'ros34pw2' takes blocks (method is {method!r})")

    breakpoints = _check_breakpoints(breakpoints, t0, t_end)

    n_out = _n_grid(t_out0, t_end, fs)
    out_t = t_out0 + np.arange(n_out, dtype=np.float64) / fs
    out = np.full((n_out, n_observe), np.nan, dtype=np.float64)

    n_jac = 0
    error_share = None
    if method in EXPLICIT_TABLEAUS:
        (code, t_last, y_last, h_next, steps, rejected, rhs_evals,
         n_out_valid) = integrate_kernel(
            *EXPLICIT_TABLEAUS[method], rhs, observe, post_step, t0, y0, t_end, breakpoints,
            rtol, atol_arr, h0, h_min, h_max,
            np.int64(max_steps), fixed_step, params, work, t_out0, fs, out,
        )
    else:
        error_share = np.zeros(n)
        (code, t_last, y_last, h_next, steps, rejected, rhs_evals, n_out_valid,
         n_jac) = integrate_rosw_kernel(
            rhs, observe, post_step, t0, y0, t_end, breakpoints, rtol, atol_arr, h0, h_min,
            h_max,
            np.int64(max_steps), fixed_step, params, work, t_out0, fs, out,
            block_index, block_size, block_group, np.int64(jacobian_max_age), error_share,
        )
    status = Status(int(code))
    return IntegrationResult(
        status=status,
        message=status_message(status),
        t=float(t_last),
        y=np.asarray(y_last),
        out_t=out_t,
        out=out,
        steps=int(steps),
        rejected_steps=int(rejected),
        rhs_evals=int(rhs_evals),
        n_out_valid=int(n_out_valid),
        h_next=float(h_next),
        method=method,
        jacobian_evals=int(n_jac),
        error_share=(None if error_share is None
                     else error_share / max(error_share.sum(), 1e-300)),
    )
