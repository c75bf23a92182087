"""Benchmarks that print figures (never timed tests).

``python -m simcore bench-quasistatic`` times one Jones-Harris solve; ``python -m simcore
bench`` measures the real-time factor of the dynamic model and where its time goes.
"""

from __future__ import annotations

import time

import numpy as np

from simcore.apps import paper
from simcore.apps.profile import block_group, profile_case, state_blocks, time_kernel_calls
from simcore.bearing import Bearing
from simcore.integrator.explicit import EXPLICIT_TABLEAUS
from simcore.kernels import layout as L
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


#: Benchmark cases of ``python -m simcore bench``: (case, bearing preset, contact angle [deg],
#: speed [rpm], axial load [N], radial load [N]).
DYNAMIC_CASES = tuple(
    (f"{paper.BEARING} condition {c}", paper.BEARING, angle, paper.SPEED_RPM, fa, fr)
    for c, (fa, fr, angle) in paper.CONDITIONS.items()) + (
    ("cwru_6205_de 1797 rpm, 500 N radial", "cwru_6205_de", None, 1797.0, 0.0, 500.0),
)


#: Tolerance of the reference run of ``max_rel_diff_vs_reference`` (Dormand-Prince) [-].
REFERENCE_RTOL = 1e-6
#: Method of the reference run.
REFERENCE_METHOD = "dopri5"


def reference_differences(summary: dict, reference: dict) -> dict:
    """Relative differences of a run's summary from a reference run's [-]: ``cage_hz``,
    ``ball_spin_hz`` and ball 1's mean and largest inner and outer contact loads, with
    ``max_rel_diff_vs_reference`` their largest, and whether the strike counts agree."""
    pairs = {"cage_hz": (summary["cage_hz"], reference["cage_hz"]),
             "ball_spin_hz": (summary["ball_spin_hz"], reference["ball_spin_hz"])}
    for race in ("inner", "outer"):
        for stat in ("mean", "max"):
            key = f"load_{race}_n"
            pairs[f"{key}_{stat}"] = (summary[key][stat], reference[key][stat])
    rel = {k: abs(a - b) / abs(b) if b != 0.0 else abs(a - b) for k, (a, b) in pairs.items()}
    return {"rel_diff_vs_reference": rel,
            "max_rel_diff_vs_reference": max(rel.values()),
            "strikes_equal_reference": all(summary[k] == reference[k]
                                           for k in ("strikes_inner", "strikes_outer"))}


def error_share_by_block(share: np.ndarray, balls: int, filtered_channels: int) -> dict:
    """A Rosenbrock-W run's error shares summed by state group (inner ring, housing, cage
    translation and rotation, ball translations and rotations, filter; ring angle and the
    rest under "other"), largest first: what bounds its step [-]."""
    groups: dict[str, float] = {}
    seen = np.zeros(share.size, dtype=bool)
    for name, idx in state_blocks(balls, filtered_channels):
        group = block_group(name)
        groups[group] = groups.get(group, 0.0) + float(share[idx].sum())
        seen[idx] = True
    groups["other"] = float(share[~seen].sum())
    return dict(sorted(groups.items(), key=lambda kv: -kv[1]))


def run_dynamic_benchmark(duration_s: float = 0.05, fs_hz: float = 12000.0,
                          rtol: float | None = None, cases=DYNAMIC_CASES,
                          repeat: int = 3, profile: bool = False,
                          methods: tuple[str, ...] | None = None) -> list[dict]:
    """Real-time factor of the dynamic model on the benchmark cases, with a time breakdown.

    Each case integrates ``duration_s`` from the quasi-static start (after one short warm-up
    run that compiles the kernels) at the default tolerance, ``repeat`` times: ``rtf`` is the
    best run's (noise on a shared machine only ever adds time, as ``timeit`` reasons) and
    ``rtf_median`` the median. The breakdown times the
    right-hand side alone (with and without traction strips) and the observer in jitted loops
    on the case's initial (quasi-static) state, multiplies by the call counts, and attributes
    the rest of the wall time to the integrator. With ``profile`` each case also gets a
    ``profile`` entry (:func:`simcore.apps.profile.profile_case`): the right-hand side's
    parts, the cost per
    step, the accepted step sizes and the eigenvalue that bounds the step.

    Each case runs with each of ``methods``; when one of them is not the reference
    (:data:`REFERENCE_METHOD` at :data:`REFERENCE_RTOL`), the reference runs once per case
    and those rows carry :func:`reference_differences`.

    Returns
    -------
    list of dict
        Per case and method: ``case``, ``method``, ``rtf``, ``rtf_median``, ``repeat``,
        ``steps``, ``rhs_evals``, (Rosenbrock-W) ``error_share_by_block``
        (:func:`error_share_by_block`),
        ``wall_s`` (best run), ``simulated_s``,
        ``rhs_us``, and the shares ``share_rhs``, ``share_traction``, ``share_observe``,
        ``share_integrator`` of the wall time; and ``profile`` if asked for.
    """
    from simcore.bearing import load_bearing
    from simcore.model import ModelOptions, OperatingPoint, initial_state
    from simcore.simulate import DEFAULT_METHOD, DEFAULT_RTOL, simulate, summarise

    rtol = DEFAULT_RTOL if rtol is None else rtol
    methods = (DEFAULT_METHOD,) if methods is None else tuple(methods)
    results = []
    warm = set()
    for (case, preset, angle, rpm, fa, fr), method in ((c, m) for c in cases for m in methods):
        bearing = load_bearing(preset, contact_angle_deg=angle)
        op = OperatingPoint(rpm, fa, fr)
        if method not in warm:
            simulate(bearing, op, duration_s=1e-3, settle_s=0.0, fs_hz=fs_hz, rtol=rtol,
                     method=method)
            warm.add(method)
        runs = [simulate(bearing, op, duration_s=duration_s, settle_s=0.0, fs_hz=fs_hz,
                         rtol=rtol, method=method) for _ in range(max(int(repeat), 1))]
        res = min(runs, key=lambda r: r.wall_s)
        y_probe = initial_state(bearing, op, res.params, res.quasistatic)
        t_rhs, t_obs = time_kernel_calls(y_probe, res.params, 2000)
        no_strips = res.params.copy()
        no_strips[L.P_STRIPS] = 0  # the strip arrays stay in place; the kernels read none
        t_rhs0, _ = time_kernel_calls(y_probe, no_strips, 2000)
        n_samples = res.time_s.size
        wall = res.wall_s
        share_rhs = min(res.rhs_evals * t_rhs / wall, 1.0)
        share_obs = min(n_samples * t_obs / wall, 1.0)
        row = {
            "case": case, "method": method, "rtf": res.rtf,
            "rtf_median": float(np.median([r.rtf for r in runs])), "repeat": len(runs),
            "steps": res.steps, "rejected_steps": res.rejected_steps,
            "rhs_evals": res.rhs_evals, "wall_s": wall, "simulated_s": res.simulated_s,
            "status": res.status.name, "rtol": rtol, "strips": ModelOptions().strips,
            "rhs_us": t_rhs * 1e6, "rhs_no_traction_us": t_rhs0 * 1e6,
            "share_rhs": share_rhs,
            "share_traction": min(res.rhs_evals * max(t_rhs - t_rhs0, 0.0) / wall, 1.0),
            "share_observe": share_obs,
            "share_integrator": max(1.0 - share_rhs - share_obs, 0.0),
        }
        if res.error_share is not None:
            row["error_share_by_block"] = error_share_by_block(res.error_share, res.balls,
                                                               len(res.channels))
        if method != REFERENCE_METHOD:
            ref = simulate(bearing, op, duration_s=duration_s, settle_s=0.0, fs_hz=fs_hz,
                           rtol=REFERENCE_RTOL, method=REFERENCE_METHOD)
            row.update(reference_differences(summarise(res, bearing, op),
                                             summarise(ref, bearing, op)))
        if profile and method in EXPLICIT_TABLEAUS:
            row["profile"] = profile_case(bearing, op, res, rtol, fs_hz)
        results.append(row)
    return results
