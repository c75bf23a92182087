"""How the kernels are compiled: the ``@kernel`` decorator.

``@kernel`` is ``numba.njit(cache=True, error_model="numpy")``: a division by zero gives
inf/NaN (which the integrator reports as a non-finite state) instead of raising, and spares a
check on every division. Its on-disk cache is stamped with every file the kernels are compiled
from (:data:`SOURCE_FILES`, see :mod:`simcore.jit`), so that an edit of any kernel module
recompiles them all.
"""

from __future__ import annotations

from pathlib import Path

from simcore.jit import cached_njit

_HERE = Path(__file__).resolve().parent
#: Every file the kernels are compiled from: this package, and the Brewe-Hamrock constants.
SOURCE_FILES = tuple(sorted(_HERE.glob("*.py"))) + (_HERE.parent / "hertz.py",)

kernel = cached_njit(SOURCE_FILES, error_model="numpy")
#: ``@kernel`` inlined by numba into every caller (``inline="always"``), for the contact kernels
#: the right-hand side calls per ball: a call passes each array as seven words and counts its
#: references (:mod:`simcore.kernels.unmanaged`): inlining ``race_contact``, ``pocket_contact``,
#: ``pocket_film`` and ``rolling_resistance_moment`` made the right-hand side 17-30% faster on
#: states of five runs, and its compilation 2.3 s longer (12.9 -> 15.2 s on one core).
inline_kernel = cached_njit(SOURCE_FILES, error_model="numpy", inline="always")
