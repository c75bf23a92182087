"""Linear stability of the explicit pairs, and the choice of a pair from a Jacobian's spectrum.

An explicit Runge-Kutta method applied to y' = λ·y multiplies y by its stability polynomial
R(h·λ) each step (Hairer & Wanner, *Solving Ordinary Differential Equations II*, 2nd ed. 1996,
Sect. IV.2). Where the step is bound by stability, not by the error, the largest stable step
over the eigenvalues of the Jacobian ∂f/∂y sets the cost: a method with a larger stable step
per right-hand-side call is the cheaper one. :func:`choose_explicit_method` makes that choice
from the spectrum at a state (LSODA's stiffness detection, Petzold 1983, makes a choice of the
same kind between Adams and BDF from estimated eigenvalues).

Pure NumPy: nothing here is jitted, nothing integrates.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

#: Eigenvalues smaller than this in magnitude [1/s] bound no step of interest (h·|λ| < 1e-2 at
#: h = 1e-5 s), and eigenvalues with Re λ >= 0 (growth, or finite-difference artefacts) no
#: explicit method can damp: :func:`bounding_eigenvalues` leaves both out.
SMALL_EIGENVALUE_PER_S = 1e3
#: Switch from the default method only where another allows a stable step per rhs call this
#: many times larger [-]: the stability bound is linear and taken at one state, and the
#: methods' error constants differ; a 10% margin keeps the default where they are close.
SWITCH_MARGIN = 1.10


def stability_polynomial(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Coefficients c_0..c_s [-] of the stability function R(z) = Σ c_k z^k of the explicit
    Runge-Kutta method (a, b): c_0 = 1, c_k = bᵀ A^(k-1) 1."""
    s = b.shape[0]
    coeffs = [1.0]
    v = np.ones(s)
    for _ in range(s):
        coeffs.append(float(b @ v))
        v = a @ v
    return np.trim_zeros(np.array(coeffs), "b")


def stability_limit(angle_rad: float, coefficients: np.ndarray, r_max: float = 10.0) -> float:
    """Largest r [-] such that |R(ρ·e^{iθ})| ≤ 1 for every ρ in (0, r]: the stability limit
    h·|λ| of an eigenvalue λ at angle θ = arg λ (π: the negative real axis, π/2: the imaginary
    axis). 0 in the open right half-plane; ``r_max`` if the ray never leaves the region."""
    if math.cos(angle_rad) > 1e-12:
        return 0.0
    # The step limit of the unit eigenvalue e^{iθ} is the limit of h·|λ| along its ray.
    return step_limit(np.array([complex(math.cos(angle_rad), math.sin(angle_rad))]),
                      coefficients, h_max_s=r_max)


def step_limit(eigenvalues: np.ndarray, coefficients: np.ndarray,
               h_max_s: float = 1.0) -> float:
    """Largest step h [s] for which |R(h·λ)| ≤ 1 holds for every eigenvalue λ [1/s] and every
    step up to h (the smallest of the per-eigenvalue limits along their rays).

    A geometric scan (400 steps a decade) brackets the first step where some |R(h·λ)| exceeds
    1 + 1e-12, bisection narrows it to a relative 1e-9.

    Parameters
    ----------
    eigenvalues : ndarray of complex
        With Re λ < 0 (:func:`bounding_eigenvalues`); an empty array gives ``h_max_s``.
    coefficients : ndarray
        R's coefficients c_0..c_s (:func:`stability_polynomial`).
    h_max_s : float
        Largest step considered [s].
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    if lam.size == 0:
        return h_max_s
    c = np.asarray(coefficients, dtype=float)[::-1]

    def stable(h):
        return bool(np.all(np.abs(np.polyval(c, h * lam)) <= 1.0 + 1e-12))

    h_lo = 1e-3 / float(np.abs(lam).max())  # |h·λ| ≤ 1e-3: inside every consistent method's region
    decades = math.log10(h_max_s / h_lo)
    if decades <= 0.0:
        return h_max_s
    grid = h_lo * np.logspace(0.0, decades, int(400 * decades) + 2)
    z = np.abs(np.polyval(c, np.outer(grid, lam))) > 1.0 + 1e-12
    bad = np.nonzero(z.any(axis=1))[0]
    if not bad.size:
        return h_max_s
    k = int(bad[0])
    if k == 0:
        return float(grid[0])
    lo, hi = float(grid[k - 1]), float(grid[k])
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def bounding_eigenvalues(eigenvalues: np.ndarray,
                         small_per_s: float = SMALL_EIGENVALUE_PER_S) -> np.ndarray:
    """The eigenvalues [1/s] that can bound an explicit method's step: Re λ < 0 and
    |λ| ≥ ``small_per_s``."""
    lam = np.asarray(eigenvalues, dtype=complex)
    return lam[(lam.real < 0.0) & (np.abs(lam) >= small_per_s)]


def choose_explicit_method(eigenvalues: np.ndarray, tableaus: Mapping[str, tuple],
                           default: str, margin: float = SWITCH_MARGIN
                           ) -> tuple[str, dict[str, float]]:
    """The explicit pair with the largest stable step per rhs call over ``eigenvalues``.

    Parameters
    ----------
    eigenvalues : ndarray of complex
        The Jacobian's eigenvalues [1/s] (filtered with :func:`bounding_eigenvalues`).
    tableaus : mapping of name to ExplicitTableau
        The candidates; an FSAL pair of s stages costs s - 1 rhs calls a step.
    default : str
        The method kept unless another's step per call is ``margin`` times larger.
    margin : float
        :data:`SWITCH_MARGIN` [-].

    Returns
    -------
    name : str
    per_call_s : dict
        Each candidate's stable step per rhs call [s].
    """
    if default not in tableaus:
        raise KeyError(f"default method {default!r} is not among the candidates")
    lam = bounding_eigenvalues(eigenvalues)
    per_call = {}
    for name, tab in tableaus.items():
        a = np.asarray(tab[0])
        calls = a.shape[0] - 1
        per_call[name] = step_limit(lam, stability_polynomial(a, a[-1])) / calls
    best = max(per_call, key=per_call.get)
    if per_call[best] < margin * per_call[default]:
        best = default
    return best, per_call


def perturbations(y: np.ndarray, typical: np.ndarray) -> np.ndarray:
    """Central-difference steps [state units]: ε^(1/3)·max(|y_i|, typical_i), ε the float64
    epsilon, rounded so that y_i ± h_i are exact."""
    h = np.finfo(float).eps ** (1.0 / 3.0) * np.maximum(np.abs(y), typical)
    return (y + h) - y


def numerical_jacobian(f: Callable[[np.ndarray], np.ndarray], y: np.ndarray,
                       steps: np.ndarray) -> np.ndarray:
    """Central-difference Jacobian ∂f/∂y of ``f(y) -> ndarray`` at ``y``, column j from
    (f(y + h_j e_j) - f(y - h_j e_j)) / (2 h_j) [1/s for an ODE's right-hand side]."""
    n = y.shape[0]
    jac = np.empty((n, n))
    yp = np.array(y, dtype=np.float64, copy=True)
    for j in range(n):
        yj = yp[j]
        yp[j] = yj + steps[j]
        fp = np.array(f(yp), copy=True)
        yp[j] = yj - steps[j]
        fm = np.array(f(yp), copy=True)
        yp[j] = yj
        jac[:, j] = (fp - fm) / (2.0 * steps[j])
    return jac
