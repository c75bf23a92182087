"""One record, from its spec to its dataset rows, with the retry policy.

Each stage runs once per record (:func:`produce_record`):

1. :func:`record_inputs`: the bearing at the record's contact angle, the operating point, the
   model options (``ModelOptions(**spec.model_options)``), the Jones-Harris quasi-static
   solution under their race control, and the defect (:func:`datagen.plan.ball_defect`, which
   places an on-track pit from that solution, or :func:`datagen.plan.race_spall`);
2. :func:`simulate_record`: :func:`simcore.simulate.simulate` from that solution (parameters,
   initial state, integration, observation), recording the config's channels only (the others
   get no anti-alias filter states), and its summary;
3. :func:`datagen.sensor.apply_sensor` on every output channel, seeded with the record's seed;
4. :func:`record_rows`: one row per channel.

Nothing depends on the worker, the backend or any global RNG, so a config gives the same
signal bytes however it is run.

Retry policy: a record whose simulation raises or ends with a status other than ``SUCCESS`` is
retried once with the same inputs and seed but a ten times tighter integrator tolerance
(:data:`RETRY_RTOL`; tighter steps are what rescue step-underflow or non-finite runs). If the
retry fails too, the record becomes a ``failures.parquet`` row with the cause of the last
attempt (and both attempts' causes in ``params_json``).
"""

from __future__ import annotations

import math
import os
import time
import traceback
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from datagen.config import BearingSpec
from datagen.orientation import DefectOrientation
from datagen.plan import RecordSpec, ball_defect, race_spall
from datagen.schema import failure_row
from datagen.sensor import apply_sensor
from datagen.tacho import TACHO_CHANNEL, TACHO_UNIT, tacho_signal
from simcore.bearing import Bearing
from simcore.defects import BallDefect, RaceSpall
from simcore.integrator import Status
from simcore.model import ModelOptions, OperatingPoint, solve_start
from simcore.quasistatic import QuasiStaticResult
from simcore.simulate import CHANNEL_UNITS, DEFAULT_RTOL, simulate, summarise

#: The unit of every channel a simulated record can hold: simcore's housing channels and the
#: tacho.
RECORD_CHANNEL_UNITS = {**CHANNEL_UNITS, TACHO_CHANNEL: TACHO_UNIT}

#: Integrator relative tolerance of the first attempt [-].
FIRST_RTOL = DEFAULT_RTOL
#: Integrator relative tolerance of the one retry [-].
RETRY_RTOL = DEFAULT_RTOL / 10.0
#: Environment of every worker: one thread each.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "MKL_NUM_THREADS": "1"}


@dataclass(frozen=True)
class RecordInputs:
    """The simcore inputs of one record, built once and used by every attempt.

    Attributes
    ----------
    bearing : Bearing
        The dataset's bearing at the record's contact angle.
    operating : OperatingPoint
    options : ModelOptions
    quasistatic : QuasiStaticResult
        The solution at ``operating`` under ``options.race_control``, which the dynamic run
        starts from.
    ball_defect : BallDefect or None
    race_spall : RaceSpall or None
    orientation : NoOrientation, SpallPosition or PitOrientation
        The rows' ``defect_orientation``: the spec's, with an on-track pit's direction resolved.
    """

    bearing: Bearing
    operating: OperatingPoint
    options: ModelOptions
    quasistatic: QuasiStaticResult
    ball_defect: BallDefect | None
    race_spall: RaceSpall | None
    orientation: DefectOrientation


def record_inputs(spec: RecordSpec, bearing_spec: BearingSpec) -> RecordInputs:
    """The simcore inputs of one record (see the module docstring, stage 1)."""
    bearing = bearing_spec.at(spec.contact_angle_deg)
    profile = spec.profile()
    # A profile's run starts (settles, and is solved quasi-statically) at its initial speed.
    speed = spec.speed_rpm if profile is None else profile.initial_rpm
    operating = OperatingPoint(float(speed), float(spec.axial_load_n),
                               float(spec.radial_load_n))
    options = ModelOptions(**spec.model_options, seed=spec.seed)
    quasistatic = solve_start(bearing, operating, options)
    pit = spall = None
    orientation = spec.defect_orientation
    if spec.fault_type == "ball":
        pit = ball_defect(spec, bearing, quasistatic)
        orientation = orientation.with_direction(pit.direction)
    elif spec.fault_type in ("inner", "outer"):
        spall = race_spall(spec)
    return RecordInputs(bearing, operating, options, quasistatic, pit, spall, orientation)


def simulate_record(spec: RecordSpec, inputs: RecordInputs, rtol: float
                    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Simulate one record at the integrator tolerance ``rtol`` [-]:
    ``({channel: raw samples}, summary)``; the tacho's raw samples are the unwrapped shaft
    angle [rad].

    Raises
    ------
    RuntimeError
        When the integrator stops early (status other than SUCCESS) or a channel holds a
        non-finite sample.
    """
    result = simulate(inputs.bearing, inputs.operating, duration_s=spec.duration_s,
                      settle_s=spec.settle_s, fs_hz=spec.fs_hz, rtol=rtol,
                      ball_defect=inputs.ball_defect, race_spall=inputs.race_spall,
                      options=inputs.options, quasistatic=inputs.quasistatic,
                      channels=[ch for ch in spec.channels if ch != TACHO_CHANNEL],
                      speed_profile=spec.profile(), method=spec.integration_method)
    if result.status is not Status.SUCCESS:
        raise RuntimeError(f"simulation status {result.status.name}: {result.message}")
    summary = summarise(result, inputs.bearing, inputs.operating,
                        strike_min_dip_fraction=spec.strike_min_dip_fraction)
    # The shaft angle rides along at a varying speed even without a tacho: the 1x follows it.
    wanted = (*spec.channels, *((TACHO_CHANNEL,) if spec.speed_profile is not None
                                and TACHO_CHANNEL not in spec.channels else ()))
    raw = {ch: np.asarray(result.shaft_angle_rad if ch == TACHO_CHANNEL else result.channel(ch),
                          dtype=np.float64) for ch in wanted}
    for ch, values in raw.items():
        if not np.isfinite(values).all():
            raise RuntimeError(f"channel {ch}: non-finite samples")
    return raw, summary


def record_rows(spec: RecordSpec, orientation: DefectOrientation,
                signals: dict[str, np.ndarray], summary: dict[str, Any], version: str
                ) -> list[dict[str, Any]]:
    """The dataset rows of one record, one per channel.

    ``record_id`` is the spec's when the config has one channel, else
    :meth:`RecordSpec.channel_record_id`; all channels share the record's ``run_id`` (and so
    its split). ``strikes_inner`` and ``strikes_outer`` come from the summary (defect contacts
    in the recorded window), ``unit`` the channel's (:data:`RECORD_CHANNEL_UNITS`:
    ``m/s^2`` for acceleration, ``rad`` for the tacho), ``speed_rpm`` the record's mean speed
    with ``speed_rpm_start`` and ``speed_rpm_end`` (equal at constant speed), ``seed`` is the
    record's seed, ``source = "simulated"``, ``load_hp`` NaN, ``source_file`` empty;
    ``sequence_id``, ``life_fraction`` and ``rul_s`` the spec's (``""``, NaN and NaN outside a
    run-to-failure sequence).
    """
    several = len(spec.channels) > 1
    rows = []
    for ch in spec.channels:
        rows.append({
            "record_id": spec.channel_record_id(ch) if several else spec.record_id,
            "run_id": spec.run_id, "split": spec.split, "label": spec.label,
            "fault_type": spec.fault_type, "defect_diameter_m": spec.defect_diameter_m,
            "defect_orientation": orientation.json(),
            "speed_rpm": spec.speed_rpm, "speed_rpm_start": spec.speed_rpm_start,
            "speed_rpm_end": spec.speed_rpm_end,
            "axial_load_n": spec.axial_load_n, "radial_load_n": spec.radial_load_n,
            "contact_angle_deg": spec.contact_angle_deg, "load_hp": math.nan,
            "fs_hz": spec.fs_hz, "channel": ch, "unit": RECORD_CHANNEL_UNITS[ch],
            "signal": np.asarray(signals[ch], dtype=np.float32),
            "strikes_inner": int(summary["strikes_inner"]),
            "strikes_outer": int(summary["strikes_outer"]),
            "sequence_id": spec.sequence_id,
            "life_fraction": math.nan if spec.life_fraction is None else spec.life_fraction,
            "rul_s": math.nan if spec.rul_s is None else spec.rul_s,
            "seed": spec.seed, "generator_version": version, "source": "simulated",
            "source_file": ""})
    return rows


def sensor_signals(spec: RecordSpec, raw: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The record's channels as recorded: the housing channels through the sensor path
    (:func:`datagen.sensor.apply_sensor`, seeded with the record's seed), the tacho as the
    wrapped shaft angle (:func:`datagen.tacho.tacho_signal`), time-warped with the record when
    a constant-speed record's ``sensor.speed_fluctuation`` asks; at a varying speed the 1x
    follows the simulated angle and no warp applies (the config refuses one)."""
    angle = raw[TACHO_CHANNEL] if TACHO_CHANNEL in raw else None
    vibration = {ch: v for ch, v in raw.items() if ch != TACHO_CHANNEL}
    varying = spec.profile() is not None
    out = apply_sensor(vibration, fs_hz=spec.fs_hz, speed_rpm=spec.speed_rpm, seed=spec.seed,
                       shaft_angle_rad=angle if varying else None,
                       angles=None if angle is None else {TACHO_CHANNEL: angle},
                       **spec.sensor.apply_kwargs())
    if angle is not None:
        out[TACHO_CHANNEL] = tacho_signal(out[TACHO_CHANNEL])
    return {ch: out[ch] for ch in spec.channels}


def produce_record(spec: RecordSpec, bearing_spec: BearingSpec, version: str
                   ) -> dict[str, Any]:
    """Produce one record's rows with the retry policy (runs in a worker).

    Returns
    -------
    dict
        ``{"index", "rows", "failure", "rtol", "attempts", "wall_s"}``: ``rows`` (list) on
        success, else ``failure`` (a failures.parquet row); ``wall_s`` [s].
    """
    os.environ.update(WORKER_ENV)
    start = time.perf_counter()
    causes = []
    last_exc: BaseException | None = None
    last_tb = ""
    inputs = None
    for attempt, rtol in enumerate((FIRST_RTOL, RETRY_RTOL), start=1):
        try:
            if inputs is None:
                inputs = record_inputs(spec, bearing_spec)
            raw, summary = simulate_record(spec, inputs, rtol)
            signals = sensor_signals(spec, raw)
            rows = record_rows(spec, inputs.orientation, signals, summary, version)
            return {"index": spec.index, "rows": rows, "failure": None, "rtol": rtol,
                    "attempts": attempt, "wall_s": time.perf_counter() - start}
        except Exception as exc:  # noqa: BLE001 - any failure of one record is recorded
            last_exc = exc
            last_tb = traceback.format_exc()
            causes.append({"attempt": attempt, "rtol": rtol, "error_type": type(exc).__name__,
                           "error_message": " ".join(str(exc).split())})
    params = spec.to_dict()
    params["attempts"] = causes
    failure = failure_row(spec.record_id, last_exc, run_id=spec.run_id, seed=spec.seed,
                          params=params, traceback=last_tb)
    return {"index": spec.index, "rows": None, "failure": failure, "rtol": None,
            "attempts": len(causes), "wall_s": time.perf_counter() - start}


def warm_up(plan: Sequence[RecordSpec], bearing_spec: BearingSpec) -> float:
    """Compile (or load) the numba kernels in this process with a tiny run of the first
    record's inputs and integration method (nothing for an empty plan); wall time [s]."""
    start = time.perf_counter()
    if plan:
        spec = plan[0]
        inputs = record_inputs(spec, bearing_spec)
        simulate(inputs.bearing, inputs.operating, duration_s=4.0 / spec.fs_hz, settle_s=0.0,
                 fs_hz=spec.fs_hz, options=inputs.options, quasistatic=inputs.quasistatic,
                 method=spec.integration_method)
    return time.perf_counter() - start
