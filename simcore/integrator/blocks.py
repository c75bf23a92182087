"""The block-diagonal matrix T of the Rosenbrock-W integrator: finite-difference blocks and W.

A Rosenbrock-W method solves with ``W = I/(h·γ) - T`` where T may be any matrix (its order
does not depend on it, its stability does). The model names the states whose coupling is
stiff as *blocks* of state indices: each block's rows depend on its own states and on states
outside every block, never on another block's (a ball's contact and traction depend on that
ball and on the rings and cage, not on the other balls). T is then block diagonal: each block
is its part of the Jacobian ∂f/∂y, the rest of T is zero (those states are integrated by the
method's explicit part).

Blocks are computed by forward differences with one right-hand-side evaluation per *colour*:
colour c perturbs the c-th state of every block of a *group* at once (Curtis, Powell & Reid
1974), so a group whose largest block has s states costs s evaluations however many blocks it
has. Within a group, no block's rows may depend on another block's states (a ball's rows do
not depend on the other balls'); across groups they may (the ring's rows depend on every
ball's). Blocks of group -1 are constant (a linear filter) and computed once, the others
whenever the integrator refreshes its Jacobian.

Layout of the arrays (all owned by the caller):

``block_index`` : int64, shape (n_blocks, max_size)
    State indices of block b in ``block_index[b, :block_size[b]]`` (the rest -1).
``block_size`` : int64, shape (n_blocks,)
``block_group`` : int64, shape (n_blocks,)
    The block's colour group: 0, 1, ... (refreshed), or -1 (constant, computed once).
``jac`` : float64, shape (n_blocks, max_size, max_size)
    The blocks of ∂f/∂y.
``lu`` : float64, shape (n_blocks, max_size, max_size); ``piv`` : int64, (n_blocks, max_size)
    The LU factors of each block of W (partial pivoting).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit

from simcore.jit import cached_njit

_jit_cached = cached_njit(tuple(sorted(Path(__file__).resolve().parent.glob("*.py"))),
                          nogil=True)

FD_RELATIVE_STEP = math.sqrt(float(np.finfo(np.float64).eps))
"""Forward-difference step relative to a state's scale, √eps ≈ 1.5e-8 [-]: it balances the
truncation error (∝ δ) against round-off (∝ eps/δ) (Dennis & Schnabel 1983, Sect. 5.4)."""


@_jit_cached
def lu_factor(a, piv, n):
    """LU factorisation with partial pivoting of ``a[:n, :n]`` in place (Golub & Van Loan,
    Alg. 3.4.1); ``piv[k]`` is the row swapped with row k. Returns False if a pivot is 0."""
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            v = abs(a[i, k])
            if v > big:
                big = v
                p = i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            a[i, k] *= inv
            lik = a[i, k]
            if lik != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= lik * a[k, j]
    return True


@_jit_cached
def lu_solve(a, piv, n, x):
    """Solve ``A x = b`` in place (``x`` holds b on entry) with the factors of
    :func:`lu_factor`."""
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = x[k]
            x[k] = x[p]
            x[p] = tmp
    for i in range(1, n):
        acc = x[i]
        for j in range(i):
            acc -= a[i, j] * x[j]
        x[i] = acc
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * x[j]
        x[i] = acc / a[i, i]


@_jit_cached
def factor_w(inv_h_gamma, jac, block_size, lu, piv):
    """Factor every block of ``W = I/(h·γ) - T`` (``inv_h_gamma`` = 1/(h·γ) [1/s]) into
    ``lu``, ``piv``. Returns False if a block is singular."""
    for b in range(block_size.shape[0]):
        n = block_size[b]
        for i in range(n):
            for j in range(n):
                lu[b, i, j] = -jac[b, i, j]
            lu[b, i, i] += inv_h_gamma
        if not lu_factor(lu[b], piv[b], n):
            return False
    return True


@_jit_cached
def solve_w(h_gamma, block_index, block_size, in_block, lu, piv, scratch, x):
    """Overwrite ``x`` (a right-hand side, state-shaped) with ``W⁻¹ x``: on each block's
    states the block solve, elsewhere (``in_block`` 0: T = 0 there) ``h·γ·x`` (``h_gamma`` =
    h·γ [s])."""
    for b in range(block_size.shape[0]):
        n = block_size[b]
        for i in range(n):
            scratch[i] = x[block_index[b, i]]
        lu_solve(lu[b], piv[b], n, scratch)
        for i in range(n):
            x[block_index[b, i]] = scratch[i]
    for i in range(x.shape[0]):
        if in_block[i] == 0:
            x[i] *= h_gamma


@njit(cache=False, nogil=True)
def difference_blocks(rhs, t, y, f0, params, work, atol, rtol, block_index, block_size,
                      block_group, group, y_pert, f_pert, jac):
    """Forward-difference Jacobian blocks at (t, y), ``f0 = f(t, y)``, one rhs call a colour.

    Computes the blocks of colour group ``group`` (-1: the constant ones); the step of state
    i is ``FD_RELATIVE_STEP·max(|y_i|, atol_i/rtol)`` (the scale at which the error test
    turns from absolute to relative). Returns the number of
    rhs evaluations made. Not cached on purpose: it takes a jitted function (see
    :mod:`simcore.integrator.explicit`).
    """
    n_colours = 0
    for b in range(block_size.shape[0]):
        if block_group[b] == group:
            n_colours = max(n_colours, block_size[b])
    n = y.shape[0]
    for c in range(n_colours):
        for i in range(n):
            y_pert[i] = y[i]
        for b in range(block_size.shape[0]):
            if block_group[b] == group and c < block_size[b]:
                k = block_index[b, c]
                y_pert[k] = y[k] + FD_RELATIVE_STEP * max(abs(y[k]), atol[k] / rtol)
        rhs(t, y_pert, params, work, f_pert)
        for b in range(block_size.shape[0]):
            if block_group[b] == group and c < block_size[b]:
                k = block_index[b, c]
                inv_delta = 1.0 / (y_pert[k] - y[k])  # the step actually represented
                for r in range(block_size[b]):
                    i = block_index[b, r]
                    jac[b, r, c] = (f_pert[i] - f0[i]) * inv_delta
    return n_colours
