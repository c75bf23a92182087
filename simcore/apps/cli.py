"""Command-line interface: ``python -m simcore SUBCOMMAND ... [--json]``.

Subcommands
-----------
contact
    Hertz contact of one ball on a race under a given load.
frequencies
    Kinematic (pure-rolling) characteristic frequencies at a shaft speed.
quasistatic
    Jones-Harris quasi-static equilibrium under combined axial and radial load.
simulate
    Runs the dynamic Gupta-type model, healthy or with a ball pit (``--pit-*``) and/or a race
    spall (``--spall-*``), and writes signals.parquet, events.parquet and summary.json.
reproduce
    Runs the seed paper's four conditions with its ball-defect placements; writes a report.
bench
    Real-time factor of the dynamic model on the benchmark cases (a benchmark, not a test).
bench-quasistatic
    Times the quasi-static solve (a benchmark, not a test).

Bad input (a negative load, an unknown preset, a malformed bearing file, a non-numeric value)
gives one line on stderr naming the problem, and exit code 2; never a traceback.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import sys
from collections.abc import Sequence

from simcore.bearing import Bearing, load_bearing
from simcore.cwru import CWRU_FAULT_DEPTH_M
from simcore.errors import (
    EXIT_USAGE,
    InputError,
    OneLineParser,
    number_arg,
    positive_int,
    print_error,
)
from simcore.hertz import DEFAULT_METHOD, METHODS, RACES, race_contact
from simcore.kinematics import characteristic_frequencies
from simcore.quasistatic import RACE_CONTROLS, solve_quasistatic
from simcore.simulate import DEFAULT_METHOD as DEFAULT_INTEGRATION_METHOD
from simcore.simulate import SIMULATE_METHODS as INTEGRATION_METHODS
from simcore.simulate import STRIKE_MIN_DIP_FRACTION

EXIT_FAILED = 1


PIT_PLACEMENTS = ("inner-track", "outer-track", "between-tracks", "direction")
SPEED_PROFILE_FORMS = ("ramp:START_RPM:END_RPM, sine:MEAN_RPM:AMPLITUDE_RPM:FREQUENCY_HZ or "
                       "file:PATH")


def parse_speed_profile(spec: str):
    """The SpeedProfile of a ``--speed-profile`` SPEC; InputError naming the option and its
    legal forms."""
    from simcore.model import SpeedProfile

    kind, _, rest = spec.partition(":")
    fields = rest.split(":")
    try:
        if kind == "file" and rest:
            return SpeedProfile.from_csv(rest)
        values = [float(v) for v in fields]
        if not all(math.isfinite(v) for v in values):
            raise ValueError
        if kind == "ramp" and len(values) == 2:
            return SpeedProfile("ramp", start_rpm=values[0], end_rpm=values[1])
        if kind == "sine" and len(values) == 3:
            return SpeedProfile("sine", mean_rpm=values[0], amplitude_rpm=values[1],
                                frequency_hz=values[2])
    except InputError as exc:
        raise InputError(f"--speed-profile: {exc} (legal: {SPEED_PROFILE_FORMS})") from None
    except ValueError:
        pass
    raise InputError(f"--speed-profile: must be {SPEED_PROFILE_FORMS} (got {spec!r})")


def _number(name: str, *, allow_zero: bool = True):
    """argparse type for a finite number >= 0 (> 0 without ``allow_zero``)."""
    return number_arg(name, low_open=not allow_zero)


def _add_bearing_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bearing", required=True,
                   help="preset name (configs/bearings/NAME.toml) or path to a bearing file")
    p.add_argument("--contact-angle-deg", type=_number("contact angle"), default=None,
                   help="override the free contact angle [deg]")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m simcore``."""
    parser = OneLineParser(prog="simcore", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)

    p = sub.add_parser("contact", help="Hertz contact of a ball on a race")
    _add_bearing_options(p)
    p.add_argument("--race", required=True, choices=RACES)
    p.add_argument("--load-n", required=True, type=_number("load"), help="normal load Q [N]")
    p.add_argument("--method", choices=METHODS, default=DEFAULT_METHOD,
                   help=f"ellipticity from the curve fits or exact integrals ({DEFAULT_METHOD})")

    p = sub.add_parser("frequencies", help="kinematic characteristic frequencies")
    _add_bearing_options(p)
    p.add_argument("--speed-rpm", required=True, type=_number("speed"), help="shaft speed [rpm]")

    for name, helptext in (("quasistatic", "Jones-Harris quasi-static equilibrium"),
                           ("bench-quasistatic", "time the quasi-static solve")):
        p = sub.add_parser(name, help=helptext)
        if name == "quasistatic":
            _add_bearing_options(p)
        else:
            p.add_argument("--bearing", default="niu2017")
            p.add_argument("--contact-angle-deg", type=_number("contact angle"), default=None)
            p.add_argument("--json", action="store_true")
            p.add_argument("--repeat", type=int, default=20, help="timed solves (20)")
        default = None if name == "quasistatic" else 5000.0
        p.add_argument("--speed-rpm", required=default is None, default=default,
                       type=_number("speed"), help="inner-ring speed [rpm]")
        p.add_argument("--axial-load-n", required=default is None,
                       default=None if default is None else 1000.0,
                       type=_number("load"), help="axial load on the inner ring [N]")
        p.add_argument("--radial-load-n", required=default is None,
                       default=None if default is None else 2000.0,
                       type=_number("load"), help="radial load on the inner ring [N]")
        p.add_argument("--race-control", choices=RACE_CONTROLS, default="outer",
                       help="race-control hypothesis (outer)")
        p.add_argument("--method", choices=METHODS, default=DEFAULT_METHOD)
    p = sub.add_parser("simulate", help="run the dynamic model")
    _add_bearing_options(p)
    p.add_argument("--speed-rpm", type=_number("speed"), default=None,
                   help="constant inner-ring speed [rpm] (or --speed-profile)")
    p.add_argument("--speed-profile", default=None, metavar="SPEC",
                   help=f"inner-ring speed profile instead of --speed-rpm: {SPEED_PROFILE_FORMS} "
                        "(ramp and sine over the recorded time, the settling time at the "
                        "start speed; file: a CSV time_s,speed_rpm, time from the record's "
                        "start, piecewise linear)")
    p.add_argument("--axial-load-n", required=True, type=_number("load"), help="[N]")
    p.add_argument("--radial-load-n", required=True, type=_number("load"), help="[N]")
    p.add_argument("--duration-s", required=True, type=_number("duration", allow_zero=False),
                   help="recorded time after settling [s]")
    p.add_argument("--settle-s", required=True, type=_number("settling time"),
                   help="start-up time discarded before recording [s]")
    p.add_argument("--fs-hz", required=True, type=_number("sample rate", allow_zero=False),
                   help="output sample rate [Hz]")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--method", choices=INTEGRATION_METHODS, default=DEFAULT_INTEGRATION_METHOD,
                   help=f"integration method ({DEFAULT_INTEGRATION_METHOD})")
    p.add_argument("--rtol", type=_number("rtol", allow_zero=False), default=None,
                   help="integrator relative tolerance (default: simcore.simulate.DEFAULT_RTOL)")
    p.add_argument("--strike-min-dip", type=number_arg("dip fraction", high=1.0),
                   default=STRIKE_MIN_DIP_FRACTION,
                   help="smallest load dip, as a share of the intact contact's load, counted "
                        f"as a strike (default {STRIKE_MIN_DIP_FRACTION:g}; 0 counts grazes)")
    p.add_argument("--strips", type=int, default=None,
                   help="Gauss-Legendre traction strips per contact ellipse (default 5; 0 = none)")
    g = p.add_argument_group("ball defect (a pit on ball 1, seed paper Sect. 2.2)")
    g.add_argument("--pit-diameter-m", type=_number("pit diameter", allow_zero=False),
                   default=None, help="pit diameter w_d [m]; gives ball 1 a pit")
    g.add_argument("--pit-placement", choices=PIT_PLACEMENTS, default="inner-track",
                   help="inner-track / outer-track: on that race's contact track at t = 0, "
                        "--pit-phase-deg along it (0: at the contact); between-tracks: midway "
                        "between the two tracks; direction: --pit-direction (default "
                        "inner-track)")
    g.add_argument("--pit-phase-deg", type=float, default=0.0,
                   help="position along the contact track [deg] (default 0)")
    g.add_argument("--pit-direction", default=None,
                   help="x,y,z: pit direction in the ball frame (with --pit-placement direction)")
    g = p.add_argument_group("race spall")
    g.add_argument("--spall-race", choices=("inner", "outer"), default=None,
                   help="race carrying a spall")
    g.add_argument("--spall-azimuth-deg", type=float, default=None,
                   help="spall centre [deg] (ball j at 360·j/z, the radial load towards 180; "
                        "default 180, the load zone's centre)")
    g.add_argument("--spall-clock", type=float, default=None,
                   help="outer-race spall at a CWRU clock position (6 = load zone centre)")
    g.add_argument("--spall-length-m", type=_number("spall length", allow_zero=False),
                   default=None, help="circumferential length [m] (required with a spall)")
    g.add_argument("--spall-width-m", type=_number("spall width", allow_zero=False),
                   default=None, help="axial width [m] (default: the length)")
    g.add_argument("--spall-depth-m", type=_number("spall depth", allow_zero=False),
                   default=CWRU_FAULT_DEPTH_M, help=f"depth [m] (default {CWRU_FAULT_DEPTH_M:g}, "
                                              "CWRU's 0.011 in)")

    p = sub.add_parser("reproduce", help="the seed paper's four conditions with a ball defect")
    p.add_argument("--conditions", default="1,2,3,4", help="comma-separated subset of 1,2,3,4")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--json", action="store_true", help="print results.json on stdout")

    p = sub.add_parser("bench", help="real-time factor of the dynamic model")
    p.add_argument("--duration-s", type=_number("duration", allow_zero=False), default=0.05,
                   help="simulated time per case [s] (0.05)")
    p.add_argument("--repeat", type=positive_int, default=3,
                   help="runs per case; RTF of the fastest, and the median (3)")
    p.add_argument("--profile", action="store_true",
                   help="also where the time goes per kernel and per step, and the eigenvalue "
                        "that bounds the step (a 'profile' entry per case)")
    p.add_argument("--method", default=DEFAULT_INTEGRATION_METHOD,
                   help="comma-separated integration methods of "
                        f"{','.join(INTEGRATION_METHODS)} ({DEFAULT_INTEGRATION_METHOD}); rows "
                        "of another method "
                        "than the reference carry max_rel_diff_vs_reference against dopri5 at rtol "
                        "1e-6")
    p.add_argument("--json", action="store_true", help="print a JSON list of cases")
    return parser


def _bearing(args: argparse.Namespace) -> Bearing:
    return load_bearing(args.bearing, contact_angle_deg=args.contact_angle_deg)


def _cmd_contact(args: argparse.Namespace) -> dict:
    b = _bearing(args)
    r = race_contact(b, args.race, args.load_n, b.geometry.contact_angle_rad, args.method)
    return {
        "bearing": b.name, "race": args.race, "load_n": r.load_n, "method": args.method,
        "contact_angle_deg": b.geometry.contact_angle_deg,
        "a_m": r.a_m, "b_m": r.b_m, "delta_m": r.delta_m,
        "load_deflection_constant": r.load_deflection_constant, "pmax_pa": r.pmax_pa,
        "ellipticity": r.ellipticity,
    }


def _cmd_frequencies(args: argparse.Namespace) -> dict:
    b = _bearing(args)
    out = {"bearing": b.name, "speed_rpm": args.speed_rpm,
           "contact_angle_deg": b.geometry.contact_angle_deg}
    out.update(characteristic_frequencies(b, args.speed_rpm))
    return out


def _cmd_quasistatic(args: argparse.Namespace) -> dict:
    b = _bearing(args)
    r = solve_quasistatic(b, args.speed_rpm, args.axial_load_n, args.radial_load_n,
                          race_control=args.race_control, method=args.method)
    kin = r.kinematics
    balls = []
    for j in range(b.geometry.balls):
        balls.append({
            "ball": j + 1,
            "azimuth_deg": math.degrees(r.azimuth_rad[j]),
            "alpha_inner_deg": math.degrees(r.alpha_inner_rad[j]),
            "alpha_outer_deg": math.degrees(r.alpha_outer_rad[j]),
            "load_inner_n": float(r.load_inner_n[j]),
            "load_outer_n": float(r.load_outer_n[j]),
            "attitude_angle_deg": math.degrees(kin.attitude_angle_rad[j]),
            "orbital_speed_rad_s": float(kin.orbital_speed_rad_s[j]),
            "spin_speed_rad_s": float(kin.spin_speed_rad_s[j]),
            "centrifugal_force_n": float(r.centrifugal_force_n[j]),
            "gyroscopic_moment_n_m": float(r.gyroscopic_moment_n_m[j]),
        })
    return {
        "bearing": b.name, "speed_rpm": r.speed_rpm, "axial_load_n": r.axial_load_n,
        "radial_load_n": r.radial_load_n, "contact_angle_deg": b.geometry.contact_angle_deg,
        "race_control": r.race_control, "balls": balls,
        "inner_ring": {
            "axial_displacement_m": r.axial_displacement_m,
            "radial_displacement_m": r.radial_displacement_m,
            "displacement_xyz_m": [float(v) for v in r.ring_displacement_m],
        },
        "residual_n": [float(v) for v in r.residual_n],
    }


def _cmd_bench_quasistatic(args: argparse.Namespace) -> dict:
    from simcore.apps.bench import time_quasistatic

    b = _bearing(args)
    if args.repeat < 1:
        raise InputError(f"--repeat: must be >= 1 (got {args.repeat})")
    return time_quasistatic(b, args.speed_rpm, args.axial_load_n, args.radial_load_n,
                            repeat=args.repeat, race_control=args.race_control,
                            method=args.method)


def _ball_defect(args: argparse.Namespace, bearing: Bearing, quasistatic):
    """The BallDefect of ``simulate``'s pit options, or None (options checked first).

    ``quasistatic()`` returns the run's quasi-static solution; it is asked for only when a pit
    is placed from it.
    """
    from simcore.defects import BallDefect, pit_direction_between_tracks, pit_direction_on_track

    placement_given = args.pit_placement != "inner-track" or args.pit_phase_deg != 0.0
    if args.pit_diameter_m is None:
        if placement_given or args.pit_direction is not None:
            raise InputError("--pit-placement, --pit-phase-deg and --pit-direction need "
                             "--pit-diameter-m")
        return None
    if args.pit_diameter_m >= bearing.geometry.ball_diameter_m:
        raise InputError(f"--pit-diameter-m: must be below the ball diameter "
                         f"{bearing.geometry.ball_diameter_m:g} m (got {args.pit_diameter_m:g})")
    if (args.pit_placement == "direction") != (args.pit_direction is not None):
        raise InputError("--pit-direction: give it exactly when --pit-placement is direction")
    if args.pit_placement == "direction":
        try:
            direction = tuple(float(v) for v in args.pit_direction.split(","))
        except ValueError:
            direction = ()
        if len(direction) != 3 or not all(math.isfinite(v) for v in direction) or not any(
                direction):
            raise InputError(f"--pit-direction: must be three numbers x,y,z, not all zero "
                             f"(got {args.pit_direction!r})")
        return BallDefect(0, args.pit_diameter_m, direction)
    qs = quasistatic()
    if args.pit_placement == "between-tracks":
        return BallDefect(0, args.pit_diameter_m, pit_direction_between_tracks(qs, bearing, 0))
    race = args.pit_placement.split("-")[0]
    return BallDefect(0, args.pit_diameter_m, pit_direction_on_track(
        qs, bearing, 0, race, math.radians(args.pit_phase_deg)))


def _race_spall(args: argparse.Namespace):
    """The RaceSpall of ``simulate``'s spall options, or None (options checked first)."""
    from simcore.cwru import clock_to_azimuth_deg
    from simcore.defects import RaceSpall

    given = [name for name in ("spall_azimuth_deg", "spall_clock", "spall_length_m",
                               "spall_width_m") if getattr(args, name) is not None]
    if args.spall_race is None:
        if given:
            raise InputError(f"--{given[0].replace('_', '-')}: needs --spall-race")
        return None
    if args.spall_length_m is None:
        raise InputError("--spall-length-m: required with --spall-race")
    if args.spall_clock is not None and args.spall_azimuth_deg is not None:
        raise InputError("--spall-clock: give --spall-clock or --spall-azimuth-deg, not both")
    if args.spall_clock is not None and args.spall_race != "outer":
        raise InputError("--spall-clock: only for an outer-race spall (an inner-race spall "
                         "turns with the ring; give --spall-azimuth-deg at t = 0)")
    azimuth = (clock_to_azimuth_deg(args.spall_clock) if args.spall_clock is not None
               else 180.0 if args.spall_azimuth_deg is None else args.spall_azimuth_deg)
    width = args.spall_length_m if args.spall_width_m is None else args.spall_width_m
    return RaceSpall(race=args.spall_race, azimuth_deg=azimuth, length_m=args.spall_length_m,
                     width_m=width, depth_m=args.spall_depth_m)


def _cmd_simulate(args: argparse.Namespace) -> dict:
    from simcore.model import ModelOptions, OperatingPoint, solve_start
    from simcore.simulate import DEFAULT_RTOL, simulate, summarise, write_outputs

    if (args.speed_rpm is None) == (args.speed_profile is None):
        raise InputError("--speed-rpm: give --speed-rpm or --speed-profile, exactly one")
    profile = None if args.speed_profile is None else parse_speed_profile(args.speed_profile)
    b = _bearing(args)
    speed = args.speed_rpm if profile is None else profile.initial_rpm
    op = OperatingPoint(speed, args.axial_load_n, args.radial_load_n)
    options = ModelOptions() if args.strips is None else ModelOptions(strips=args.strips)
    race_spall = _race_spall(args)

    @functools.cache
    def quasistatic():  # solved once, for the pit's placement and the run's start
        return solve_start(b, op, options)

    ball_defect = _ball_defect(args, b, quasistatic)
    result = simulate(b, op, duration_s=args.duration_s, settle_s=args.settle_s,
                      fs_hz=args.fs_hz, options=options,
                      rtol=DEFAULT_RTOL if args.rtol is None else args.rtol,
                      ball_defect=ball_defect, race_spall=race_spall,
                      quasistatic=quasistatic(), speed_profile=profile, method=args.method)
    summary = summarise(result, b, op, strike_min_dip_fraction=args.strike_min_dip)
    write_outputs(result, summary, args.out)
    return summary


def _cmd_reproduce(args: argparse.Namespace) -> dict:
    from simcore.apps.reproduce import reproduce

    try:
        conditions = tuple(int(c) for c in args.conditions.split(",") if c.strip())
    except ValueError:
        raise InputError(f"--conditions: must be a comma-separated subset of 1,2,3,4 "
                         f"(got {args.conditions!r})") from None
    if not conditions:
        raise InputError("--conditions: give at least one of 1,2,3,4")
    return reproduce(conditions, args.out)


def _cmd_bench(args: argparse.Namespace) -> list[dict]:
    from simcore.apps.bench import run_dynamic_benchmark

    methods = tuple(m.strip() for m in args.method.split(","))
    bad = [m for m in methods if m not in INTEGRATION_METHODS]
    if bad:
        raise InputError(f"--method: {', '.join(repr(m) for m in bad)} is not a method (legal: "
                         f"{', '.join(INTEGRATION_METHODS)})")
    return run_dynamic_benchmark(duration_s=args.duration_s, repeat=args.repeat,
                                 profile=args.profile, methods=methods)


def _print_bench(rows: list[dict]) -> None:
    print(f"{'case':<48} {'method':<8} {'RTF':>6} {'median':>6} {'steps':>7} {'rhs evals':>9} "
          f"{'rhs us':>7} {'rhs%':>5} {'strips%':>7} {'observe%':>8} {'integr%':>7} "
          f"{'max rel diff':>12}")
    for r in rows:
        diff = r.get("max_rel_diff_vs_reference")
        print(f"{r['case']:<48} {r['method']:<8} {r['rtf']:6.3f} {r['rtf_median']:6.3f} "
              f"{r['steps']:7d} {r['rhs_evals']:9d} "
              f"{r['rhs_us']:7.2f} {100 * r['share_rhs']:5.1f} {100 * r['share_traction']:7.1f} "
              f"{100 * r['share_observe']:8.1f} {100 * r['share_integrator']:7.1f} "
              f"{'' if diff is None else format(diff, '12.2e'):>12}")
    print(f"(one core; rtol {rows[0]['rtol']:g}, {rows[0]['strips']} traction strips; RTF of "
          f"the fastest of {rows[0]['repeat']} runs, and their median; strips% is the part of "
          f"rhs% spent in the traction strips)")
    profiled = [r for r in rows if "profile" in r]
    if profiled:
        from simcore.apps.profile import format_profile

        for r in profiled:
            print(format_profile(r))
        skipped = [r["case"] for r in rows if "profile" not in r]
        if skipped:
            print("(not profiled: " + "; ".join(skipped) + "; the profile covers the explicit "
                  "methods on the cases without a defect)")


def _print_human(command: str, result) -> None:
    if command == "bench":
        _print_bench(result)
        return
    if command == "reproduce":
        for c, res in result["conditions"].items():
            sp = res["spectra"]
            print(f"condition {c}: strikes inner {res['strikes_inner']['value']}, outer "
                  f"{res['strikes_outer']['value']}; envelope BDF "
                  f"{sp['bdf_envelope_peak_hz']['value']:.1f} Hz, 2BDF "
                  f"{sp['two_bdf_envelope_peak_hz']['value']:.1f} Hz")
        print(f"runtime {result['runtime_s']:.1f} s")
        return
    if command == "simulate":
        keys = ("status", "cage_hz", "ball_spin_hz", "alpha_inner_deg", "alpha_outer_deg",
                "beta_deg", "steps", "wall_s", "rtf")
        for key in keys:
            value = result[key]
            print(f"{key:<16} {value:.6g}" if isinstance(value, float) else f"{key:<16} {value}")
        for key in ("load_inner_n", "load_outer_n"):
            v = result[key]
            print(f"{key:<16} min {v['min']:.2f}  mean {v['mean']:.2f}  max {v['max']:.2f}")
        return
    if command == "quasistatic":
        ring = result["inner_ring"]
        print(f"{result['bearing']}: {result['speed_rpm']:g} rpm, "
              f"Fa = {result['axial_load_n']:g} N, Fr = {result['radial_load_n']:g} N, "
              f"{result['race_control']}-race control")
        print(f"inner ring: axial {ring['axial_displacement_m'] * 1e6:.3f} um, "
              f"radial {ring['radial_displacement_m'] * 1e6:.3f} um")
        print(f"{'ball':>4} {'psi deg':>8} {'a_i deg':>8} {'a_o deg':>8} {'Q_i N':>9} "
              f"{'Q_o N':>9} {'beta deg':>8}")
        for ball in result["balls"]:
            print(f"{ball['ball']:>4} {ball['azimuth_deg']:8.1f} {ball['alpha_inner_deg']:8.3f} "
                  f"{ball['alpha_outer_deg']:8.3f} {ball['load_inner_n']:9.2f} "
                  f"{ball['load_outer_n']:9.2f} {ball['attitude_angle_deg']:8.3f}")
        return
    width = max(len(k) for k in result)
    for key, value in result.items():
        text = f"{value:.6g}" if isinstance(value, float) else str(value)
        print(f"{key:<{width}}  {text}")


_COMMANDS = {
    "contact": _cmd_contact,
    "frequencies": _cmd_frequencies,
    "quasistatic": _cmd_quasistatic,
    "bench-quasistatic": _cmd_bench_quasistatic,
    "simulate": _cmd_simulate,
    "reproduce": _cmd_reproduce,
    "bench": _cmd_bench,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0, or 2 on bad input)."""
    try:
        args = build_parser().parse_args(argv)
        result = _COMMANDS[args.command](args)
    except InputError as exc:
        print_error(exc)
        return EXIT_USAGE
    if args.json:
        print(json.dumps(result))
    else:
        _print_human(args.command, result)
    if isinstance(result, dict) and result.get("status") not in (None, "SUCCESS"):
        print(f"error: simulation stopped early: {result.get('message')}", file=sys.stderr)
        return EXIT_FAILED
    return 0
