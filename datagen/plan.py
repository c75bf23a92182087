"""The plan: one :class:`RecordSpec` per record of a dataset config, drawn deterministically.

:func:`make_plan` orders the records class by class (:data:`datagen.labels.FAULT_TYPES`) and
draws each record's random fields from its own stream: record ``i`` takes exactly
:data:`N_DRAWS` uniforms from ``numpy.random.default_rng(SeedSequence(seed).spawn(n)[i])``, and
every random field reads its fixed slot (:data:`DRAW_SLOTS`), so that changing one spec changes
only that field. Splits are assigned by run (:func:`datagen.splits.stratified_splits`).
:func:`ball_defect` and :func:`race_spall` turn a record's defect into simcore's, resolving an
on-track pit from the record's quasi-static solution. The scheme in full, with the transforms
of every draw: ``docs/dataset-config.md``.
"""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from datagen.config import DEFAULT_INTEGRATION_METHOD, DatasetConfig
from datagen.config_sensor import SensorConfig
from datagen.config_speed import N_PROFILE_DRAWS
from datagen.labels import FAULT_TYPES, label_sort_key, make_label
from datagen.manifest import canonical_json
from datagen.orientation import (
    DefectOrientation,
    NoOrientation,
    PitOrientation,
    SpallPosition,
)
from datagen.splits import SPLITS, stratified_splits
from simcore.bearing import Bearing
from simcore.defects import BallDefect, RaceSpall, pit_direction_on_track
from simcore.errors import InputError
from simcore.operating import SpeedProfile
from simcore.quasistatic import QuasiStaticResult
from simcore.simulate import STRIKE_MIN_DIP_FRACTION

#: Uniforms drawn per record, whatever its class (slots 14-15 are reserved).
N_DRAWS = 16
#: Slot of the record's uniforms ``u`` read by each random field.
DRAW_SLOTS = {"operating_point": 0, "speed_rpm": 1, "axial_load_n": 2, "radial_load_n": 3,
              "diameter": 4, "depth": 5, "length": 6, "width": 7,
              "position": 8,        # outer clock, inner angle, or ball direction z
              "direction_phi": 9,   # ball direction azimuth
              "attitude": 10,       # ball attitude: slots 10, 11, 12
              "track_phase": 13}    # on-track ball pit: phase along the contact track
#: The race whose contact track an on-track ball pit starts on.
ON_TRACK_RACE = "inner"
#: The ball that carries a ball record's pit (index from 0).
DEFECT_BALL = 0


@dataclass(frozen=True)
class RecordSpec:
    """Everything a runner needs to simulate one record.

    Attributes
    ----------
    index : int
        Position in the plan, 0..n-1.
    record_id, run_id, split : str
        ``f"{config_hash[:12]}-{index:06d}"``, ``f"{config_hash[:12]}-run{index:06d}"`` (one
        simulation run per record), and the run's split.
    fault_type : str
        ``normal``, ``inner``, ``outer`` or ``ball``.
    class_position : int
        Position k of the record within its class (what ``cycle`` specs count).
    label : str
        CWRU style (:func:`datagen.labels.make_label`): ``Normal``, ``IR007``, ``OR021@6``.
    defect_diameter_m : float
        Defect diameter [m]; 0 for normal records.
    defect_depth_m, defect_length_m, defect_width_m : float
        Race-spall depth, length along the rolling direction and width across the race [m];
        0 for normal and ball records.
    defect_orientation : NoOrientation, SpallPosition or PitOrientation
        Where the defect sits (:mod:`datagen.orientation`); an on-track pit's direction is
        resolved by :func:`ball_defect`.
    operating_point : int
        Index into ``operating.points`` (0 for the plain form).
    speed_rpm : float
        Inner-ring speed [rpm]; with a speed profile its mean over the recorded time.
    axial_load_n, radial_load_n : float
        Loads on the inner ring [N].
    contact_angle_deg : float
        Free contact angle of the record's bearing [deg].
    fs_hz : float
        Sample rate [Hz].
    duration_s, settle_s : float
        Recorded time and the start-up time discarded before it [s].
    channels : tuple of str
    sensor : SensorConfig
        The sensor path (the config's ``[sensor]`` section).
    strike_min_dip_fraction : float
        Smallest load dip counted as a strike [-] (``defects.strike_min_dip_fraction``).
    seed : int
        Non-negative int64 for the simulation's own noise (the sensor path).
    model_options : dict
        Keyword arguments of :class:`simcore.model.ModelOptions` (the ``[model]`` section).
    speed_profile : dict or None
        The record's drawn speed profile, :class:`simcore.operating.SpeedProfile`'s non-None
        fields (``kind`` and its parameters, [rpm], [Hz], [s]); None: constant at
        ``speed_rpm``. :meth:`profile` builds it.
    sequence_id : str
        The run-to-failure sequence of the record (``[degradation]``; also its ``run_id``), or
        ``""`` for an independent record.
    life_fraction : float or None
        Position in the sequence's life, j/(N - 1) [-]; None outside a sequence.
    rul_s : float or None
        Remaining useful life, (N - 1 - j)·``record_interval_s`` [s]; None outside a sequence.
    integration_method : str
        The integrator's method (``record.integration_method``).
    """

    index: int
    record_id: str
    run_id: str
    split: str
    fault_type: str
    class_position: int
    label: str
    defect_diameter_m: float
    defect_depth_m: float
    defect_length_m: float
    defect_width_m: float
    defect_orientation: DefectOrientation
    operating_point: int
    speed_rpm: float
    axial_load_n: float
    radial_load_n: float
    contact_angle_deg: float
    fs_hz: float
    duration_s: float
    settle_s: float
    channels: tuple[str, ...]
    sensor: SensorConfig
    seed: int
    strike_min_dip_fraction: float = STRIKE_MIN_DIP_FRACTION
    model_options: dict[str, Any] = dataclasses.field(default_factory=dict)
    speed_profile: dict[str, Any] | None = None
    sequence_id: str = ""
    life_fraction: float | None = None
    rul_s: float | None = None
    integration_method: str = DEFAULT_INTEGRATION_METHOD

    def profile(self) -> SpeedProfile | None:
        """The record's :class:`simcore.operating.SpeedProfile` (None at constant speed)."""
        if self.speed_profile is None:
            return None
        return SpeedProfile(**{k: tuple(v) if isinstance(v, list) else v
                               for k, v in self.speed_profile.items()})

    @property
    def speed_rpm_start(self) -> float:
        """Shaft speed at the record's first sample [rpm]."""
        profile = self.profile()
        return (self.speed_rpm if profile is None
                else float(profile.speed_rpm_at(0.0, self.duration_s)))

    @property
    def speed_rpm_end(self) -> float:
        """Shaft speed at the record's end [rpm]."""
        profile = self.profile()
        return (self.speed_rpm if profile is None
                else float(profile.speed_rpm_at(self.duration_s, self.duration_s)))

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able dict of every field (the orientation as its JSON object; no
        ``speed_profile`` key at constant speed, as before profiles existed, and the sequence
        fields only for a record of a sequence, ``integration_method`` only where it is not the
        default: the plans of other configs are unchanged)."""
        out = dataclasses.asdict(self)
        if self.integration_method == DEFAULT_INTEGRATION_METHOD:
            del out["integration_method"]
        if out["speed_profile"] is None:
            del out["speed_profile"]
        if not self.sequence_id:
            for name in ("sequence_id", "life_fraction", "rul_s"):
                del out[name]
        out["defect_orientation"] = self.defect_orientation.as_dict()
        out["channels"] = list(self.channels)
        out["sensor"] = self.sensor.resolved()
        return out

    def channel_record_id(self, channel: str) -> str:
        """Row id of one channel of this record: ``f"{record_id}-{channel}"``."""
        if channel not in self.channels:
            raise InputError(f"channel: {channel!r} is not a channel of record "
                             f"{self.record_id} ({', '.join(self.channels)})")
        return f"{self.record_id}-{channel}"


def _record_seed(sequence: np.random.SeedSequence) -> int:
    """Non-negative int64 from the first child of a record's SeedSequence."""
    child = np.random.SeedSequence(sequence.entropy, spawn_key=(*sequence.spawn_key, 0),
                                   pool_size=sequence.pool_size)
    return int(child.generate_state(1, dtype=np.uint64)[0]) >> 1


def _profile_uniforms(sequence: np.random.SeedSequence) -> list[float]:
    """The :data:`datagen.config_speed.N_PROFILE_DRAWS` uniforms of a record's speed profile,
    from the second child of its SeedSequence (``spawn_key=(i, 1)``): a stream of their own,
    so that the record's 16 plan draws and its seed do not change."""
    child = np.random.SeedSequence(sequence.entropy, spawn_key=(*sequence.spawn_key, 1),
                                   pool_size=sequence.pool_size)
    return np.random.default_rng(child).random(N_PROFILE_DRAWS).tolist()


def _profile_dict(profile: SpeedProfile) -> dict[str, Any]:
    """A profile's non-None fields, JSON-able (tuples as lists)."""
    return {k: list(v) if isinstance(v, tuple) else v
            for k, v in dataclasses.asdict(profile).items() if v is not None}


def _random_direction(u_z: float, u_phi: float) -> list[float]:
    """A unit vector uniform on the sphere: z = 1 - 2·u_z, azimuth 2·pi·u_phi."""
    z = 1.0 - 2.0 * u_z
    r = math.sqrt(max(0.0, 1.0 - z * z))
    phi = 2.0 * math.pi * u_phi
    return _normalised([r * math.cos(phi), r * math.sin(phi), z])


def _random_quaternion(u1: float, u2: float, u3: float) -> list[float]:
    """Shoemake (1992): a uniform random unit quaternion [w, x, y, z]."""
    a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
    t2, t3 = 2.0 * math.pi * u2, 2.0 * math.pi * u3
    return _normalised([b * math.cos(t3), a * math.sin(t2), a * math.cos(t2), b * math.sin(t3)])


def _normalised(v: list[float]) -> list[float]:
    norm = math.sqrt(math.fsum(x * x for x in v))
    return [x / norm for x in v]


def _defect(config: DatasetConfig, fault_type: str, u: list[float], k: int,
            diameter: float | None = None
            ) -> tuple[float, float, float, float, DefectOrientation, str]:
    """(diameter, depth, length, width, orientation, label) of one record; sizes [m]. The
    diameter is drawn from ``defects.diameter`` unless given (a degradation sequence's)."""
    if fault_type == "normal":
        return 0.0, 0.0, 0.0, 0.0, NoOrientation(), make_label("normal", 0.0)
    defects = config.defects
    assert defects is not None  # guaranteed by validation
    slot = DRAW_SLOTS
    if diameter is None:
        diameter = defects.diameter.metres.draw(u[slot["diameter"]], k)
    if fault_type == "ball":
        q = slot["attitude"]
        orientation: DefectOrientation
        if isinstance(defects.ball_orientation, PitOrientation):
            orientation = defects.ball_orientation
        elif defects.on_track(k):
            orientation = PitOrientation.on_track(
                ON_TRACK_RACE, 2.0 * math.pi * u[slot["track_phase"]],
                _random_quaternion(u[q], u[q + 1], u[q + 2]))
        else:
            orientation = PitOrientation.given(
                _random_direction(u[slot["position"]], u[slot["direction_phi"]]),
                _random_quaternion(u[q], u[q + 1], u[q + 2]))
        return diameter, 0.0, 0.0, 0.0, orientation, make_label("ball", diameter, unit="m")
    depth = defects.depth.metres.draw(u[slot["depth"]], k)
    length = (diameter if defects.length is None
              else defects.length.metres.draw(u[slot["length"]], k))
    width = (diameter if defects.width is None
             else defects.width.metres.draw(u[slot["width"]], k))
    if fault_type == "outer":
        if defects.outer_clock == "random":
            clock = 1 + min(int(12.0 * u[slot["position"]]), 11)
        else:
            clock = int(defects.outer_clock.draw(u[slot["position"]], k))
        return (diameter, depth, length, width, SpallPosition(clock=clock),
                make_label("outer", diameter, clock, unit="m"))
    if defects.inner_angle_deg == "random":
        angle = 360.0 * u[slot["position"]]
    else:
        angle = defects.inner_angle_deg.draw(u[slot["position"]], k)
    return (diameter, depth, length, width, SpallPosition(angle_deg=angle),
            make_label("inner", diameter, unit="m"))


def make_plan(config: DatasetConfig) -> list[RecordSpec]:
    """The deterministic list of record specifications of a config.

    Records class by class (normal, inner, outer, ball), record i drawing :data:`N_DRAWS`
    uniforms from ``default_rng(SeedSequence(seed).spawn(n)[i])``; its simulation seed is the
    first 64-bit word of its SeedSequence's first child, shifted right by one bit (a stream
    independent of the draws); splits by :func:`datagen.splits.stratified_splits` over the run
    ids, per stratum if ``split.stratify`` asks, seeded by the config seed.
    """
    if config.degradation is not None:
        return _sequence_plan(config)
    n = config.n_records
    prefix = config.config_hash[:12]
    sequences = np.random.SeedSequence(config.seed).spawn(n)
    entries = [(ft, k) for ft in FAULT_TYPES for k in range(config.classes[ft])]
    run_ids = [f"{prefix}-run{i:06d}" for i in range(n)]
    rows = []
    for i, ((fault_type, k), sequence) in enumerate(zip(entries, sequences, strict=True)):
        u = np.random.default_rng(sequence).random(N_DRAWS).tolist()
        rows.append(_row(config, i, run_ids[i], fault_type, k, u, _record_seed(sequence),
                         profile_uniforms=_profile_uniforms(sequence)))
    return _with_splits(config, run_ids, rows)


def _row(config: DatasetConfig, i: int, run_id: str, fault_type: str, k: int, u: list[float],
         seed: int, diameter: float | None = None,
         profile_uniforms: list[float] | None = None) -> dict[str, Any]:
    """The fields of record ``i`` (all but its split) from its uniforms ``u``; ``k`` counts the
    cycle specs (the record's class position, or its sequence's index); ``profile_uniforms``
    draw its speed profile (:func:`_profile_uniforms`) where its operating point has one."""
    operating = config.operating
    record = config.record
    slot = DRAW_SLOTS
    n_points = len(operating.points)
    if operating.point_choice == "cycle":
        p = k % n_points
    else:
        p = min(int(u[slot["operating_point"]] * n_points), n_points - 1)
    point = operating.points[p]
    angle = (config.bearing.contact_angle_deg if point.contact_angle_deg is None
             else point.contact_angle_deg)
    diameter, depth, length, width, orientation, label = _defect(config, fault_type, u, k,
                                                                 diameter)
    if point.speed_profile is None:
        speed, profile = point.speed_rpm.draw(u[slot["speed_rpm"]], k), None
    else:
        drawn = point.speed_profile.draw(profile_uniforms, k)
        speed, profile = drawn.mean_rpm_over(record.duration_s), _profile_dict(drawn)
    return dict(
        index=i, record_id=f"{config.config_hash[:12]}-{i:06d}", run_id=run_id,
        fault_type=fault_type, class_position=k, label=label,
        defect_diameter_m=diameter, defect_depth_m=depth, defect_length_m=length,
        defect_width_m=width, defect_orientation=orientation, operating_point=p,
        speed_rpm=speed, speed_profile=profile,
        axial_load_n=point.axial_load_n.draw(u[slot["axial_load_n"]], k),
        radial_load_n=point.radial_load_n.draw(u[slot["radial_load_n"]], k),
        contact_angle_deg=angle, fs_hz=record.fs_hz, duration_s=record.duration_s,
        settle_s=record.settle_s, channels=record.channels, sensor=config.sensor,
        integration_method=record.integration_method,
        model_options=config.model.resolved(), strike_min_dip_fraction=(
            STRIKE_MIN_DIP_FRACTION if config.defects is None
            else config.defects.strike_min_dip_fraction),
        seed=seed)


def _with_splits(config: DatasetConfig, run_ids: list[str], rows: list[dict[str, Any]]
                 ) -> list[RecordSpec]:
    """The specs, each with its run's split (:func:`datagen.splits.stratified_splits`)."""
    split = config.split
    strata = None if split.stratify == "none" else [row[split.stratify] for row in rows]
    splits = stratified_splits(run_ids, strata, split.fractions, config.seed,
                               method=split.method)
    return [RecordSpec(split=splits[row["run_id"]], **row) for row in rows]


def _sequence_plan(config: DatasetConfig) -> list[RecordSpec]:
    """The plan of a run-to-failure config (``[degradation]``), sequence by sequence.

    Sequence s draws :data:`N_DRAWS` uniforms from ``default_rng(SeedSequence(seed).spawn(S)
    [s])``, read by the slots of :data:`DRAW_SLOTS` and shared by all its records (one bearing
    at one operating point, its defect growing in place), with s counting the cycle specs.
    Record j of sequence s (plan index s·N + j) has its own stream
    ``SeedSequence(seed, spawn_key=(s, j + 1))``: its first uniform scatters the size
    (:meth:`~datagen.config_degradation.DegradationConfig.sizes_m`), and its simulation seed is
    taken from it as for any record. The sequence is one run: ``run_id`` = ``sequence_id`` =
    ``f"{config_hash[:12]}-seq{s:06d}"``, split whole.
    """
    degradation = config.degradation
    assert degradation is not None
    prefix = config.config_hash[:12]
    n_per = degradation.records_per_sequence
    run_ids, rows = [], []
    root = np.random.SeedSequence(config.seed)
    for s, sequence in enumerate(root.spawn(degradation.sequences)):
        u = np.random.default_rng(sequence).random(N_DRAWS).tolist()
        streams = [np.random.SeedSequence(root.entropy, spawn_key=(s, j + 1))
                   for j in range(n_per)]
        sizes = degradation.sizes_m([float(np.random.default_rng(r).random())
                                     for r in streams])
        sequence_id = f"{prefix}-seq{s:06d}"
        for j, (stream, size) in enumerate(zip(streams, sizes, strict=True)):
            row = _row(config, s * n_per + j, sequence_id, degradation.fault_type, s, u,
                       _record_seed(stream), diameter=size,
                       profile_uniforms=_profile_uniforms(sequence))
            rows.append(dict(row, sequence_id=sequence_id,
                             life_fraction=degradation.life_fraction(j),
                             rul_s=degradation.rul_s(j)))
            run_ids.append(sequence_id)
    return _with_splits(config, run_ids, rows)


def ball_defect(spec: RecordSpec, bearing: Bearing, quasistatic: QuasiStaticResult
                ) -> BallDefect:
    """The pit of a ball record as simcore takes it, on ball :data:`DEFECT_BALL`.

    An on-track pit's direction is resolved from ``quasistatic``, the solution the record's
    dynamic run starts from (:func:`simcore.defects.pit_direction_on_track` at the spec's race,
    phase and attitude); a given direction is taken as it is.

    Parameters
    ----------
    spec : RecordSpec
        A ball record.
    bearing : Bearing
        The record's bearing, at its contact angle.
    quasistatic : QuasiStaticResult
        The record's quasi-static solution (its operating point, its race control).
    """
    pit = spec.defect_orientation
    if not isinstance(pit, PitOrientation):
        raise InputError(f"{spec.record_id}: a {spec.fault_type} record has no ball pit")
    direction = pit.direction
    if pit.placement == "on_track":
        direction = pit_direction_on_track(quasistatic, bearing, DEFECT_BALL, pit.race,
                                           float(pit.track_phase_rad), pit.attitude)
    return BallDefect(ball=DEFECT_BALL, diameter_m=spec.defect_diameter_m,
                      direction=tuple(direction), attitude=tuple(pit.attitude))


def race_spall(spec: RecordSpec) -> RaceSpall:
    """The spall of an inner- or outer-race record as simcore takes it."""
    position = spec.defect_orientation
    if not isinstance(position, SpallPosition):
        raise InputError(f"{spec.record_id}: a {spec.fault_type} record has no race spall")
    return RaceSpall(race=spec.fault_type, azimuth_deg=position.azimuth_deg,
                     length_m=spec.defect_length_m, width_m=spec.defect_width_m,
                     depth_m=spec.defect_depth_m)


def plan_json(plan: list[RecordSpec]) -> str:
    """Canonical JSON of a plan (sorted keys, no whitespace): equal plans, equal strings."""
    return canonical_json([r.to_dict() for r in plan])


def plan_summary(plan: list[RecordSpec]) -> dict[str, Any]:
    """Counts for ``--dry-run``.

    Returns
    -------
    dict
        ``records``, ``runs``, ``rows`` (one per channel of a record), ``sequences`` (only for
        a run-to-failure plan: ``{split: sequences}``), ``fault_type``,
        ``label``, ``split``, ``split_fault_type`` ({split: {fault_type: n}}), ``simulated_s``
        (settling included) [s], ``recorded_s`` [s] and ``samples`` (per channel, summed).
    """
    fault_types = Counter(r.fault_type for r in plan)
    labels = Counter(r.label for r in plan)
    splits = Counter(r.split for r in plan)
    pairs = Counter((r.split, r.fault_type) for r in plan)
    sequences = {sp: len({r.sequence_id for r in plan if r.split == sp and r.sequence_id})
                 for sp in SPLITS}
    return {
        "records": len(plan),
        "runs": len({r.run_id for r in plan}),
        **({"sequences": {sp: n for sp, n in sequences.items() if n}}
           if any(sequences.values()) else {}),
        "rows": sum(len(r.channels) for r in plan),
        "fault_type": {ft: fault_types[ft] for ft in FAULT_TYPES if fault_types[ft]},
        "label": {lab: labels[lab] for lab in sorted(labels, key=label_sort_key)},
        "split": {sp: splits[sp] for sp in SPLITS if splits[sp]},
        "split_fault_type": {sp: {ft: pairs[sp, ft] for ft in FAULT_TYPES if pairs[sp, ft]}
                             for sp in SPLITS if splits[sp]},
        "simulated_s": math.fsum(r.settle_s + r.duration_s for r in plan),
        "recorded_s": math.fsum(r.duration_s for r in plan),
        "samples": sum(round(r.duration_s * r.fs_hz) for r in plan),
    }
