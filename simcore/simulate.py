"""Run the dynamic bearing model: integrate, sample on a uniform grid, summarise, write files.

:func:`simulate` starts from the quasi-static solution (:func:`simcore.model.initial_state`),
integrates the Gupta-type model of :func:`simcore.kernels.rhs.bearing_rhs` with the adaptive
Dormand-Prince integrator, and samples the observed quantities at ``fs_hz`` after the settling
time. The recorded housing vibration channels (all six unless ``channels`` says otherwise)
pass through an analog 11th-order elliptic anti-alias filter (flat to 0.05 dB up to 0.4·fs,
at least 90 dB down from 0.47·fs) integrated with the model, like a data-acquisition front
end; channels that are not recorded carry no filter states. The per-ball quantities are point
samples of the state.

:func:`write_outputs` writes ``signals.parquet`` (with pyarrow; simcore never imports pandas),
``events.parquet`` (the defect contacts: the strike ground truth) and ``summary.json``, each to
a temporary name first and renamed into place.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from simcore.atomic import atomic_write_bytes
from simcore.bearing import Bearing
from simcore.defects import BallDefect, RaceSpall
from simcore.errors import InputError, check_number
from simcore.integrator import METHODS, Status, integrate
from simcore.kernels import layout as L
from simcore.kernels.events import (
    bearing_post_step,
    events_lost,
    merge_events,
    new_work,
    read_events,
    reset_work,
)
from simcore.kernels.observe import bearing_observe
from simcore.kernels.rhs import bearing_rhs
from simcore.kinematics import characteristic_frequencies
from simcore.method_selection import AUTO_METHOD, MethodChoice, select_method
from simcore.model import (
    ModelOptions,
    OperatingPoint,
    SpeedProfile,
    build_parameters,
    check_quasistatic,
    check_speed_profile,
    initial_state,
    solve_start,
    state_tolerances,
)
from simcore.quasistatic import QuasiStaticResult
from simcore.stiffness import bearing_stiff_blocks

#: Default relative tolerance of the integrator (see the step-convergence test).
DEFAULT_RTOL = 1e-4
#: The integration method of :func:`simulate` (``simcore.integrator.METHODS``): rk3x, the
#: 4-stage order-3 pair with an extended real stability interval. The step is stability-bound
#: at the default tolerance: by a ball's contact mode, where rk3x per rhs call does about as
#: well as Bogacki-Shampine 3(2) (``"rk23"``, the default before it), or by the traction's real
#: eigenvalue, where it reaches 1.3 times further (docs/model.md §6, "rk3x"). Dormand-Prince
#: stays the reference (``simcore bench``) and the better choice at tight tolerances (rtol
#: below about 1e-6). ``"rk3x5"``, the 5-call pair with a real interval of 7.86, is for the
#: heavy presets, whose step one ball's traction eigenvalue bounds (docs/model.md §6, "rk3x5").
DEFAULT_METHOD = "rk3x"
#: What ``method`` may name: an integrator method, or ``"auto"`` (:mod:`simcore.method_selection`:
#: the explicit pair with the largest stable step per rhs call over the spectrum at the start,
#: the default unless another reaches 10% further).
SIMULATE_METHODS = (*METHODS, AUTO_METHOD)
#: Smallest load dip, as a share of the contact's load before the defect came under it, of a
#: defect contact counted as a strike [-]. Measured on the 6205 at 1797 rpm and 400 N: a healthy
#: loaded contact's load moves by a median 0.12% over 0.5 ms (a defect passage's duration); a
#: pit that grazes a race dips it by up to 1%; a struck pit by 4% to all of it; CWRU's spalls by
#: 4% (0.007 in, OR@6) to 25% (0.021 in) (docs/model.md §4.3). Events below are logged as
#: grazes, not counted.
STRIKE_MIN_DIP_FRACTION = 0.02

#: The anti-aliased housing channels, in the kernels' order (``O_CHANNELS``), and their units.
#: Datasets name their channels the same way; ``signals.parquet`` puts the unit in the column
#: name (:func:`channel_column`).
CHANNEL_UNITS = {"housing_y_disp": "m", "housing_z_disp": "m", "housing_y_vel": "m/s",
                 "housing_z_vel": "m/s", "housing_y_accel": "m/s^2", "housing_z_accel": "m/s^2"}
CHANNEL_NAMES = tuple(CHANNEL_UNITS)
_UNIT_SUFFIX = {"m": "m", "m/s": "m_s", "m/s^2": "m_s2"}


def channel_indices(channels: Sequence[str]) -> tuple[int, ...]:
    """The kernels' ``CHANNEL_*`` ids of housing channel names; InputError for an unknown or
    repeated name."""
    if isinstance(channels, str):
        channels = (channels,)
    ids = []
    for name in channels:
        if name not in CHANNEL_NAMES:
            raise InputError(f"channels: unknown channel {name!r} (legal: "
                             f"{', '.join(CHANNEL_NAMES)})")
        if CHANNEL_NAMES.index(name) in ids:
            raise InputError(f"channels: channel {name!r} is listed twice")
        ids.append(CHANNEL_NAMES.index(name))
    return tuple(ids)


def channel_column(name: str) -> str:
    """The ``signals.parquet`` column of a channel: its name and unit (``housing_z_accel_m_s2``)."""
    return f"{name}_{_UNIT_SUFFIX[CHANNEL_UNITS[name]]}"

BALL_FIELDS = {
    "load_inner_n": L.OB_LOAD_INNER, "load_outer_n": L.OB_LOAD_OUTER,
    "alpha_inner_rad": L.OB_ALPHA_INNER, "alpha_outer_rad": L.OB_ALPHA_OUTER,
    "beta_rad": L.OB_BETA, "azimuth_rad": L.OB_AZIMUTH,
    "orbital_speed_rad_s": L.OB_ORBITAL_SPEED, "spin_speed_rad_s": L.OB_SPIN_SPEED,
    "vx_inner_a1_m_s": L.OB_SLIP_INNER, "vx_inner_ok_m_s": L.OB_SLIP_INNER + 1,
    "vx_inner_a2_m_s": L.OB_SLIP_INNER + 2, "vy_inner_a1_m_s": L.OB_SLIP_INNER + 3,
    "vy_inner_ok_m_s": L.OB_SLIP_INNER + 4, "vy_inner_a2_m_s": L.OB_SLIP_INNER + 5,
    "vx_outer_a1_m_s": L.OB_SLIP_OUTER, "vx_outer_ok_m_s": L.OB_SLIP_OUTER + 1,
    "vx_outer_a2_m_s": L.OB_SLIP_OUTER + 2, "vy_outer_a1_m_s": L.OB_SLIP_OUTER + 3,
    "vy_outer_ok_m_s": L.OB_SLIP_OUTER + 4, "vy_outer_a2_m_s": L.OB_SLIP_OUTER + 5,
    "rolling_centres_inner": L.OB_CENTRES_INNER, "rolling_centres_outer": L.OB_CENTRES_OUTER,
    "a_inner_m": L.OB_ELLIPSE_INNER, "b_inner_m": L.OB_ELLIPSE_INNER + 1,
    "pmax_inner_pa": L.OB_ELLIPSE_INNER + 2, "a_outer_m": L.OB_ELLIPSE_OUTER,
    "b_outer_m": L.OB_ELLIPSE_OUTER + 1, "pmax_outer_pa": L.OB_ELLIPSE_OUTER + 2,
    "pit_angle_inner_rad": L.OB_PIT_ANGLE_INNER, "pit_angle_outer_rad": L.OB_PIT_ANGLE_OUTER,
}


@dataclass(frozen=True)
class SimulationResult:
    """Result of one run.

    Attributes
    ----------
    status : Status
        How the integration ended (``status.name``: ``SUCCESS``, ``STEP_UNDERFLOW``,
        ``NONFINITE``, ``MAX_STEPS``).
    message : str
        Human-readable status.
    time_s : ndarray
        Sample times after settling [s].
    observed : ndarray, shape (n_samples, n_observed)
        Observed quantities (layout: ``O_*``/``OB_*`` of :mod:`simcore.kernels.layout`); NaN
        rows where the run stopped early.
    balls : int
        Number of balls.
    steps, rejected_steps, rhs_evals : int
        Integrator counters.
    wall_s : float
        Wall time of the integration [s], compilation excluded.
    compile_s : float
        Wall time of the warm-up that compiles the kernels (about 0 once compiled) [s].
    simulated_s : float
        Simulated time [s], settling included.
    quasistatic : QuasiStaticResult
        The starting equilibrium.
    events : ndarray, shape (n_events, EVENT_SIZE)
        Defect contacts over the whole run, settling included (columns EVENT_*: entry, exit,
        race, peak load, peak time); a contact still open at the end is closed there.
    events_lost : int
        Defect contacts that did not fit in the log (0 unless the log was too small).
    settle_s : float
        Settling time [s].
    final_state : ndarray
        State vector at the last accepted step (layout ``S_*`` of :mod:`simcore.kernels.layout`).
    params : ndarray
        The parameter vector used.
    channels : tuple of str
        The recorded housing channels (``CHANNEL_NAMES``), in the order asked for; the others'
        columns of ``observed`` are NaN.
    speed_profile : SpeedProfile or None
        The inner ring's prescribed speed (None: constant at the operating point's speed).
    duration_s : float
        Recorded time after settling asked for [s] (the profile's record length).
    method : str
        The integration method that ran (``simcore.integrator.METHODS``; the chosen one for
        ``"auto"``).
    method_choice : MethodChoice or None
        For ``method="auto"``: the choice and the spectrum it was made from
        (:func:`simcore.method_selection.select_method`); None otherwise.
    jacobian_evals : int
        Jacobian-block evaluations (0 for the explicit methods).
    error_share : ndarray or None
        ``"ros34pw2"``: each state's share of the squared scaled error over the attempted steps
        [-] (:attr:`simcore.integrator.IntegrationResult.error_share`); None otherwise.
    """

    status: Status
    message: str
    time_s: np.ndarray
    observed: np.ndarray
    balls: int
    steps: int
    rejected_steps: int
    rhs_evals: int
    wall_s: float
    simulated_s: float
    compile_s: float
    quasistatic: QuasiStaticResult
    events: np.ndarray
    events_lost: int
    settle_s: float
    final_state: np.ndarray = field(repr=False)
    params: np.ndarray = field(repr=False)
    channels: tuple[str, ...] = CHANNEL_NAMES
    speed_profile: SpeedProfile | None = None
    duration_s: float = math.nan
    method: str = DEFAULT_METHOD
    method_choice: MethodChoice | None = field(default=None, repr=False)
    jacobian_evals: int = 0
    error_share: np.ndarray | None = field(default=None, repr=False)

    @property
    def shaft_angle_rad(self) -> np.ndarray:
        """The inner ring's (shaft's) rotation angle at the samples, unwrapped [rad]: the
        integrated state ``S_RING_ANGLE`` (0 at t = 0), whose derivative is the prescribed
        Ω(t)."""
        return self.observed[:, L.O_RING_ANGLE]

    def shaft_speed_rad_s(self) -> np.ndarray:
        """The prescribed Ω(t) at the samples [rad/s], from the profile's closed form."""
        profile = self.speed_profile
        if profile is None:
            return np.full(self.time_s.shape, math.nan)
        tau = self.time_s - self.settle_s
        return profile.speed_rpm_at(tau, self.duration_s) * 2.0 * math.pi / 60.0

    def keyphasor_s(self) -> np.ndarray:
        """Once-per-revolution tacho pulse times [s]: where the shaft angle crosses a multiple
        of 2π inside the record (:func:`keyphasor_times`)."""
        return keyphasor_times(self.time_s, self.shaft_angle_rad)

    def ball(self, index: int, name: str) -> np.ndarray:
        """Time series of a per-ball quantity (``BALL_FIELDS`` key) of ball ``index`` (from 0)."""
        return self.observed[:, L.O_BALLS + L.OB_STRIDE * index + BALL_FIELDS[name]]

    def channel(self, name: str) -> np.ndarray:
        """Anti-aliased housing channel (``CHANNEL_NAMES``); InputError for one that was not
        recorded."""
        if name not in self.channels:
            what = "was not recorded" if name in CHANNEL_NAMES else "is not a housing channel"
            raise InputError(f"channel {name!r} {what} (recorded in this run: "
                             f"{', '.join(self.channels) or 'none'})")
        return self.observed[:, L.O_CHANNELS + CHANNEL_NAMES.index(name)]

    @property
    def rtf(self) -> float:
        """Real-time factor: simulated seconds per wall-clock second [-]."""
        return self.simulated_s / self.wall_s if self.wall_s > 0 else math.inf


def simulate(bearing: Bearing, operating: OperatingPoint, *, duration_s: float,
             settle_s: float, fs_hz: float, options: ModelOptions | None = None,
             rtol: float = DEFAULT_RTOL, atol_scale: float | None = None,
             max_steps: int = 50_000_000, ball_defect: BallDefect | None = None,
             race_spall: RaceSpall | None = None,
             quasistatic: QuasiStaticResult | None = None,
             channels: Sequence[str] = CHANNEL_NAMES,
             speed_profile: SpeedProfile | None = None,
             method: str = DEFAULT_METHOD) -> SimulationResult:
    """Integrate the dynamic model and sample it after settling.

    Parameters
    ----------
    bearing : Bearing
    operating : OperatingPoint
    duration_s : float
        Recorded time after settling [s].
    settle_s : float
        Start-up time discarded before recording [s].
    fs_hz : float
        Output sample rate [Hz]; also sets the anti-alias passband edge (0.4·fs).
    options : ModelOptions, optional
    rtol : float
        Integrator relative tolerance [-].
    atol_scale : float, optional
        Scales :func:`simcore.model.state_tolerances`; defaults to rtol/1e-6 so that rtol and
        atol tighten together.
    max_steps : int
        Step cap.
    ball_defect : BallDefect, optional
        A pit on one ball.
    race_spall : RaceSpall, optional
        A spall on a raceway.
    quasistatic : QuasiStaticResult, optional
        The Jones-Harris solution of this bearing at this operating point under
        ``options.race_control``, when the caller has solved it already (to place a pit, say);
        solved here otherwise. Checked against the operating point.
    channels : sequence of str
        The housing channels to record (``CHANNEL_NAMES``, distinct; all six by default). Only
        these carry anti-alias filter states; :meth:`SimulationResult.channel` refuses the
        others.
    speed_profile : SpeedProfile, optional
        The inner ring's speed Ω(τ), τ = t - settle_s (docs/model.md §2.1); constant at
        ``operating.speed_rpm`` by default. It must start at ``operating.speed_rpm``, the speed
        of the quasi-static start and of the settling time.
    method : str
        One of :data:`SIMULATE_METHODS` (default rk3x): an integrator method, ``"rk3x"``,
        ``"rk3x5"`` (for traction-bound heavy loads), ``"rk23"``, ``"dopri5"`` (the reference)
        or ``"ros34pw2"``, or ``"auto"``, the explicit pair chosen from the spectrum at the start
        (:mod:`simcore.method_selection`).

    Returns
    -------
    SimulationResult
    """
    duration_s = check_number("duration-s", duration_s, low=0.0, low_open=True)
    settle_s = check_number("settle-s", settle_s, low=0.0)
    fs_hz = check_number("fs-hz", fs_hz, low=1000.0, unit="Hz")
    rtol = check_number("rtol", rtol, low=0.0, low_open=True, high=1e-2, high_open=True)
    channel_ids = channel_indices(channels)
    if method not in SIMULATE_METHODS:
        raise InputError(f"method: must be one of {', '.join(SIMULATE_METHODS)} "
                         f"(got {method!r})")
    options = ModelOptions() if options is None else options
    profile = check_speed_profile(speed_profile, operating)
    # The event log's room and merge gap are sized at the run's highest speed.
    fastest = dataclasses.replace(operating, speed_rpm=profile.max_rpm_over(duration_s))
    if quasistatic is None:
        qs = solve_start(bearing, operating, options)
    else:
        qs = check_quasistatic(quasistatic, bearing, operating, options)
    params = build_parameters(bearing, operating, options, fs_hz, qs, ball_defect, race_spall,
                              duration_s=settle_s + duration_s, channels=channel_ids,
                              speed_profile=profile, settle_s=settle_s)
    y0 = initial_state(bearing, operating, params, qs, ball_defect)
    atol = state_tolerances(bearing, rtol / 1e-6 if atol_scale is None else atol_scale,
                            channel_ids)
    # Room for every defect contact: at most one per ball passage or pit passage per race.
    freqs = characteristic_frequencies(bearing, max(fastest.speed_rpm, 1.0))
    rate = 2.0 * (freqs["bpfi_hz"] + freqs["bpfo_hz"] + 2.0 * freqs["bsf_hz"])
    capacity = int((settle_s + duration_s) * rate) + 64
    work = new_work(capacity)
    n_obs = L.observe_size(bearing.geometry.balls)
    t_end = settle_s + duration_s
    choice = None
    if method == AUTO_METHOD:
        choice = select_method(params, y0, atol, rtol, DEFAULT_METHOD)
        method = choice.method
    method_args = {"method": method}
    # Steps end where the prescribed speed's slope jumps (a step across one loses an order).
    breakpoints = sorted({settle_s + tau for tau in profile.kink_times_s(duration_s)
                          if 0.0 < settle_s + tau < t_end})
    if method == "ros34pw2":
        blocks, groups, constant = bearing_stiff_blocks(bearing.geometry.balls,
                                                        len(channel_ids))
        method_args.update(stiff_blocks=blocks, block_groups=groups, constant_blocks=constant)
    # Compile (or load) the kernels on a few microseconds of simulated time first, so that
    # wall_s and the real-time factor measure the simulation, not numba.
    start = time.perf_counter()
    integrate(bearing_rhs, y0, (0.0, 2e-6), rtol=rtol, atol=atol, fs_out_hz=fs_hz,
              params=params, work=work, observe=bearing_observe, n_observe=n_obs,
              post_step=bearing_post_step, **method_args)
    compile_s = time.perf_counter() - start
    reset_work(work)
    start = time.perf_counter()
    res = integrate(bearing_rhs, y0, (0.0, t_end), rtol=rtol, atol=atol, fs_out_hz=fs_hz,
                    params=params, work=work, observe=bearing_observe, n_observe=n_obs,
                    t_out0=settle_s, post_step=bearing_post_step, max_steps=max_steps,
                    breakpoints=breakpoints, **method_args)
    wall = time.perf_counter() - start
    # The grid includes t_end; a record of duration T holds round(T·fs) samples.
    n_samples = int(round(duration_s * fs_hz))
    events = merge_events(read_events(work, float(res.t)), event_merge_gap_s(bearing, fastest))
    return SimulationResult(
        status=res.status, message=res.message, time_s=res.out_t[:n_samples],
        observed=res.out[:n_samples], balls=bearing.geometry.balls, steps=res.steps,
        rejected_steps=res.rejected_steps, rhs_evals=res.rhs_evals, wall_s=wall,
        simulated_s=float(res.t), compile_s=compile_s, quasistatic=qs, events=events,
        events_lost=events_lost(work), settle_s=settle_s, final_state=res.y,
        params=params, channels=tuple(CHANNEL_NAMES[ch] for ch in channel_ids),
        speed_profile=profile, duration_s=duration_s, method=method, method_choice=choice,
        jacobian_evals=res.jacobian_evals, error_share=res.error_share)


def keyphasor_times(time_s: np.ndarray, shaft_angle_rad: np.ndarray) -> np.ndarray:
    """Times [s] at which a non-decreasing shaft angle reaches k·2π (k integer) between the
    first and last finite sample: a once-per-revolution keyphasor at angle 0 (none for a
    shaft at rest).

    Linear interpolation between samples: its angle error is at most α·Δt²/8 for an angular
    acceleration α (1e-7 rad for a 1200 rpm/s run-up at 12 kHz), a time error of that over Ω.
    """
    t = np.asarray(time_s, dtype=float)
    a = np.asarray(shaft_angle_rad, dtype=float)
    ok = np.isfinite(a) & np.isfinite(t)
    t, a = t[ok], a[ok]
    if t.size < 2:
        return np.zeros(0)
    if np.any(np.diff(a) < 0.0):
        raise InputError("keyphasor: the shaft angle must not decrease")
    turns = np.arange(math.floor(a[0] / (2.0 * math.pi)) + 1,
                      math.floor(a[-1] / (2.0 * math.pi)) + 1) * 2.0 * math.pi
    after = np.searchsorted(a, turns, side="left")  # a[after - 1] < turn <= a[after]
    before = after - 1
    share = (turns - a[before]) / (a[after] - a[before])
    return t[before] + share * (t[after] - t[before])


def _unwrapped_rate_hz(time_s: np.ndarray, angle_rad: np.ndarray) -> float:
    """Mean rotation rate from a wrapped angle: slope of a line fit to the unwrapped angle."""
    ok = np.isfinite(angle_rad)
    if ok.sum() < 2:
        return math.nan
    slope = np.polyfit(time_s[ok], np.unwrap(angle_rad[ok]), 1)[0]
    return float(slope / (2.0 * math.pi))


def _stats(values: np.ndarray) -> dict[str, float]:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return {"min": math.nan, "mean": math.nan, "max": math.nan}
    return {"min": float(v.min()), "mean": float(v.mean()), "max": float(v.max())}


def _mean_deg(values: np.ndarray, mask: np.ndarray) -> float:
    v = values[mask & np.isfinite(values)]
    return float(np.degrees(v.mean())) if v.size else math.nan


def summarise(result: SimulationResult, bearing: Bearing, operating: OperatingPoint, *,
              strike_min_dip_fraction: float = STRIKE_MIN_DIP_FRACTION) -> dict:
    """Summary of a run: measured frequencies, ball 1's angles and loads, strikes, and the cost.

    ``speed_rpm`` is the record's mean inner-ring speed (the profile's time average),
    ``speed_rpm_start`` and ``speed_rpm_end`` its speed at the record's ends; ``keyphasor_s`` the
    once-per-revolution tacho pulse times (:meth:`SimulationResult.keyphasor_s`).
    ``cage_hz`` comes from the cage's rotation angle, ``cage_slip_pct`` compares it with the
    kinematic FTF at the nominal contact angle and the mean speed (``kinematic_ftf_hz``,
    :func:`cage_slip_pct`),
    ``ball_spin_hz`` from ball 1's spin
    speed about its own axis in its orbiting frame (the paper's ball spin, Eq. 1).
    ``strikes_*`` count the recorded defect contacts whose load dip reaches
    ``strike_min_dip_fraction`` [-] of the intact load, ``grazes_*`` the others.
    """
    t = result.time_s
    cage_hz = _unwrapped_rate_hz(t, result.observed[:, L.O_CAGE_ANGLE])
    spin = result.ball(0, "spin_speed_rad_s")
    load_i = result.ball(0, "load_inner_n")
    load_o = result.ball(0, "load_outer_n")
    in_inner = load_i > 0
    in_outer = load_o > 0
    qs = result.quasistatic
    profile = check_speed_profile(result.speed_profile, operating)
    record_s = result.duration_s
    speed_rpm = profile.mean_rpm_over(record_s)
    ftf_hz = characteristic_frequencies(bearing, speed_rpm)["ftf_hz"]
    summary = {
        "status": result.status.name,
        "message": result.message,
        "bearing": bearing.name,
        "speed_rpm": speed_rpm,
        "speed_rpm_start": float(profile.speed_rpm_at(0.0, record_s)),
        "speed_rpm_end": float(profile.speed_rpm_at(record_s, record_s)),
        "speed_profile": profile.kind,
        "axial_load_n": operating.axial_load_n,
        "radial_load_n": operating.radial_load_n,
        "contact_angle_deg": bearing.geometry.contact_angle_deg,
        "samples": int(t.size),
        "fs_hz": float(1.0 / (t[1] - t[0])) if t.size > 1 else math.nan,
        "cage_hz": cage_hz,
        "kinematic_ftf_hz": ftf_hz,
        "cage_slip_pct": cage_slip_pct(cage_hz, ftf_hz),
        "ball_spin_hz": float(np.nanmean(spin) / (2 * math.pi)),
        "alpha_inner_deg": _mean_deg(result.ball(0, "alpha_inner_rad"), in_inner),
        "alpha_outer_deg": _mean_deg(result.ball(0, "alpha_outer_rad"), in_outer),
        "beta_deg": _mean_deg(result.ball(0, "beta_rad"), np.ones_like(in_inner)),
        "load_inner_n": _stats(load_i),
        "load_outer_n": _stats(load_o),
        "strikes_inner": strike_count(result, "inner", strike_min_dip_fraction),
        "strikes_outer": strike_count(result, "outer", strike_min_dip_fraction),
        "grazes_inner": (strike_count(result, "inner", 0.0)
                         - strike_count(result, "inner", strike_min_dip_fraction)),
        "grazes_outer": (strike_count(result, "outer", 0.0)
                         - strike_count(result, "outer", strike_min_dip_fraction)),
        "strike_min_dip_fraction": strike_min_dip_fraction,
        "strikes_lost": result.events_lost,
        "keyphasor_s": [float(v) for v in result.keyphasor_s()],
        "quasistatic": {
            "cage_hz": float(np.mean(qs.kinematics.orbital_speed_rad_s) / (2 * math.pi)),
            "ball_spin_hz": float(qs.kinematics.spin_speed_rad_s[-1] / (2 * math.pi)),
        },
        "method": result.method,
        "steps": result.steps,
        "rejected_steps": result.rejected_steps,
        "rhs_evals": result.rhs_evals,
        "simulated_s": result.simulated_s,
        "wall_s": result.wall_s,
        "compile_s": result.compile_s,
        "rtf": result.rtf,
    }
    return summary


def cage_slip_pct(cage_hz: float, ftf_hz: float) -> float:
    """Cage slip 100·(1 - f_cage/FTF) [%] against the kinematic FTF of the bearing's nominal
    (free) contact angle (:func:`simcore.kinematics.characteristic_frequencies`): positive when
    the cage lags pure rolling; NaN without a shaft speed."""
    return 100.0 * (1.0 - cage_hz / ftf_hz) if ftf_hz > 0.0 else math.nan


def event_merge_gap_s(bearing: Bearing, operating: OperatingPoint) -> float:
    """Gap below which two defect contacts on one race are one strike [s].

    A lightly loaded ball can lose and regain the race while the defect passes (the contact
    flickers); genuine strikes on one race recur no faster than once per ball passage (spalls)
    or once per spin period (a pit). A fifth of the shorter of 1/BPFI and 1/(2·BSF) separates
    the two with a wide margin.
    """
    f = characteristic_frequencies(bearing, max(operating.speed_rpm, 1.0))
    return 0.2 * min(1.0 / f["bpfi_hz"], 1.0 / (2.0 * f["bsf_hz"]))


def recorded_events(result: SimulationResult) -> np.ndarray:
    """Defect contacts that start inside the recorded window (after settling)."""
    ev = result.events
    return ev[ev[:, L.EVENT_ENTRY] >= result.settle_s] if ev.size else ev


def strike_count(result: SimulationResult, race: str,
                 min_dip_fraction: float = STRIKE_MIN_DIP_FRACTION) -> int:
    """Strikes on ``race`` ("inner" or "outer") in the recorded window: defect contacts whose
    load dip reaches ``min_dip_fraction`` [-] of the intact contact's load (0 counts every
    defect contact, grazes included)."""
    code = L.RACE_INNER if race == "inner" else L.RACE_OUTER
    ev = recorded_events(result)
    if not ev.size:
        return 0
    counted = (ev[:, L.EVENT_RACE] == code) & (ev[:, L.EVENT_DIP_FRACTION] >= min_dip_fraction)
    return int(np.sum(counted))


def event_columns(result: SimulationResult,
                  strike_min_dip_fraction: float = STRIKE_MIN_DIP_FRACTION
                  ) -> dict[str, np.ndarray]:
    """The recorded defect contacts as named columns (the strike ground truth); ``struck``
    says whether the event counts as a strike (see :func:`strike_count`)."""
    ev = recorded_events(result)
    if not ev.size:
        ev = np.zeros((0, L.EVENT_SIZE))
    return {
        "entry_s": ev[:, L.EVENT_ENTRY], "exit_s": ev[:, L.EVENT_EXIT],
        "race": np.where(ev[:, L.EVENT_RACE] == L.RACE_INNER, "inner", "outer"),
        "peak_load_n": ev[:, L.EVENT_PEAK_LOAD], "peak_time_s": ev[:, L.EVENT_PEAK_TIME],
        "load_dip_n": ev[:, L.EVENT_LOAD_DIP], "load_dip_fraction": ev[:, L.EVENT_DIP_FRACTION],
        "struck": ev[:, L.EVENT_DIP_FRACTION] >= strike_min_dip_fraction,
    }


def signal_columns(result: SimulationResult) -> dict[str, np.ndarray]:
    """Named columns of ``signals.parquet`` (float64): the recorded housing channels only."""
    cols: dict[str, np.ndarray] = {"time_s": result.time_s}
    for name in result.channels:
        cols[channel_column(name)] = result.channel(name)
    cols["cage_speed_rad_s"] = result.observed[:, L.O_CAGE_SPEED]
    cols["cage_angle_rad"] = result.observed[:, L.O_CAGE_ANGLE]
    cols["ring_angle_rad"] = result.observed[:, L.O_RING_ANGLE]
    cols["shaft_angle_rad"] = result.shaft_angle_rad  # the same: the tacho's name for it
    cols["shaft_speed_rad_s"] = result.shaft_speed_rad_s()
    for k, axis in enumerate("xyz"):
        cols[f"ring_{axis}_m"] = result.observed[:, L.O_RING_POS + k]
    for j in range(result.balls):
        for name in BALL_FIELDS:
            cols[f"ball{j + 1:02d}_{name}"] = result.ball(j, name)
    return cols


def write_outputs(result: SimulationResult, summary: dict, out_dir: str | os.PathLike) -> None:
    """Write ``signals.parquet`` and ``summary.json`` into out_dir, each atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    table = pa.table({k: pa.array(v, type=pa.float64()) for k, v in
                      signal_columns(result).items()})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression="zstd")
    atomic_write_bytes(out / "signals.parquet", sink.getvalue().to_pybytes())
    events = event_columns(result, summary.get("strike_min_dip_fraction",
                                               STRIKE_MIN_DIP_FRACTION))
    event_table = pa.table({k: pa.array(v) for k, v in events.items()})
    sink = pa.BufferOutputStream()
    pq.write_table(event_table, sink, compression="zstd")
    atomic_write_bytes(out / "events.parquet", sink.getvalue().to_pybytes())
    text = json.dumps(summary, indent=2, allow_nan=True) + "\n"
    atomic_write_bytes(out / "summary.json", text.encode())


def at_azimuth(result: SimulationResult, ball: int, name: str, azimuth_deg: float,
               half_width_deg: float = 2.0, statistic: str = "mean") -> float:
    """Mean of a per-ball quantity over the samples where that ball passes an orbital position.

    Parameters
    ----------
    result : SimulationResult
    ball : int
        Ball index, from 0.
    name : str
        A ``BALL_FIELDS`` key.
    azimuth_deg : float
        Orbital position [deg] (the paper's θ_b1: 180° most loaded, 360° least, under radial
        load).
    half_width_deg : float
        Window half-width [deg].
    statistic : {"mean", "median"}
        The median suits integer-valued series such as rolling-centre counts.

    Returns
    -------
    float
        NaN if the ball never passes there in the record.
    """
    psi = np.degrees(result.ball(ball, "azimuth_rad"))
    offset = (psi - azimuth_deg + 180.0) % 360.0 - 180.0
    mask = np.abs(offset) <= half_width_deg
    values = result.ball(ball, name)[mask]
    if not values.size:
        return math.nan
    return float(np.median(values) if statistic == "median" else np.mean(values))
