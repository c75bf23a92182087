"""The prescribed inner-ring speed Ω(t) (docs/model.md §2.1): constant runs unchanged bit for bit,
the ring angle against the closed-form integral of Ω, the kernel against the profile's NumPy
form, the input checks, the CLI's --speed-profile, and the issue's acceptance: an OR spall
during a 600 -> 1800 rpm run-up strikes at the integral of BPFO(t), and the envelope order
spectrum of the keyphasor shows the BPFO order line."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from simcore.apps.cli import main
from simcore.bearing import load_bearing
from simcore.cwru import CWRU_FAULT_DEPTH_M, INCH_M
from simcore.defects import RaceSpall
from simcore.envelope.order import envelope_order_spectrum, shaft_angle_from_pulses
from simcore.errors import InputError
from simcore.kernels import layout as L
from simcore.kernels.speed import ring_speed
from simcore.kinematics import characteristic_frequencies
from simcore.model import ModelOptions, OperatingPoint, SpeedProfile, build_parameters
from simcore.quasistatic import solve_quasistatic
from simcore.simulate import event_columns, keyphasor_times, simulate, summarise

RPM = math.pi / 30.0

# ---------------------------------------------------------------------------------------------
# 1. A constant speed is today's model, bit for bit
# ---------------------------------------------------------------------------------------------
CWRU_JITTER = ModelOptions(traction_saturation_speed_m_s=0.1, gravity_m_s2=9.80665,
                           ball_grade="G16", drag_fluctuation=0.5, drag_correlation_s=0.002)
SPALL_007 = 0.007 * INCH_M


def _digest(res):
    h = hashlib.sha256()
    for a in (res.observed, res.final_state, res.events, res.time_s):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest(), res.steps, res.rhs_evals


def _constant_run(case, **kwargs):
    if case == "niu_dry":
        return simulate(load_bearing("niu2017"), OperatingPoint(5000.0, 1000.0, 2000.0),
                        duration_s=0.003, settle_s=0.001, fs_hz=20000.0,
                        options=ModelOptions(lubricant=False), **kwargs)
    race = "outer" if case == "6205_or" else "inner"
    return simulate(load_bearing("cwru_6205_de"), OperatingPoint(1797.0, 0.0, 400.0),
                    duration_s=0.004, settle_s=0.002, fs_hz=12000.0, options=CWRU_JITTER,
                    race_spall=RaceSpall(race, 180.0, SPALL_007, SPALL_007, CWRU_FAULT_DEPTH_M),
                    **kwargs)


@pytest.mark.parametrize("case", ["6205_or", "6205_ir", "niu_dry"])
def test_an_explicit_constant_profile_is_the_default_bit_for_bit(case):
    """The 6205 with the CWRU presets' lubricant, jitter and gravity and an OR or IR spall, and
    niu2017 dry with its land-guided cage: an explicit constant SpeedProfile gives states,
    observations and strike log equal bit for bit to the default run. (That the constant path
    equals the model before speed profiles was shown once, with digests of these runs on the
    commit before and after, on one machine: stored float digests are the code's own output
    and depend on the CPU numba compiles for, so they are not a test here.)"""
    rpm = 5000.0 if case == "niu_dry" else 1797.0
    default = _digest(_constant_run(case))
    explicit = _digest(_constant_run(case, speed_profile=SpeedProfile("constant",
                                                                      speed_rpm=rpm)))
    assert explicit == default


# ---------------------------------------------------------------------------------------------
# 2. The kernel's Ω(t) against the profile's NumPy form; the ring angle against ∫Ω
# ---------------------------------------------------------------------------------------------
def _params(profile, settle_s, duration_s):
    b = load_bearing("cwru_6205_de")
    op = OperatingPoint(profile.initial_rpm, 0.0, 400.0)
    qs = solve_quasistatic(b, op.speed_rpm, 0.0, 400.0)
    return build_parameters(b, op, ModelOptions(), 12000.0, qs, duration_s=settle_s + duration_s,
                            speed_profile=profile, settle_s=settle_s)


@pytest.mark.parametrize("profile", [
    SpeedProfile("constant", speed_rpm=1797.0),
    SpeedProfile("ramp", start_rpm=600.0, end_rpm=1800.0),
    SpeedProfile("ramp", start_rpm=1800.0, end_rpm=0.0),
    SpeedProfile("sine", mean_rpm=1500.0, amplitude_rpm=300.0, frequency_hz=7.0),
    SpeedProfile("samples", times_s=tuple(np.sort(np.random.default_rng(1).uniform(0, 0.4, 97))),
                 speeds_rpm=tuple(np.random.default_rng(2).uniform(0, 3000, 97))),
    SpeedProfile("samples", times_s=(0.1,), speeds_rpm=(1200.0,)),
])
def test_kernel_speed_matches_the_profile(profile):
    """ring_speed(t, p) equals SpeedProfile.speed_rpm_at over settling, the record and beyond
    (binary search through 97 samples against numpy.interp) to 1e-13."""
    settle, record = 0.05, 0.3
    p = _params(profile, settle, record)
    t = np.linspace(0.0, settle + record + 0.1, 2001)
    got = np.array([ring_speed(ti, p) for ti in t])
    want = profile.speed_rpm_at(t - settle, record) * RPM
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-12)
    assert ring_speed(0.0, p) == p[L.P_SHAFT_SPEED]


#: Largest error of the integrated ring angle against the closed-form ∫Ω [rad]. The angle's
#: derivative is Ω(t) itself, and the steps end where dΩ/dt jumps (the profile's start:
#: SpeedProfile.kink_times_s, the integrator's breakpoints), so every step integrates a smooth
#: Ω: a ramp's quadratic angle exactly, to rounding (rk23's weights integrate polynomials of
#: degree 2, the default rk3x's of degree 3, Dormand-Prince's of degree 4), a sine to the
#: weights' error, summed over the record's N steps, at most rk23's N·h⁴·max|d³Ω/dt³|·
#: |1/4 - Σ b_i·c_i³|/6 = 3500·(8.6e-6 s)⁴·(1.1e9 rad/s⁴)·0.0208/6 ≈ 7e-11 rad (rk3x's and
#: Dormand-Prince's weights are exact for cubics, so theirs is smaller still). Without the
#: breakpoint the step across the kink erred by up to h²·ΔΩ'/32 (2e-8 rad for the sine).
ANGLE_ATOL = 1e-10


@pytest.mark.parametrize("profile", [
    SpeedProfile("ramp", start_rpm=1797.0, end_rpm=2100.0),
    SpeedProfile("sine", mean_rpm=1797.0, amplitude_rpm=200.0, frequency_hz=60.0),
])
def test_ring_angle_is_the_integral_of_the_speed(profile):
    b = load_bearing("cwru_6205_de")
    settle, record = 0.005, 0.03
    r = simulate(b, OperatingPoint(profile.initial_rpm, 0.0, 400.0), duration_s=record,
                 settle_s=settle, fs_hz=12000.0, speed_profile=profile,
                 channels=("housing_z_accel",))
    assert r.status.name == "SUCCESS"
    w0 = profile.initial_rpm * RPM
    tau = r.time_s - settle
    if profile.kind == "ramp":
        alpha = (profile.end_rpm - profile.start_rpm) * RPM / record
        exact = w0 * r.time_s + 0.5 * alpha * tau**2
    else:
        wf = 2 * math.pi * profile.frequency_hz
        exact = w0 * r.time_s + profile.amplitude_rpm * RPM * (1.0 - np.cos(wf * tau)) / wf
    err = np.max(np.abs(r.shaft_angle_rad - exact))
    assert err <= ANGLE_ATOL, err
    # The keyphasor: one pulse per turn, where the exact angle is a multiple of 2π.
    pulses = r.keyphasor_s()
    turns = np.interp(pulses, r.time_s, exact) / (2 * math.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-6)
    assert np.all(np.diff(np.round(turns)) == 1)
    np.testing.assert_allclose(r.shaft_speed_rad_s(), profile.speed_rpm_at(tau, record) * RPM)


def test_keyphasor_times_of_closed_forms():
    """θ = 2π(3t + t²) sampled at 1 kHz: pulses where 3t + t² = 1..4, within the linear
    interpolation's bound α·Δt²/8 over Ω (8e-8 s here); a shaft at rest, or one that stops
    after 2.5 turns, gives no pulse beyond its last turn; a decreasing angle is refused."""
    t = np.linspace(0.0, 1.0, 1001)
    turns = 3 * t + t**2
    pulses = keyphasor_times(t, 2 * math.pi * turns)
    want = (-3 + np.sqrt(9 + 4 * np.arange(1, 5))) / 2
    np.testing.assert_allclose(pulses, want, atol=2 * math.pi * 2 * 1e-6 / 8 / (2 * math.pi * 3))
    assert keyphasor_times(t, np.zeros_like(t)).size == 0
    np.testing.assert_allclose(keyphasor_times(t, 2 * math.pi * np.minimum(turns, 2.5)), want[:2],
                               atol=1e-6)
    with pytest.raises(InputError, match="must not decrease"):
        keyphasor_times(t, -turns)


# ---------------------------------------------------------------------------------------------
# 3. Input checks
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    ({"kind": "spline"}, "kind: must be one of constant, ramp, sine, samples"),
    ({"kind": "ramp", "start_rpm": 600.0}, "end_rpm: required for kind 'ramp'"),
    ({"kind": "ramp", "start_rpm": -1.0, "end_rpm": 5.0}, "start_rpm"),
    ({"kind": "constant", "speed_rpm": 5.0, "end_rpm": 1.0}, "end_rpm: not a field"),
    ({"kind": "sine", "mean_rpm": 100.0, "amplitude_rpm": 200.0, "frequency_hz": 1.0},
     "amplitude_rpm: must be <= mean_rpm"),
    ({"kind": "sine", "mean_rpm": 100.0, "amplitude_rpm": 20.0, "frequency_hz": 0.0},
     "frequency_hz"),
    ({"kind": "samples", "times_s": (0.0, 0.0), "speeds_rpm": (1.0, 2.0)}, "strictly increasing"),
    ({"kind": "samples", "times_s": (0.0, 1.0), "speeds_rpm": (1.0,)}, "as many values"),
    ({"kind": "samples", "times_s": (0.0, 1.0), "speeds_rpm": (1.0, -2.0)}, "speeds_rpm"),
])
def test_bad_profiles_are_refused(kwargs, match):
    with pytest.raises(InputError, match=match):
        SpeedProfile(**kwargs)


def test_profile_must_start_at_the_operating_speed():
    b = load_bearing("cwru_6205_de")
    with pytest.raises(InputError, match="starts at 600 rpm.*1797"):
        simulate(b, OperatingPoint(1797.0, 0.0, 400.0), duration_s=0.01, settle_s=0.0,
                 fs_hz=12000.0, speed_profile=SpeedProfile("ramp", start_rpm=600.0,
                                                           end_rpm=900.0))


def test_profile_means_and_csv(tmp_path):
    ramp = SpeedProfile("ramp", start_rpm=600.0, end_rpm=1800.0)
    assert ramp.mean_rpm_over(2.0) == 1200.0
    sine = SpeedProfile("sine", mean_rpm=1000.0, amplitude_rpm=100.0, frequency_hz=2.0)
    assert sine.mean_rpm_over(0.125) == pytest.approx(1000.0 + 100.0 / (0.5 * math.pi))
    path = tmp_path / "speed.csv"
    path.write_text("time_s,speed_rpm\n# a run-up\n0,600\n1.0,1800\n3,1800\n")
    samples = SpeedProfile.from_csv(path)
    assert samples.times_s == (0.0, 1.0, 3.0) and samples.initial_rpm == 600.0
    assert samples.mean_rpm_over(2.0) == pytest.approx((1200.0 + 1800.0) / 2)
    path.write_text("time,rpm\n0,600\n")
    with pytest.raises(InputError, match="header time_s,speed_rpm"):
        SpeedProfile.from_csv(path)


# ---------------------------------------------------------------------------------------------
# 4. The CLI
# ---------------------------------------------------------------------------------------------
_CLI = ["simulate", "--bearing", "cwru_6205_de", "--axial-load-n", "0", "--radial-load-n",
        "400", "--duration-s", "0.004", "--settle-s", "0.001", "--fs-hz", "12000"]


@pytest.mark.parametrize("spec", ["ramp:600", "ramp:a:b", "sine:100:200:5", "cubic:1:2",
                                  "file:/nonexistent/speed.csv", "ramp:600:inf", "file:"])
def test_bad_speed_profile_spec_is_one_line_exit_2(capsys, tmp_path, spec):
    out = tmp_path / "out"
    assert main([*_CLI, "--speed-profile", spec, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--speed-profile" in err
    assert "ramp:START_RPM:END_RPM" in err and "file:PATH" in err
    assert not out.exists()


def test_speed_rpm_and_profile_are_exclusive(capsys, tmp_path):
    assert main([*_CLI, "--speed-rpm", "600", "--speed-profile", "ramp:600:900", "--out",
                 str(tmp_path / "o")]) == 2
    assert "exactly one" in capsys.readouterr().err


def test_cli_ramp_summary(capsys, tmp_path):
    out = tmp_path / "out"
    assert main([*_CLI, "--speed-profile", "ramp:1500:1900", "--out", str(out), "--json"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["speed_rpm"] == 1700.0
    assert (summary["speed_rpm_start"], summary["speed_rpm_end"]) == (1500.0, 1900.0)
    assert summary["speed_profile"] == "ramp"
    assert isinstance(summary["keyphasor_s"], list)


# ---------------------------------------------------------------------------------------------
# 5. Acceptance (issue 14): an OR spall during a 600 -> 1800 rpm run-up
# ---------------------------------------------------------------------------------------------
#: The run-up: 2 s recorded at 12 kHz after 0.05 s settled at 600 rpm (40 shaft revolutions:
#: the order spectrum's lines are 0.025 apart, 0.7% of BPFO's 3.585). About 25 s on one core.
RUNUP = SpeedProfile("ramp", start_rpm=600.0, end_rpm=1800.0)
RUNUP_RECORD_S = 2.0
RUNUP_SETTLE_S = 0.05
#: Criterion of the strike times: with θ(t) = ∫Ω the closed-form shaft angle and m = BPFO/f_shaft
#: the kinematic multiplier (simcore.kinematics), ball passages over a fixed outer-race spall
#: come at equal steps of m·θ/2π, so the k-th strike after the first satisfies
#: N_k = m·(θ(t_k) - θ(t_0))/2π = k; every k >= 1 must hold |N_k - k| <= 1% of k (entry times
#: of the struck contacts). Measured: at most 0.046% (|N_k - k| <= 0.055, the cage's slip), 142
#: passages.
STRIKE_RTOL = 0.01
#: The envelope order spectrum's largest line within ±50% of m is within 0.5% of m (issue 14's
#: acceptance; the grid's half spacing, 0.0125 of 3.585, is 0.35%). Measured -0.27% (the
#: nearest line of the 0.025-order grid), 9.8e3 times the median of orders 1-10.
ORDER_RTOL = 0.005


@pytest.fixture(scope="module")
def runup():
    b = load_bearing("cwru_6205_de")
    spall = RaceSpall("outer", 180.0, SPALL_007, SPALL_007, CWRU_FAULT_DEPTH_M)  # OR007@6
    op = OperatingPoint(600.0, 0.0, 400.0)
    r = simulate(b, op, duration_s=RUNUP_RECORD_S, settle_s=RUNUP_SETTLE_S, fs_hz=12000.0,
                 options=ModelOptions(traction_saturation_speed_m_s=0.1), race_spall=spall,
                 speed_profile=RUNUP, channels=("housing_z_accel",))
    assert r.status.name == "SUCCESS", r.message
    return b, op, r


def _runup_angle(t):
    w0 = RUNUP.start_rpm * RPM
    alpha = (RUNUP.end_rpm - RUNUP.start_rpm) * RPM / RUNUP_RECORD_S
    tau = np.maximum(np.asarray(t) - RUNUP_SETTLE_S, 0.0)
    return w0 * np.asarray(t) + 0.5 * alpha * tau**2


def test_runup_strikes_follow_the_integral_of_bpfo(runup):
    b, op, r = runup
    m = characteristic_frequencies(b, 60.0)["bpfo_hz"]  # BPFO per shaft Hz
    ev = event_columns(r)
    t_k = ev["entry_s"][(ev["race"] == "outer") & ev["struck"]]
    k = np.arange(t_k.size)
    n_k = m * (_runup_angle(t_k) - _runup_angle(t_k[0])) / (2 * math.pi)
    rel = np.abs(n_k[1:] - k[1:]) / k[1:]
    print(f"{t_k.size} strikes, worst |N_k - k|/k {rel.max():.2e}, "
          f"|N_k - k| <= {np.abs(n_k - k).max():.3f}")
    # Every passage is a strike: the count over the record is BPFO's integral, to one.
    assert abs(t_k.size - m * (_runup_angle(r.time_s[-1]) - _runup_angle(r.time_s[0]))
               / (2 * math.pi)) <= 1.0
    assert np.all(rel <= STRIKE_RTOL), rel.max()
    # The criterion discriminates: the same strikes against BPFO at the mean speed miss by far.
    n_const = m * RUNUP.mean_rpm_over(RUNUP_RECORD_S) / 60.0 * (t_k - t_k[0])
    assert np.max(np.abs(n_const[1:] - k[1:]) / k[1:]) > 10 * STRIKE_RTOL
    summary = summarise(r, b, op)
    assert (summary["speed_rpm"], summary["speed_rpm_start"], summary["speed_rpm_end"]) == (
        1200.0, 600.0, 1800.0)
    assert summary["strikes_outer"] == t_k.size


def test_runup_envelope_order_spectrum_shows_bpfo(runup):
    b, _, r = runup
    m = characteristic_frequencies(b, 60.0)["bpfo_hz"]
    # The shaft angle from the tacho's keyphasor pulses, as a measurement would have it.
    pulses = r.keyphasor_s()
    assert pulses.size == 40
    np.testing.assert_allclose(_runup_angle(pulses) / (2 * math.pi),
                               np.arange(1, pulses.size + 1), atol=1e-6)
    angle = shaft_angle_from_pulses(pulses, r.time_s)
    orders, amp = envelope_order_spectrum(r.channel("housing_z_accel"), 12000.0, angle,
                                          band_hz=(2000.0, 4500.0))
    near = (orders > 0.5 * m) & (orders < 1.5 * m)
    peak = orders[near][np.argmax(amp[near])]
    floor = np.median(amp[(orders > 1.0) & (orders < 10.0)])
    print(f"order line {peak:.4f} against {m:.4f} ({peak / m - 1:+.2%}), "
          f"{amp[near].max() / floor:.0f} x the median")
    assert abs(peak / m - 1.0) <= ORDER_RTOL
    assert amp[near].max() > 20.0 * floor
    # And from a dataset's tacho channel: the shaft angle wrapped to [0, 2π) and stored as
    # float32 (datagen.tacho), unwrapped again as the baselines read it.
    from datagen.tacho import tacho_signal, unwrapped_angle

    stored = np.asarray(tacho_signal(r.shaft_angle_rad), dtype=np.float32)
    orders, amp = envelope_order_spectrum(r.channel("housing_z_accel"), 12000.0,
                                          unwrapped_angle(stored), band_hz=(2000.0, 4500.0))
    near = (orders > 0.5 * m) & (orders < 1.5 * m)
    assert abs(orders[near][np.argmax(amp[near])] / m - 1.0) <= ORDER_RTOL


def _windowed_cage_slip_pct(r, ftf_per_shaft_hz, window_s=0.1):
    """Cage slip 100·(1 - f_cage/(FTF per shaft Hz · f_shaft)) [%] over consecutive windows,
    both rates from angle increments (the cage's observed angle, the ring's integrated angle),
    with each window's mean shaft speed [Hz] and absolute lag f_FTF - f_cage [Hz]."""
    t = r.time_s
    cage = np.unwrap(r.observed[:, L.O_CAGE_ANGLE])
    shaft = r.shaft_angle_rad
    n = int(round(window_s / (t[1] - t[0])))
    rows = []
    for s in range(0, t.size - n, n):
        e = s + n
        f_cage = (cage[e] - cage[s]) / (t[e] - t[s]) / (2 * math.pi)
        f_shaft = (shaft[e] - shaft[s]) / (t[e] - t[s]) / (2 * math.pi)
        ftf = ftf_per_shaft_hz * f_shaft
        rows.append((f_shaft, 100.0 * (1.0 - f_cage / ftf), ftf - f_cage))
    return np.array(rows)


def test_runup_cage_lags_behind_its_steady_slip(runup):
    """During the run-up the cage, accelerated through the balls' traction, lags: its slip
    exceeds the steady slip at constant speed. Measured (0.1 s windows): steady slip -0.048% at
    600 and 1200 rpm and -0.046% at 1800 rpm (the cage a little faster than the nominal-angle
    FTF); during the 10 Hz/s run-up -0.028% at 630 rpm rising to -0.040% at 1770 rpm: a lag of
    0.020 to 0.008 percentage points, about the same 0.7-0.9 mHz absolute lag throughout (inertia at
    a constant acceleration against the traction's linear slope).

    The steady slip is taken at each window's own speed (linear between the three steady runs):
    at the ramp's end the lag is 0.008 pp, and the 0.002 pp the steady slip moves between 1200
    and 1800 rpm would otherwise be a quarter of it (one steady run at 1200 rpm put the last
    window 30% off the median absolute lag after rounding-level changes of the trajectory)."""
    b, op, r = runup
    per_hz = characteristic_frequencies(b, 60.0)["ftf_hz"]
    ramp = _windowed_cage_slip_pct(r, per_hz)
    steady_hz, steady_pct = [], []
    for rpm in (600.0, 1200.0, 1800.0):
        steady = simulate(b, OperatingPoint(rpm, 0.0, 400.0), duration_s=0.3, settle_s=0.05,
                          fs_hz=12000.0,
                          options=ModelOptions(traction_saturation_speed_m_s=0.1),
                          race_spall=RaceSpall("outer", 180.0, SPALL_007, SPALL_007,
                                               CWRU_FAULT_DEPTH_M),
                          channels=("housing_z_accel",))
        windows = _windowed_cage_slip_pct(steady, per_hz)
        steady_hz.append(windows[:, 0].mean())
        steady_pct.append(windows[:, 1].mean())
    steady_slip = np.interp(ramp[:, 0], steady_hz, steady_pct)
    lag_pp = ramp[:, 1] - steady_slip
    print(f"steady slip {np.round(steady_pct, 4)}% at {np.round(steady_hz, 2)} Hz, run-up lag "
          f"{lag_pp.min():.4f}..{lag_pp.max():.4f} pp")
    # The lag must stand clear of zero: above the 0.002 pp the steady slip moves over the
    # speed range (measured), which the interpolation takes out.
    assert np.all(lag_pp > 0.004), lag_pp
    # A constant acceleration gives a constant absolute lag: within ±30% of its median (the
    # windows' spall impacts scatter it).
    lag_hz = lag_pp / 100.0 * per_hz * ramp[:, 0]  # f_FTF - f_cage beyond the steady slip
    print(f"absolute lag {1e3 * lag_hz.min():.3f}..{1e3 * lag_hz.max():.3f} mHz")
    assert np.all(np.abs(lag_hz / np.median(lag_hz) - 1.0) < 0.3), lag_hz


@pytest.mark.parametrize("profile", [
    SpeedProfile("constant", speed_rpm=1797.0),
    SpeedProfile("ramp", start_rpm=1797.0, end_rpm=2100.0),
    SpeedProfile("sine", mean_rpm=1797.0, amplitude_rpm=200.0, frequency_hz=60.0),
    SpeedProfile("samples", times_s=(0.0, 0.1, 0.25), speeds_rpm=(1000.0, 1500.0, 1200.0)),
    SpeedProfile("samples", times_s=(0.05, 0.2), speeds_rpm=(900.0, 1100.0)),
])
def test_kink_times_are_where_the_speeds_slope_jumps(profile):
    """The one-sided slopes of Ω (SpeedProfile.speed_rpm_at, the kernel's NumPy twin) differ
    at each reported kink and agree everywhere else on a grid over settling and record. A
    jump of the slope shows as a change of the one-sided difference quotients far above
    their smooth change O(d²Ω/dτ²·dτ)."""
    record = 0.3
    kinks = profile.kink_times_s(record)
    d = 1e-7  # [s]

    def slope_jump(tau):
        right = (profile.speed_rpm_at(tau + d, record) - profile.speed_rpm_at(tau, record)) / d
        left = (profile.speed_rpm_at(tau, record) - profile.speed_rpm_at(tau - d, record)) / d
        return abs(right - left)

    # The smooth change of the slope over d is at most d·A·(2πf)² = 2.8 rpm/s (the sine's);
    # the smallest jump here is the ramp's 303 rpm / 0.3 s = 1010 rpm/s.
    smooth = 10.0  # [rpm/s]
    for tau in kinks:
        assert slope_jump(tau) > 10.0 * smooth, tau
    others = [t for t in np.linspace(-0.05, record, 701) if min(
        (abs(t - k) for k in kinks), default=1.0) > 10 * d]
    assert all(slope_jump(t) < smooth for t in others)
