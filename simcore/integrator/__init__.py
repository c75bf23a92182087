"""The adaptive integrators of the dynamic model, jitted with numba: explicit Dormand-Prince 5(4)
(the reference), Bogacki-Shampine 3(2) (``"rk23"``) and the extended-stability 3(2) pair RK3X
(``"rk3x"``, the bearing model's default), its 6-stage sibling RK3X5 (``"rk3x5"``, for the
heavy presets), and the Rosenbrock-W method ROS34PW2,
linearly implicit in blocks of states the model names (:mod:`.rosenbrock`).

Solves ``y' = f(t, y)`` for a few hundred float64 states. The explicit methods are embedded
FSAL ("first same as last") Runge-Kutta pairs run by one kernel (:mod:`.explicit`) that
advances with the higher-order solution (local extrapolation) and controls the step with the
difference to the embedded one: Dormand & Prince (1980) RK5(4)7M, 7 stages, 6 rhs calls a
step, with the free 4th-order continuous extension (Hairer, Nørsett & Wanner, *Solving
Ordinary Differential Equations I*, 2nd ed. 1993, Sect. II.6, and Hairer's ``DOPRI5``), and
Bogacki & Shampine (1989) RK3(2), 4 stages, 3 rhs calls a step, with its cubic Hermite dense
output (MATLAB's ``ode23``, scipy's ``RK23``), and RK3X, 5 stages, 4 rhs calls a step, order 3
with a real stability interval of 4.40 (:mod:`.tableau`), cubic Hermite dense output, and
RK3X5, 6 stages, 5 rhs calls a step, order 3 with a real stability interval of 7.86, the same
dense output. Samples
are produced on a uniform output grid.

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

Modules
-------
- :mod:`.tableau`: the tableaus and dense-output coefficients (module constants);
- :mod:`.controller`: the step-size controller's constants;
- :mod:`.stepping`: the step loop's shared helpers (trial step, floor, PI update);
- :mod:`.status`: :class:`Status`, how a run ends;
- :mod:`.explicit`: the explicit Runge-Kutta kernel, one for every FSAL pair of
  :mod:`.tableau` (allocation-free loop; caching explained there);
- :mod:`.rosenbrock`: the Rosenbrock-W kernel; :mod:`.blocks` its block-diagonal T and W
  (forward-difference blocks by colour groups, small LU);
- :mod:`.stability`: the pairs' stability polynomials and limits, and the choice of a pair
  from a Jacobian's spectrum (NumPy, not jitted);
- :mod:`.api`: :func:`integrate`, the validating public wrapper, and its result.

Everything also runs as plain Python with ``NUMBA_DISABLE_JIT=1`` (slowly).
"""


from simcore.integrator.api import (
    DEFAULT_MAX_STEPS,
    METHODS,
    IntegrationResult,
    integrate,
    noop_post_step,
    observe_state,
)
from simcore.integrator.status import Status, status_message

__all__ = [
    "DEFAULT_MAX_STEPS",
    "METHODS",
    "IntegrationResult",
    "Status",
    "integrate",
    "noop_post_step",
    "observe_state",
    "status_message",
]
