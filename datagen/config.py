"""Dataset configs: the frozen config dataclasses, the schema and parsers, and the loader.

:func:`load_config` reads a TOML file and :func:`config_from_dict` a parsed document; both
validate the whole config before any work starts and return a frozen :class:`DatasetConfig`.
Every problem is one :class:`~simcore.errors.InputError` line that names the key and the legal
values, e.g. ``demo.toml: operating.radial_load_n.low: must be >= 0 (got -5.0)``. The
``[defects]``, ``[degradation]`` and ``[sensor]`` sections live in
:mod:`datagen.config_defects`, :mod:`datagen.config_degradation` and
:mod:`datagen.config_sensor`, an operating point's ``speed_profile`` in
:mod:`datagen.config_speed`, value specs in :mod:`datagen.distributions`; every key is
described in ``docs/dataset-config.md``. :func:`datagen.plan.make_plan` turns a config into the
records to simulate.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import tomllib
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from datagen.checks import check_string, check_table, config_file, join_key, require
from datagen.config_defects import MIN_DIAMETER_IN, DefectConfig, parse_defects
from datagen.config_degradation import DegradationConfig, parse_degradation
from datagen.config_sensor import SensorCalibration, SensorConfig, parse_sensor_section
from datagen.config_speed import SpeedProfileSpec, check_speed_profiles, parse_speed_profile
from datagen.distributions import ValueSpec, parse_value_spec
from datagen.labels import FAULT_TYPES
from datagen.manifest import config_hash as _hash_of
from datagen.splits import (
    DEFAULT_SPLIT_FRACTIONS,
    SPLIT_METHODS,
    SPLIT_STRATA,
    SPLITS,
    check_fractions,
)
from datagen.tacho import TACHO_CHANNEL
from simcore.bearing import MATERIAL_PARTS, Bearing, bearing_from_dict, load_bearing, preset_names
from simcore.errors import InputError, check_number, short_repr, type_name
from simcore.method_selection import AUTO_METHOD
from simcore.model import (
    BALL_GRADES_LOT_VARIATION_M,
    TRACTION_LAWS,
    ModelOptions,
    ring_and_rotor_mass,
)
from simcore.simulate import CHANNEL_NAMES
from simcore.simulate import SIMULATE_METHODS as METHODS

_MODEL_DEFAULTS = ModelOptions()
#: A dataset's integration method unless ``record.integration_method`` says otherwise: each
#: record runs the explicit pair with the largest stable step per rhs call over the spectrum at
#: its start (simcore.method_selection; rk3x unless another reaches 10% further). On
#: cwru_like_12k the records above about 500 N run rk3x5, 1.07-1.30 times faster than with rk3x;
#: paderborn_like and xjtu_sy_like run rk3x5 throughout, ims_like rk3x (docs/model.md §6).
DEFAULT_INTEGRATION_METHOD = AUTO_METHOD
#: Legal channel names: simcore's housing channels and the tacho (:mod:`datagen.tacho`).
CHANNELS = (*CHANNEL_NAMES, TACHO_CHANNEL)
#: Legal sample rates [Hz].
FS_RANGE_HZ = (1000.0, 200000.0)
#: Longest simulated time per record, settling included [s].
MAX_RECORD_S = 60.0
MAX_RECORDS = 1_000_000
#: Default settling time [s].
DEFAULT_SETTLE_S = 0.1
POINT_CHOICES = ("random", "cycle")


# --------------------------------------------------------------------------------------------
# Config dataclasses, grouped by section
# --------------------------------------------------------------------------------------------
def _bearing_file_dict(bearing: Bearing) -> dict[str, Any]:
    """A bearing's values under the bearing-file keys (``bearing_from_dict`` reads it back)."""
    return {
        "name": bearing.name,
        "source": bearing.source,
        "geometry": dataclasses.asdict(bearing.geometry),
        "material": {part: dataclasses.asdict(getattr(bearing.materials, part))
                     for part in MATERIAL_PARTS},
        "cage": dataclasses.asdict(bearing.cage),
        "housing": dataclasses.asdict(bearing.housing),
        "rotor": dataclasses.asdict(bearing.rotor),
        **({} if bearing.lubricant is None else {"lubricant": dataclasses.asdict(
            bearing.lubricant)}),
    }


@dataclass(frozen=True)
class BearingSpec:
    """The dataset's bearing.

    Attributes
    ----------
    bearing : Bearing
        The validated bearing, with the free contact angle of its file or definition (its
        ``path`` is provenance only: :meth:`resolved` and the hash leave it out).
    contact_angle_deg : float
        The dataset's contact angle [deg]: the override, or the bearing's own.
    reference : str
        How it was given (``preset NAME``, ``path FILE`` or ``inline``), for messages only: it
        is not part of the resolved config or the hash.
    """

    bearing: Bearing
    contact_angle_deg: float
    reference: str = "inline"

    def at(self, contact_angle_deg: float | None = None) -> Bearing:
        """The bearing with a given free contact angle (default: the dataset's)."""
        angle = self.contact_angle_deg if contact_angle_deg is None else contact_angle_deg
        return self.bearing.with_contact_angle(angle)

    def resolved(self) -> dict[str, Any]:
        """The bearing's values under the bearing-file keys, and the dataset's contact angle."""
        return {**_bearing_file_dict(self.bearing), "contact_angle_deg": self.contact_angle_deg}


@dataclass(frozen=True)
class OperatingCondition:
    """One operating point.

    Attributes
    ----------
    speed_rpm : ValueSpec or None
        Inner-ring speed [rpm]; None with a speed profile.
    axial_load_n, radial_load_n : ValueSpec
        Loads on the inner ring [N].
    contact_angle_deg : float or None
        The point's free contact angle [deg]; None: the dataset's.
    speed_profile : SpeedProfileSpec or None
        The prescribed speed over the record (:mod:`datagen.config_speed`); None: constant
        at ``speed_rpm``.
    """

    speed_rpm: ValueSpec | None
    axial_load_n: ValueSpec
    radial_load_n: ValueSpec
    contact_angle_deg: float | None = None
    speed_profile: SpeedProfileSpec | None = None


@dataclass(frozen=True)
class OperatingConfig:
    """The operating conditions.

    Attributes
    ----------
    points : tuple of OperatingCondition
        One condition (the plain form) or the explicit ``[[operating.points]]``.
    point_choice : {"random", "cycle"}
    explicit_points : bool
        Whether the config gave ``points``.
    """

    points: tuple[OperatingCondition, ...]
    point_choice: str = "random"
    explicit_points: bool = False

    def resolved(self, default_angle: float) -> dict[str, Any]:
        """The section with every default filled in; a point's contact angle defaults to
        ``default_angle`` [deg]."""

        def values(c: OperatingCondition) -> dict[str, Any]:
            speed = ({"speed_rpm": c.speed_rpm.resolved()} if c.speed_profile is None
                     else {"speed_profile": c.speed_profile.resolved()})
            return {**speed, "axial_load_n": c.axial_load_n.resolved(),
                    "radial_load_n": c.radial_load_n.resolved()}

        if not self.explicit_points:
            return values(self.points[0])
        return {"points": [{**values(c), "contact_angle_deg": (
            default_angle if c.contact_angle_deg is None else c.contact_angle_deg)}
            for c in self.points], "point_choice": self.point_choice}


@dataclass(frozen=True)
class ClassCounts:
    """Records per fault type."""

    normal: int = 0
    inner: int = 0
    outer: int = 0
    ball: int = 0

    def __getitem__(self, fault_type: str) -> int:
        return getattr(self, fault_type)

    @property
    def total(self) -> int:
        """Records in all classes."""
        return sum(self[ft] for ft in FAULT_TYPES)

    def resolved(self) -> dict[str, int]:
        """``{fault_type: records}`` in :data:`datagen.labels.FAULT_TYPES` order."""
        return {ft: self[ft] for ft in FAULT_TYPES}


@dataclass(frozen=True)
class RecordConfig:
    """Timing and channels of every record.

    Attributes
    ----------
    duration_s : float
        Recorded time [s].
    settle_s : float
        Start-up time simulated and discarded before recording [s].
    fs_hz : float
        Sample rate [Hz].
    channels : tuple of str
        Output channels (:data:`CHANNELS`).
    integration_method : str
        The integrator's method (:data:`simcore.integrator.METHODS`; default
        :data:`DEFAULT_INTEGRATION_METHOD`).
    """

    duration_s: float
    settle_s: float
    fs_hz: float
    channels: tuple[str, ...]
    integration_method: str = DEFAULT_INTEGRATION_METHOD

    @property
    def vibration_channels(self) -> tuple[str, ...]:
        """The channels but the tacho: those simulated and passed through the sensor path."""
        return tuple(ch for ch in self.channels if ch != TACHO_CHANNEL)

    @property
    def samples(self) -> int:
        """Samples per channel, round(duration·fs) (as simcore.simulate records)."""
        return round(self.duration_s * self.fs_hz)

    def resolved(self) -> dict[str, Any]:
        """The section with every default filled in; ``integration_method`` only where it is
        not the default, so that a config without the key keeps its hash (and its records their
        ids) from before the key existed."""
        out = {"duration_s": self.duration_s, "settle_s": self.settle_s, "fs_hz": self.fs_hz,
               "channels": list(self.channels)}
        if self.integration_method != DEFAULT_INTEGRATION_METHOD:
            out["integration_method"] = self.integration_method
        return out


@dataclass(frozen=True)
class ModelConfig:
    """Options of the dynamic model: the keyword arguments of :class:`simcore.model.ModelOptions`
    a config may set (traction law, μ_max [-], u_sat [m/s], ball-race damping λ [s/m], gravity
    [m/s²], the bearing's lubricant on or off, the balls' ISO 3290 grade, the random drag's
    relative RMS [-] and correlation time [s]). Each record seeds the ball diameters and the
    random drag with its own seed (``ModelOptions.seed``)."""

    traction_law: str = _MODEL_DEFAULTS.traction_law
    traction_max: float = _MODEL_DEFAULTS.traction_max
    traction_saturation_speed_m_s: float = _MODEL_DEFAULTS.traction_saturation_speed_m_s
    race_damping_s_m: float = _MODEL_DEFAULTS.race_damping_s_m
    gravity_m_s2: float = _MODEL_DEFAULTS.gravity_m_s2
    lubricant: bool = _MODEL_DEFAULTS.lubricant
    ball_grade: str | None = _MODEL_DEFAULTS.ball_grade
    drag_fluctuation: float = _MODEL_DEFAULTS.drag_fluctuation
    drag_correlation_s: float = _MODEL_DEFAULTS.drag_correlation_s

    def resolved(self) -> dict[str, Any]:
        """The section with every default filled in (also ``ModelOptions``' keyword arguments)."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class SplitConfig:
    """Split fractions [-], method and strata (see :func:`datagen.splits.stratified_splits`)."""

    train: float = DEFAULT_SPLIT_FRACTIONS["train"]
    val: float = DEFAULT_SPLIT_FRACTIONS["val"]
    test: float = DEFAULT_SPLIT_FRACTIONS["test"]
    method: str = "hash"
    stratify: str = "none"

    @property
    def fractions(self) -> dict[str, float]:
        """``{train, val, test}`` fractions [-]."""
        return {name: getattr(self, name) for name in SPLITS}

    def resolved(self) -> dict[str, Any]:
        """The section with every default filled in."""
        return {**self.fractions, "method": self.method, "stratify": self.stratify}


@dataclass(frozen=True)
class DatasetConfig:
    """A validated dataset config (the keys: ``docs/dataset-config.md``).

    Attributes
    ----------
    name, description : str
    seed : int
    shard_size : int
    bearing : BearingSpec
    operating : OperatingConfig
    classes : ClassCounts
        Records per fault type: the ``[classes]`` section, or for a run-to-failure config the
        count its sequences give (derived: :meth:`resolved` leaves it out).
    defects : DefectConfig or None
        None when the config has no ``[defects]`` (only normal records).
    degradation : DegradationConfig or None
        The run-to-failure sequences (``[degradation]``, exclusive with ``[classes]``); None
        for a config of independent records.
    record : RecordConfig
    sensor : SensorConfig
    split : SplitConfig
    model : ModelConfig
    sensor_calibration : SensorCalibration or None
        Where a fitted sensor path came from (``sensor.from`` naming a file written by
        ``python -m datagen.calibrate``, or ``sensor.calibration``); None for other configs.
        :meth:`resolved` holds it as ``sensor.calibration``.
    origin : str
        Where it was loaded from.
    given : dict
        The config as given (the parsed TOML), for the manifest's ``config`` key.
    """

    name: str
    seed: int
    shard_size: int
    bearing: BearingSpec
    operating: OperatingConfig
    classes: ClassCounts
    record: RecordConfig
    sensor: SensorConfig
    split: SplitConfig
    defects: DefectConfig | None = None
    degradation: DegradationConfig | None = None
    description: str = ""
    model: ModelConfig = ModelConfig()
    sensor_calibration: SensorCalibration | None = None
    origin: str = field(default="<dict>", compare=False)
    given: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    @property
    def n_records(self) -> int:
        """Records in the plan."""
        return self.classes.total

    def resolved(self) -> dict[str, Any]:
        """The config with every default filled in and the bearing expanded to its values.

        JSON-able, and itself a valid config: ``config_from_dict(c.resolved())`` resolves to
        the same dict. A fresh dict on every call.
        """
        out: dict[str, Any] = {
            "name": self.name, "description": self.description, "seed": self.seed,
            "shard_size": self.shard_size, "bearing": self.bearing.resolved(),
            "operating": self.operating.resolved(self.bearing.contact_angle_deg),
        }
        if self.degradation is None:
            out["classes"] = self.classes.resolved()
        else:
            out["degradation"] = self.degradation.resolved()
        if self.defects is not None:
            out["defects"] = self.defects.resolved()
        out["record"] = self.record.resolved()
        out["sensor"] = self.sensor.resolved()
        if self.sensor_calibration is not None:
            out["sensor"]["calibration"] = self.sensor_calibration.resolved()
        out["model"] = self.model.resolved()
        out["split"] = self.split.resolved()
        return out

    @cached_property
    def config_hash(self) -> str:
        """sha256 (hex) of the canonical JSON of :meth:`resolved`."""
        return _hash_of(self.resolved())


# --------------------------------------------------------------------------------------------
# Section parsers
# --------------------------------------------------------------------------------------------
_TOP_KEYS = ("name", "description", "seed", "shard_size", "bearing", "operating", "classes",
             "degradation", "defects", "record", "sensor", "model", "split")
_BEARING_INLINE = ("name", "source", "geometry", "material", "cage", "housing", "rotor",
                   "lubricant")
_BEARING_KEYS = ("preset", "path", *_BEARING_INLINE, "contact_angle_deg")
_OPERATING_VALUES = ("speed_rpm", "speed_profile", "axial_load_n", "radial_load_n")
_OPERATING_KEYS = (*_OPERATING_VALUES, "points", "point_choice")
_POINT_KEYS = (*_OPERATING_VALUES, "contact_angle_deg")
_RECORD_KEYS = ("duration_s", "settle_s", "fs_hz", "channels", "integration_method")
_SPLIT_KEYS = (*SPLITS, "method", "stratify")
_ANGLE_BOUNDS = {"low": 0.0, "high": 60.0, "high_open": True}


def _looks_like_path(text: str) -> bool:
    return text.endswith(".toml") or "/" in text or os.sep in text


def _parse_bearing(value: Any, base_dir: Path) -> BearingSpec:
    if isinstance(value, str):
        value = {"path" if _looks_like_path(value) else "preset": value}
    table = check_table("bearing", value, _BEARING_KEYS)
    sources = [k for k in ("preset", "path") if k in table]
    if any(k in table for k in _BEARING_INLINE):
        sources.append("inline")
    if not sources:
        raise InputError("bearing: missing: give preset = NAME, path = FILE, or an inline "
                         "definition (name, geometry, material, cage, housing)")
    if len(sources) > 1:
        raise InputError(f"bearing: give only one of bearing.preset, bearing.path or an inline "
                         f"definition (got {', '.join(sources)})")
    if "preset" in table:
        name = check_string("bearing.preset", table["preset"])
        names = preset_names()
        if name not in names:
            raise InputError(f"bearing.preset: unknown preset {name!r} (legal: "
                             f"{', '.join(names)})")
        bearing = load_bearing(name)
        reference = f"preset {name}"
    elif "path" in table:
        text = table["path"]
        path = config_file("bearing.path", text, base_dir)
        try:
            bearing = load_bearing(path)
        except InputError as exc:
            raise InputError(f"bearing.path: {exc}") from None
        reference = f"path {text}"
    else:
        try:
            bearing = bearing_from_dict({k: table[k] for k in _BEARING_INLINE if k in table},
                                        origin="<inline>")
        except InputError as exc:
            raise InputError(f"bearing.{exc}") from None
        reference = "inline"
    angle = bearing.geometry.contact_angle_deg
    if "contact_angle_deg" in table:
        angle = check_number("bearing.contact_angle_deg", table["contact_angle_deg"],
                             **_ANGLE_BOUNDS, unit="deg")
    return BearingSpec(bearing=bearing, contact_angle_deg=angle, reference=reference)


def _parse_condition(key: str, table: dict[str, Any], with_angle: bool, base_dir: Path
                     ) -> OperatingCondition:
    profile = None
    if "speed_profile" in table:
        profile = parse_speed_profile(f"{key}.speed_profile", table["speed_profile"], base_dir)
    if profile is not None and "speed_rpm" in table:
        raise InputError(f"{key}.speed_rpm: not allowed with a {profile.kind!r} speed_profile "
                         f"(the profile gives the speeds; speed_rpm is for constant speed)")
    speed = None if profile is not None else parse_value_spec(
        f"{key}.speed_rpm", require(key, table, "speed_rpm"), low=0.0, low_open=True, unit="rpm")
    loads = [parse_value_spec(join_key(key, name), table.get(name, 0.0), low=0.0, unit="N")
             for name in ("axial_load_n", "radial_load_n")]
    angle = None
    if with_angle and "contact_angle_deg" in table:
        angle = check_number(f"{key}.contact_angle_deg", table["contact_angle_deg"],
                             **_ANGLE_BOUNDS, unit="deg")
    return OperatingCondition(speed, loads[0], loads[1], angle, profile)


def _check_loaded(operating: OperatingConfig, bearing: BearingSpec, model: ModelConfig) -> None:
    """Every operating condition must load the bearing: at its lowest axial and radial loads,
    with the rotor's weight when gravity is on, the inner ring would otherwise float in the
    clearance (or at speed, with no equilibrium the quasi-static start could find)."""
    options = ModelOptions(**model.resolved())
    weight = ring_and_rotor_mass(bearing.bearing, options) * options.gravity_m_s2
    for i, point in enumerate(operating.points):
        key = f"operating.points[{i}]" if operating.explicit_points else "operating"
        lowest = point.axial_load_n.support()[0] + point.radial_load_n.support()[0] + weight
        if lowest <= 0.0:
            raise InputError(
                f"{key}.radial_load_n: the bearing carries no load at the lowest axial_load_n "
                f"and radial_load_n (both 0 N) with model.gravity_m_s2 = "
                f"{options.gravity_m_s2:g}: give either load a lower bound > 0, or switch "
                f"gravity on with a [rotor] mass in the bearing file")


def _parse_operating(value: Any, base_dir: Path) -> OperatingConfig:
    table = check_table("operating", value, _OPERATING_KEYS)
    if "points" not in table:
        if "point_choice" in table:
            raise InputError("operating.point_choice: only allowed together with "
                             "operating.points")
        return OperatingConfig((_parse_condition("operating", table, False, base_dir),))
    for name in _OPERATING_VALUES:
        if name in table:
            raise InputError(f"operating.{name}: not allowed together with operating.points "
                             f"(give it in each point)")
    points = table["points"]
    if not isinstance(points, list) or not points:
        raise InputError(f"operating.points: must be a non-empty list of tables (got "
                         f"{short_repr(points)})")
    conditions = tuple(
        _parse_condition(f"operating.points[{i}]",
                         check_table(f"operating.points[{i}]", p, _POINT_KEYS), True, base_dir)
        for i, p in enumerate(points))
    choice = check_string("operating.point_choice", table.get("point_choice", "random"),
                          POINT_CHOICES)
    return OperatingConfig(conditions, choice, explicit_points=True)


def _parse_classes(value: Any) -> ClassCounts:
    table = check_table("classes", value, FAULT_TYPES)
    counts = {ft: check_number(f"classes.{ft}", table.get(ft, 0), integer=True, low=0,
                               high=MAX_RECORDS) for ft in FAULT_TYPES}
    total = sum(counts.values())
    if total == 0:
        raise InputError(f"classes: at least one of {', '.join(FAULT_TYPES)} must be > 0 "
                         f"(got all zero)")
    if total > MAX_RECORDS:
        raise InputError(f"classes: at most {MAX_RECORDS} records in total (got {total})")
    return ClassCounts(**counts)


def _parse_classes_or_degradation(data: dict[str, Any], bearing: BearingSpec
                                  ) -> tuple[ClassCounts, DegradationConfig | None]:
    """``[classes]`` (independent records) or ``[degradation]`` (run-to-failure sequences):
    exactly one of the two."""
    if "degradation" not in data:
        if "classes" not in data:
            raise InputError("classes: missing required table (or [degradation] for a "
                             "run-to-failure dataset)")
        return _parse_classes(data["classes"]), None
    if "classes" in data:
        raise InputError("degradation: not allowed together with [classes] (the records of a "
                         "run-to-failure dataset are its sequences: remove [classes], or "
                         "[degradation] for independent records)")
    degradation = parse_degradation(data["degradation"], bearing.bearing,
                                    min_diameter_in=MIN_DIAMETER_IN, max_records=MAX_RECORDS)
    return ClassCounts(**{degradation.fault_type: degradation.n_records}), degradation


def _parse_record(value: Any) -> RecordConfig:
    table = check_table("record", value, _RECORD_KEYS)
    duration = check_number("record.duration_s", require("record", table, "duration_s"), low=0.0,
                            low_open=True, unit="s")
    settle = check_number("record.settle_s", table.get("settle_s", DEFAULT_SETTLE_S), low=0.0,
                          unit="s")
    fs = check_number("record.fs_hz", require("record", table, "fs_hz"), low=FS_RANGE_HZ[0],
                      high=FS_RANGE_HZ[1], unit="Hz")
    channels = table.get("channels", ["housing_z_accel"])
    if not isinstance(channels, list) or not channels:
        raise InputError(f"record.channels: must be a non-empty list of channel names (legal: "
                         f"{', '.join(CHANNELS)}; got {short_repr(channels)})")
    for i, name in enumerate(channels):
        if not isinstance(name, str) or name not in CHANNELS:
            raise InputError(f"record.channels[{i}]: unknown channel {short_repr(name)} (legal: "
                             f"{', '.join(CHANNELS)})")
    duplicates = sorted(name for name, n in Counter(channels).items() if n > 1)
    if duplicates:
        raise InputError(f"record.channels: channel {duplicates[0]!r} is listed twice")
    if channels == [TACHO_CHANNEL]:
        raise InputError(f"record.channels: {TACHO_CHANNEL!r} needs a housing channel beside it "
                         f"(legal: {', '.join(CHANNEL_NAMES)})")
    if settle + duration > MAX_RECORD_S:
        raise InputError(f"record.duration_s: settle_s + duration_s must be <= "
                         f"{MAX_RECORD_S:g} s per record (got {settle + duration:g} s)")
    if round(duration * fs) < 1:
        raise InputError(f"record.duration_s: gives no sample at fs_hz = {fs:g} "
                         f"(got {duration!r} s)")
    method = check_string("record.integration_method",
                          table.get("integration_method", DEFAULT_INTEGRATION_METHOD), METHODS)
    return RecordConfig(duration, settle, fs, tuple(channels), method)


def _parse_model(value: Any) -> ModelConfig:
    table = check_table("model", value, tuple(f.name for f in dataclasses.fields(ModelConfig)))
    d = ModelConfig()
    law = check_string("model.traction_law", table.get("traction_law", d.traction_law),
                       tuple(TRACTION_LAWS))
    mu = check_number("model.traction_max", table.get("traction_max", d.traction_max),
                      low=0.0, low_open=True, high=1.0)
    u_sat = check_number("model.traction_saturation_speed_m_s",
                         table.get("traction_saturation_speed_m_s",
                                   d.traction_saturation_speed_m_s),
                         low=0.0, low_open=True, high=10.0, unit="m/s")
    damping = check_number("model.race_damping_s_m",
                           table.get("race_damping_s_m", d.race_damping_s_m),
                           low=0.0, high=10.0, unit="s/m")
    gravity = check_number("model.gravity_m_s2", table.get("gravity_m_s2", d.gravity_m_s2),
                           low=0.0, high=100.0, unit="m/s²")
    lubricant = table.get("lubricant", d.lubricant)
    if not isinstance(lubricant, bool):
        raise InputError(f"model.lubricant: must be true or false (got {short_repr(lubricant)})")
    grade = table.get("ball_grade", d.ball_grade)
    if grade is not None:
        grade = check_string("model.ball_grade", grade, tuple(BALL_GRADES_LOT_VARIATION_M))
    fluctuation = check_number("model.drag_fluctuation",
                               table.get("drag_fluctuation", d.drag_fluctuation),
                               low=0.0, high=10.0)
    correlation = check_number("model.drag_correlation_s",
                               table.get("drag_correlation_s", d.drag_correlation_s),
                               low=1e-5, high=10.0, unit="s")
    return ModelConfig(law, float(mu), float(u_sat), float(damping), float(gravity), lubricant,
                       grade, float(fluctuation), float(correlation))


def _parse_split(value: Any) -> SplitConfig:
    table = check_table("split", value, _SPLIT_KEYS)
    fractions = check_fractions({name: require("split", table, name) for name in SPLITS},
                                key="split")
    method = check_string("split.method", table.get("method", "hash"), SPLIT_METHODS)
    stratify = check_string("split.stratify", table.get("stratify", "none"), SPLIT_STRATA)
    return SplitConfig(**fractions, method=method, stratify=stratify)


def _parse(data: Any, origin: str, base_dir: Path) -> DatasetConfig:
    if not isinstance(data, dict):
        raise InputError(f"config: must be a table (got {type_name(data)})")
    check_table("", data, _TOP_KEYS)
    name = check_string("name", require("", data, "name"))
    if not name.strip() or not name.isprintable():
        raise InputError(f"name: must be a non-empty single-line string (got {name!r})")
    description = check_string("description", data.get("description", ""))
    seed = check_number("seed", require("", data, "seed"), integer=True, low=0, high=2**63 - 1)
    shard_size = check_number("shard_size", require("", data, "shard_size"), integer=True, low=1,
                              high=MAX_RECORDS)
    bearing = _parse_bearing(require("", data, "bearing", "table"), base_dir)
    operating = _parse_operating(require("", data, "operating", "table"), base_dir)
    classes, degradation = _parse_classes_or_degradation(data, bearing)
    defects = None
    if degradation is not None:
        defects = parse_defects(data.get("defects", {}), bearing.bearing,
                                sized_by="degradation")
    elif "defects" in data:
        defects = parse_defects(data["defects"], bearing.bearing)
    else:
        faulty = [ft for ft in FAULT_TYPES if ft != "normal" and classes[ft] > 0]
        if faulty:
            raise InputError(f"defects: missing required table (classes.{faulty[0]} = "
                             f"{classes[faulty[0]]} needs defect sizes)")
    record = _parse_record(require("", data, "record", "table"))
    sensor, calibration = parse_sensor_section(data.get("sensor", {}), record.fs_hz,
                                               record.vibration_channels, base_dir)
    check_speed_profiles([(f"operating.points[{i}].speed_profile" if operating.explicit_points
                           else "operating.speed_profile", p.speed_profile)
                          for i, p in enumerate(operating.points)], record.fs_hz,
                         sensor.speed_fluctuation)
    model = _parse_model(data.get("model", {}))
    _check_loaded(operating, bearing, model)
    split = _parse_split(data["split"]) if "split" in data else SplitConfig()
    if degradation is not None and split.stratify == "label":
        raise InputError("split.stratify: must be none or fault_type with [degradation] (got "
                         "'label': a sequence's labels change as its defect grows, and a "
                         "sequence is split whole)")
    return DatasetConfig(name=name, description=description, seed=seed, shard_size=shard_size,
                         bearing=bearing, operating=operating, classes=classes, defects=defects,
                         degradation=degradation, record=record, sensor=sensor, split=split,
                         model=model,
                         sensor_calibration=calibration, origin=origin,
                         given=copy.deepcopy(data))


def _one_line(message: str) -> str:
    return message.replace("\r", "\\r").replace("\n", "\\n")


def config_from_dict(data: Mapping[str, Any], origin: str = "<dict>", *,
                     base_dir: str | os.PathLike | None = None) -> DatasetConfig:
    """Validate a parsed config and build a :class:`DatasetConfig`.

    Parameters
    ----------
    data : mapping
        The parsed TOML document (or :meth:`DatasetConfig.resolved` of a config).
    origin : str
        Where it came from (kept on the config).
    base_dir : path-like, optional
        Directory for relative bearing paths; default the directory of ``origin`` if it names a
        file, else the current directory.

    Raises
    ------
    InputError
        On the first problem found, one line naming the key.
    """
    if base_dir is None:
        origin_path = Path(origin)
        base_dir = origin_path.parent if origin_path.is_file() else Path.cwd()
    try:
        return _parse(dict(data) if isinstance(data, Mapping) else data, origin, Path(base_dir))
    except InputError as exc:
        raise InputError(_one_line(str(exc))) from None


def load_config(path: str | os.PathLike) -> DatasetConfig:
    """Load and validate a dataset config file.

    Raises
    ------
    InputError
        Missing or unreadable file, invalid TOML, or any invalid key; the message starts with
        the file name.
    """
    path = Path(path)
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"config: no such file {str(path)!r}") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(_one_line(f"{path.name}: not valid TOML ({exc})")) from None
    except OSError as exc:
        raise InputError(f"config: cannot read {str(path)!r}: {exc.strerror}") from None
    try:
        return config_from_dict(data, origin=str(path), base_dir=path.resolve().parent)
    except InputError as exc:
        raise InputError(f"{path.name}: {exc}") from None


