"""``simulate(method="auto")``: the explicit pair chosen from the bearing's spectrum at its start.

The model's step is stability-bound at the default tolerance (docs/model.md §6): by the balls'
contact modes (oscillatory, 40-65 kHz) or by the traction's real eigenvalue (one ball's spin
relaxing to rolling, which grows with the contact load over u_sat). Which bound is the tighter
one changes from record to record (with the load, the traction law and the bearing), and the
pairs differ in where they reach furthest per rhs call: rk3x along the contact modes' rays,
a pair with a longer real interval on the real axis. :func:`select_method` takes the
central-difference Jacobian of the right-hand side at the run's start state (the quasi-static
solution) with any defect switched off (:func:`healthy_parameters`), its eigenvalues, and
:func:`simcore.integrator.stability.choose_explicit_method`.

Cost: 2·n right-hand-side calls and an n × n eigenvalue problem (n ≈ 150 states for a 9-ball
bearing with one channel: about 10 ms), against the 10⁵ steps of a one-second record.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simcore.integrator.explicit import EXPLICIT_TABLEAUS
from simcore.integrator.stability import (
    choose_explicit_method,
    numerical_jacobian,
    perturbations,
)
from simcore.kernels import layout as L
from simcore.kernels.rhs import bearing_rhs

#: The method name that asks :func:`simcore.simulate.simulate` to choose.
AUTO_METHOD = "auto"


@dataclass(frozen=True)
class MethodChoice:
    """What :func:`select_method` chose, and from what.

    Attributes
    ----------
    method : str
        The chosen explicit pair.
    step_per_call_s : dict
        Each candidate's largest stable step per rhs call over the start state's spectrum [s]
        (empty where the Jacobian was not finite and the default was kept).
    eigenvalues : ndarray of complex
        The Jacobian's eigenvalues at the start state [1/s] (empty in that case).
    """

    method: str
    step_per_call_s: dict
    eigenvalues: np.ndarray


def bearing_jacobian(t: float, y: np.ndarray, params: np.ndarray, atol: np.ndarray,
                     rtol: float) -> np.ndarray:
    """Central-difference Jacobian ∂f/∂y of the bearing's right-hand side at (t, y) [1/s], each
    state's step sized by max(|y_i|, atol_i/rtol) (:func:`~simcore.integrator.stability.
    perturbations`)."""
    work = np.zeros(L.WORK_SIZE)
    dydt = np.zeros_like(y)

    def f(state):
        bearing_rhs(t, state, params, work, dydt)
        return dydt

    return numerical_jacobian(f, y, perturbations(y, atol / rtol))


def healthy_parameters(params: np.ndarray) -> np.ndarray:
    """A copy of ``params`` with the pit and the spall switched off.

    A defect changes the spectrum only while a ball is over it (a spall at 6 o'clock has one
    under it at the start, with a lower contact stiffness on one side and a new ray), a brief
    event the step controller meets with a few smaller steps; between the events the healthy
    bearing's spectrum sets the step. Measured on xjtu_sy_rtf's OR@6 spalls (0.5-3.6 mm, 10-11
    kN): with the defect in, the start state's spectrum put rk3x5 at 0.97-1.08 times rk3x per
    call on 5 of 20 records (rk3x kept), and those whole records ran at 0.22-0.23 simulated s
    per CPU s against rk3x5's 0.27 on the plan's others; healthy, every record gives 1.26-1.43.
    """
    healthy = np.array(params, dtype=np.float64, copy=True)
    healthy[L.P_PIT + L.PIT_ACTIVE] = 0.0
    healthy[L.P_SPALL + L.SPALL_RACE] = -1.0
    return healthy


def select_method(params: np.ndarray, y0: np.ndarray, atol: np.ndarray, rtol: float,
                  default: str, t0: float = 0.0) -> MethodChoice:
    """The explicit pair for a run from ``y0`` (see the module docstring).

    Parameters
    ----------
    params : ndarray
        The run's parameter vector (:func:`simcore.model.build_parameters`).
    y0 : ndarray
        Its start state.
    atol : ndarray
        Its absolute tolerances [state units]; with ``rtol`` they size the difference steps.
    rtol : float
        Its relative tolerance [-].
    default : str
        The pair kept unless another reaches :data:`~simcore.integrator.stability.SWITCH_MARGIN`
        times further per call.
    t0 : float
        Time of ``y0`` [s].
    """
    jac = bearing_jacobian(t0, np.asarray(y0, dtype=np.float64), healthy_parameters(params),
                           atol, rtol)
    if not np.all(np.isfinite(jac)):
        # No spectrum to choose from (the right-hand side is not finite near the start): the
        # default runs, and its integrator reports the non-finite state if it meets one.
        return MethodChoice(default, {}, np.full(0, np.nan, dtype=complex))
    eigenvalues = np.linalg.eigvals(jac)
    method, per_call = choose_explicit_method(eigenvalues, EXPLICIT_TABLEAUS, default)
    return MethodChoice(method, per_call, eigenvalues)
