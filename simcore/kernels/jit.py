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
