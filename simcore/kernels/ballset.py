"""Each ball's own values in the parameter vector: its diameter (a tolerance grade's scatter)
and its random-drag knots (docs/model.md §3.5).

A ball of diameter D_j in a groove of radius f·D (f and D the bearing's nominal values) is
passed to the contact kernels as the pair (D_j, f·D/D_j): they see the ball's own radius and
the race's own groove.
"""

from __future__ import annotations

from simcore.kernels.jit import kernel
from simcore.kernels.layout import P_BALL_TAIL, P_BALLS, P_DRAG_KNOTS


@kernel
def ball_geometry(p, j):
    """Ball j's diameter D_j [m] and the inner and outer groove factors it sees [-]."""
    z = int(p[P_BALLS])
    base = int(p[P_BALL_TAIL])
    return p[base + j], p[base + z + j], p[base + 2 * z + j]


@kernel
def drag_knots(p, j):
    """Ball j's random-drag knots ξ_k (a view; empty without random drag)."""
    z = int(p[P_BALLS])
    n = int(p[P_DRAG_KNOTS])
    start = int(p[P_BALL_TAIL]) + 3 * z + n * j
    return p[start:start + n]
