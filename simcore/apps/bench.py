"""Benchmarks that print figures (never timed tests).

``python -m simcore bench-quasistatic`` times one Jones-Harris solve; ``python -m simcore
bench`` measures the real-time factor of the dynamic model and where its time goes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from simcore.apps import paper
from simcore.apps.profile import block_group, profile_case, state_blocks, time_kernel_calls
from simcore.bearing import Bearing
from simcore.cwru import CWRU_FAULT_DEPTH_M
from simcore.errors import InputError
from simcore.integrator.explicit import EXPLICIT_TABLEAUS
from simcore.kernels import layout as L
from simcore.kinematics import characteristic_frequencies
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


@dataclass(frozen=True)
class BenchCase:
    """One case of ``python -m simcore bench``.

    ``defect`` is "" (healthy), "inner_spall" (a CWRU 0.007 in EDM fault on the inner race,
    :data:`CWRU_IR007`) or "ball_pit" (the seed paper's 3 mm pit on ball 1, placed between its
    contact tracks as the paper places condition 4's); ``traction_saturation_speed_m_s`` the
    traction law's saturation speed (None: the bearing's default). A case with a defect also
    compares the envelope spectrum's line at the fault frequency with the reference run's.
    """

    name: str
    preset: str
    contact_angle_deg: float | None
    speed_rpm: float
    axial_load_n: float
    radial_load_n: float
    defect: str = ""
    traction_saturation_speed_m_s: float | None = None


#: The CWRU 0.007 in inner-race fault at 12 o'clock: EDM width and length 0.007 in, the EDM
#: depth CWRU published.
CWRU_IR007 = ("inner", 0.0, 0.007 * 0.0254, 0.007 * 0.0254, CWRU_FAULT_DEPTH_M)
#: The CWRU presets' traction law's saturation speed [m/s] (configs/cwru_like_12k.toml).
CWRU_PRESET_U_SAT_M_S = 0.1

#: Benchmark cases of ``python -m simcore bench``: the seed paper's four conditions and the 6205
#: at 500 N (healthy), then the two cases of issue 13's acceptance: the 6205 at 1797 rpm and
#: 400 N radial with the CWRU presets' traction law and an inner-race spall, and condition 4
#: with its ball pit.
DYNAMIC_CASES = tuple(
    BenchCase(f"{paper.BEARING} condition {c}", paper.BEARING, angle, paper.SPEED_RPM, fa, fr)
    for c, (fa, fr, angle) in paper.CONDITIONS.items()) + (
    BenchCase("cwru_6205_de 1797 rpm, 500 N radial", "cwru_6205_de", None, 1797.0, 0.0, 500.0),
    BenchCase("cwru_6205_de 1797 rpm, 400 N, IR007, u_sat 0.1", "cwru_6205_de", None, 1797.0,
              0.0, 400.0, defect="inner_spall",
              traction_saturation_speed_m_s=CWRU_PRESET_U_SAT_M_S),
    BenchCase(f"{paper.BEARING} condition 4, 3 mm ball pit", paper.BEARING,
              paper.CONDITIONS[4][2], paper.SPEED_RPM, *paper.CONDITIONS[4][:2],
              defect="ball_pit"),
)

#: Relative half-width of the window in which the fault line is sought [-]: the pit's line sits
#: at the measured ball spin frequency (the reference run's), the spall's at the kinematic BPFI
#: (the inner ring's contact slip is well below 1%).
FAULT_LINE_TOLERANCE = 0.05
#: Lower edge of the envelope's band-pass [Hz]; the upper edge is the anti-alias passband's,
#: 0.4·fs. One fixed, wide band for the run and its reference (a kurtogram's choice would
#: differ between them and needs longer records): above the fault lines' sidebands (up to
#: about 2·BSF ± f_c ≈ 480 Hz on the paper's bearing) and below the 6205's ring and housing
#: resonances.
FAULT_BAND_LOW_HZ = 1000.0
#: Shortest record [s] of a case with a defect: its envelope spectrum needs a few fault periods
#: (3.2 of the 6205's BPFI, 4.5 of the pit's ball spin).
FAULT_CASE_MIN_DURATION_S = 0.02


#: Tolerance of the reference run of ``max_rel_diff_vs_reference`` (Dormand-Prince) [-].
REFERENCE_RTOL = 1e-6
#: Method of the reference run.
REFERENCE_METHOD = "dopri5"


def fault_line_amplitude(result, fs_hz: float, target_hz: float) -> float:
    """The envelope spectrum's line at the fault frequency ``target_hz`` [Hz] of a run's
    ``housing_z_accel``, demodulated in [:data:`FAULT_BAND_LOW_HZ`, 0.4·fs] [m/s²]."""
    from simcore.envelope import envelope_spectrum, peak_near
    from simcore.kernels.antialias import ANTI_ALIAS_FRACTION

    f, a = envelope_spectrum(result.channel("housing_z_accel"), fs_hz,
                             band_hz=(FAULT_BAND_LOW_HZ, ANTI_ALIAS_FRACTION * fs_hz))
    _, amplitude = peak_near(f, a, target_hz, tolerance=FAULT_LINE_TOLERANCE)
    return float(amplitude)


def reference_differences(summary: dict, reference: dict,
                          fault_line: tuple[float, float] | None = None) -> dict:
    """Relative differences of a run's summary from a reference run's [-]: ``cage_hz``,
    ``ball_spin_hz`` and ball 1's mean and largest inner and outer contact loads (and, given
    ``fault_line`` = (the run's, the reference's) envelope line at the fault frequency,
    ``fault_line_amplitude``), with ``max_rel_diff_vs_reference`` their largest, and whether
    the strike counts agree."""
    pairs = {"cage_hz": (summary["cage_hz"], reference["cage_hz"]),
             "ball_spin_hz": (summary["ball_spin_hz"], reference["ball_spin_hz"])}
    if fault_line is not None:
        pairs["fault_line_amplitude"] = fault_line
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


def _case_arguments(case: BenchCase, bearing, operating) -> dict:
    """The :func:`~simcore.simulate.simulate` arguments of a case's options and defect."""
    from simcore.defects import BallDefect, RaceSpall, pit_direction_between_tracks
    from simcore.model import ModelOptions, solve_start

    options = (ModelOptions() if case.traction_saturation_speed_m_s is None else
               ModelOptions(traction_saturation_speed_m_s=case.traction_saturation_speed_m_s))
    kwargs = {"options": options}
    if case.defect == "inner_spall":
        kwargs["race_spall"] = RaceSpall(*CWRU_IR007)
    elif case.defect == "ball_pit":
        qs = solve_start(bearing, operating, options)
        kwargs["quasistatic"] = qs
        kwargs["ball_defect"] = BallDefect(0, paper.PIT_DIAMETER_M,
                                           tuple(pit_direction_between_tracks(qs, bearing, 0)))
    elif case.defect:
        raise ValueError(f"defect: {case.defect!r} is not one of '', 'inner_spall', 'ball_pit'")
    return kwargs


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
    from simcore.model import OperatingPoint
    from simcore.simulate import DEFAULT_METHOD, DEFAULT_RTOL

    rtol = DEFAULT_RTOL if rtol is None else rtol
    methods = (DEFAULT_METHOD,) if methods is None else tuple(methods)
    if any(c.defect for c in cases) and duration_s < FAULT_CASE_MIN_DURATION_S:
        raise InputError(f"duration_s: the cases with a defect need at least "
                         f"{FAULT_CASE_MIN_DURATION_S} s (got {duration_s})")
    results = []
    warm = set()
    for bc in cases:
        bearing = load_bearing(bc.preset, contact_angle_deg=bc.contact_angle_deg)
        op = OperatingPoint(bc.speed_rpm, bc.axial_load_n, bc.radial_load_n)
        kwargs = _case_arguments(bc, bearing, op)
        reference = None  # run once per case, for every method but the reference
        for method in methods:
            row, res = _method_row(bc, bearing, op, kwargs, method, duration_s, fs_hz, rtol,
                                   repeat, profile, warm)
            if method != REFERENCE_METHOD:
                if reference is None:
                    reference = _reference_run(bc, bearing, op, kwargs, duration_s, fs_hz)
                row.update(_differences_from(reference, res, bc, bearing, op, fs_hz))
            results.append(row)
    return results


def _reference_run(case: BenchCase, bearing, operating, kwargs: dict, duration_s: float,
                   fs_hz: float):
    """The case's reference run (:data:`REFERENCE_METHOD` at :data:`REFERENCE_RTOL`), its
    summary, and (for a case with a defect) the fault frequency [Hz] and the reference's
    envelope line there."""
    from simcore.simulate import simulate, summarise

    ref = simulate(bearing, operating, duration_s=duration_s, settle_s=0.0, fs_hz=fs_hz,
                   rtol=REFERENCE_RTOL, method=REFERENCE_METHOD, **kwargs)
    ref_summary = summarise(ref, bearing, operating)
    target = line = None
    if case.defect:
        target = (ref_summary["ball_spin_hz"] if case.defect == "ball_pit"
                  else characteristic_frequencies(bearing, case.speed_rpm)["bpfi_hz"])
        line = fault_line_amplitude(ref, fs_hz, target)
    return ref_summary, target, line


def _differences_from(reference, res, case: BenchCase, bearing, operating,
                      fs_hz: float) -> dict:
    """A row's :func:`reference_differences` (and ``fault_line_hz``) against the case's
    :func:`_reference_run`."""
    from simcore.simulate import summarise

    ref_summary, target, ref_line = reference
    out = {}
    line = None
    if case.defect:
        line = (fault_line_amplitude(res, fs_hz, target), ref_line)
        out["fault_line_hz"] = target
    out.update(reference_differences(summarise(res, bearing, operating), ref_summary, line))
    return out


def _method_row(bc: BenchCase, bearing, op, kwargs: dict, method: str, duration_s: float,
                fs_hz: float, rtol: float, repeat: int, profile: bool, warm: set):
    """One case's row for one method (the fastest of ``repeat`` runs, its timing shares and
    profile) and that fastest run; ``warm`` holds the methods already compiled."""
    from simcore.model import ModelOptions, initial_state
    from simcore.simulate import simulate

    case = bc.name
    if method not in warm:
        simulate(bearing, op, duration_s=1e-3, settle_s=0.0, fs_hz=fs_hz, rtol=rtol,
                 method=method)
        warm.add(method)
    runs = [simulate(bearing, op, duration_s=duration_s, settle_s=0.0, fs_hz=fs_hz,
                     rtol=rtol, method=method, **kwargs)
            for _ in range(max(int(repeat), 1))]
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
        "defect": bc.defect,
        "rhs_us": t_rhs * 1e6, "rhs_no_traction_us": t_rhs0 * 1e6,
        "share_rhs": share_rhs,
        "share_traction": min(res.rhs_evals * max(t_rhs - t_rhs0, 0.0) / wall, 1.0),
        "share_observe": share_obs,
        "share_integrator": max(1.0 - share_rhs - share_obs, 0.0),
    }
    if res.error_share is not None:
        row["error_share_by_block"] = error_share_by_block(res.error_share, res.balls,
                                                           len(res.channels))
    if profile and method in EXPLICIT_TABLEAUS and not bc.defect:
        row["profile"] = profile_case(bearing, op, res, rtol, fs_hz)
    return row, res
