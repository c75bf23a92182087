"""Benchmarks that print figures (never timed tests).

``python -m simcore bench-quasistatic`` times one Jones-Harris solve.
"""

from __future__ import annotations

import time

from simcore.bearing import Bearing
from simcore.quasistatic import solve_quasistatic


def time_quasistatic(bearing: Bearing, speed_rpm: float, axial_load_n: float,
                     radial_load_n: float, *, repeat: int = 20, race_control: str = "outer",
                     method: str = "hamrock-brewe") -> dict:
    """Time the quasi-static solve.

    Parameters
    ----------
    bearing : Bearing
        Bearing definition.
    speed_rpm, axial_load_n, radial_load_n : float
        Operating point [rpm], [N], [N].
    repeat : int
        Number of timed solves after one warm-up solve.
    race_control, method : str
        Passed to :func:`~simcore.quasistatic.solve_quasistatic`.

    Returns
    -------
    dict
        ``case``, ``balls``, ``repeat``, ``best_s``, ``median_s``, ``mean_s`` [s].
    """
    solve_quasistatic(bearing, speed_rpm, axial_load_n, radial_load_n,
                      race_control=race_control, method=method)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        solve_quasistatic(bearing, speed_rpm, axial_load_n, radial_load_n,
                          race_control=race_control, method=method)
        times.append(time.perf_counter() - start)
    times.sort()
    return {
        "case": f"{bearing.name} {speed_rpm:g} rpm Fa={axial_load_n:g} N Fr={radial_load_n:g} N",
        "balls": bearing.geometry.balls,
        "repeat": repeat,
        "best_s": times[0],
        "median_s": times[len(times) // 2],
        "mean_s": sum(times) / len(times),
    }
