"""Dataset configs and their plans (datagen.config, datagen.plan, datagen.distributions):
presets, plan determinism, distributions, orientations, splits of a plan, bad configs."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tomllib
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from conftest import NIU_CONDITIONS, NIU_SPEED_RPM
from datagen.config import CHANNELS, config_from_dict, load_config
from datagen.labels import FAULT_TYPES, parse_label
from datagen.manifest import canonical_json, config_hash
from datagen.orientation import NoOrientation, PitOrientation, SpallPosition
from datagen.plan import (
    DRAW_SLOTS,
    N_DRAWS,
    RecordSpec,
    ball_defect,
    make_plan,
    plan_json,
    plan_summary,
    race_spall,
)
from datagen.splits import SPLITS, assign_splits
from simcore.cwru import INCH_M
from simcore.defects import pit_direction_at_contact
from simcore.errors import InputError
from simcore.quasistatic import solve_quasistatic

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
PRESETS = ("demo", "cwru_like_12k", "niu2017")


# --------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------
def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}"
                               for k, v in value.items()) + "}"
    raise TypeError(value)


def dump_toml(data: dict) -> str:
    """Minimal TOML writer: top-level scalars, then one [section] per table (inline below)."""
    lines = [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in data.items()
             if not isinstance(v, dict)]
    for key, section in data.items():
        if isinstance(section, dict):
            lines.append(f"[{_toml_key(key)}]")
            lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in section.items()]
    return "\n".join(lines) + "\n"


def reversed_keys(obj):
    """The same document with every table's keys in reverse order (lists keep their order)."""
    if isinstance(obj, dict):
        return {k: reversed_keys(obj[k]) for k in reversed(list(obj))}
    if isinstance(obj, list):
        return [reversed_keys(v) for v in obj]
    return obj


def write(tmp_path: Path, data: dict, name: str = "config.toml") -> Path:
    path = tmp_path / name
    path.write_text(dump_toml(data), encoding="utf-8")
    return path


BASE = {
    "name": "unit",
    "seed": 7,
    "shard_size": 4,
    "bearing": {"preset": "cwru_6205_de"},
    "operating": {"speed_rpm": 1797.0, "axial_load_n": 0.0,
                  "radial_load_n": {"distribution": "uniform", "low": 300.0, "high": 600.0}},
    "classes": {"normal": 2, "inner": 2, "outer": 2, "ball": 2},
    "defects": {"diameter_in": [0.007, 0.014]},
    "record": {"duration_s": 0.1, "settle_s": 0.05, "fs_hz": 12000.0,
               "channels": ["housing_z_accel", "housing_y_accel"]},
    "sensor": {"modes": [{"frequency_hz": 3000.0, "damping_ratio": 0.05}],
               "sensor_noise_rms": {"housing_z_accel": 0.01}},
    "split": {"train": 0.5, "val": 0.25, "test": 0.25},
}


def base(**sections) -> dict:
    data = copy.deepcopy(BASE)
    data.update(copy.deepcopy(sections))
    return data


def plan_of(data: dict) -> list[RecordSpec]:
    return make_plan(config_from_dict(data))


@pytest.fixture(scope="module")
def presets():
    return {name: load_config(CONFIGS / f"{name}.toml") for name in PRESETS}


# --------------------------------------------------------------------------------------------
# Presets
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", PRESETS)
def test_preset_loads_resolves_and_plans(presets, name):
    config = presets[name]
    resolved = config.resolved()
    text = canonical_json(resolved)  # JSON-able, no NaN
    assert config.config_hash == config_hash(resolved)
    # The resolved config is itself a valid config that resolves to itself.
    again = config_from_dict(json.loads(text))
    assert again.resolved() == resolved and again.config_hash == config.config_hash
    plan = make_plan(config)
    assert plan_json(make_plan(again)) == plan_json(plan)

    assert len(plan) == config.n_records
    counts = Counter(r.fault_type for r in plan)
    assert {ft: counts[ft] for ft in FAULT_TYPES} == config.classes.resolved()
    # Class by class in FAULT_TYPES order, indices 0..n-1.
    order = [FAULT_TYPES.index(r.fault_type) for r in plan]
    assert order == sorted(order)
    assert [r.index for r in plan] == list(range(len(plan)))
    ids = [r.record_id for r in plan]
    assert ids == [f"{config.config_hash[:12]}-{i:06d}" for i in range(len(plan))]
    assert len(set(ids)) == len(ids) and len({r.run_id for r in plan}) == len(plan)
    assert not set(ids) & {r.run_id for r in plan}
    for r in plan:
        info = parse_label(r.label)
        assert info.fault_type == r.fault_type
        if r.fault_type != "normal":
            assert info.diameter_m == pytest.approx(r.defect_diameter_m, abs=0.0006 * INCH_M)
        assert r.seed >= 0 and r.seed < 2**63
    summary = plan_summary(plan)
    assert summary["records"] == len(plan) == summary["runs"]
    assert summary["fault_type"] == {ft: n for ft, n in config.classes.resolved().items() if n}
    assert sum(summary["split"].values()) == len(plan)
    assert json.dumps(summary)


@pytest.mark.parametrize("name", PRESETS)
def test_preset_plan_is_identical_across_calls_and_key_orders(presets, tmp_path, name):
    path = CONFIGS / f"{name}.toml"
    first = plan_json(make_plan(load_config(path)))
    assert plan_json(make_plan(load_config(path))) == first
    with path.open("rb") as fh:
        data = tomllib.load(fh)
    reordered = reversed_keys(data)
    assert list(reordered) != list(data)
    config = load_config(write(tmp_path, reordered, f"{name}.toml"))
    assert config.config_hash == presets[name].config_hash
    assert plan_json(make_plan(config)) == first


def test_plan_is_the_same_in_another_process(presets, tmp_path):
    """No dependence on hash randomisation, the working directory or import order."""
    script = ("import hashlib, sys; from datagen.config import load_config; "
              "from datagen.plan import make_plan, plan_json; "
              "print(hashlib.sha256(plan_json(make_plan(load_config(sys.argv[1])))"
              ".encode()).hexdigest())")
    here = hashlib.sha256(plan_json(make_plan(presets["niu2017"])).encode()).hexdigest()
    root = str(CONFIGS.parent)
    for hash_seed in ("1", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed,
               "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")])}
        out = subprocess.run([sys.executable, "-c", script, str(CONFIGS / "niu2017.toml")],
                             cwd=tmp_path, env=env, capture_output=True, text=True, check=True)
        assert out.stdout.strip() == here


def test_demo_preset(presets):
    config = presets["demo"]
    plan = make_plan(config)
    summary = plan_summary(plan)
    assert config.bearing.bearing.name == "cwru_6205_de" and config.seed == 2026
    assert config.shard_size == 8 and config.record.fs_hz == 12000.0
    assert (config.record.duration_s, config.record.settle_s) == (0.52, 0.05)
    # Three whole 2048-sample windows per record.
    assert config.record.samples // 2048 == 3
    assert config.split.fractions == {"train": 0.5, "val": 0.25, "test": 0.25}
    assert set(summary["fault_type"]) == set(FAULT_TYPES)
    # Budget: <= 4 min on 2 cores at 0.24 simulated s per CPU s: under 115 s simulated.
    assert summary["simulated_s"] <= 115.0
    # Quota per fault type: every class appears in every split, 20/10/10.
    for split, n in (("train", 20), ("val", 10), ("test", 10)):
        assert summary["split_fault_type"][split] == {ft: n for ft in FAULT_TYPES}
    assert {r.label for r in plan} == {"Normal", "IR014", "OR014@6", "B014"}
    # CWRU's four speeds, each with its load range, 10 records of every class at each.
    ranges = {1797.0: (300, 400), 1772.0: (400, 500), 1750.0: (500, 600), 1730.0: (600, 700)}
    assert set(Counter((r.fault_type, r.speed_rpm) for r in plan).values()) == {10}
    assert all(ranges[r.speed_rpm][0] <= r.radial_load_n <= ranges[r.speed_rpm][1]
               and r.axial_load_n == 0.0 for r in plan)
    assert [m.frequency_hz for m in config.sensor.modes] == [3500.0]
    assert config.sensor.background() == {"housing_z_accel": 5.0e-7}
    assert config.sensor.sensor_noise() == {"housing_z_accel": 0.0015}
    assert config.model.traction_saturation_speed_m_s == 0.1
    # Three in four ball records start on the contact track: exactly 30 of 40.
    ball = [r for r in plan if r.fault_type == "ball"]
    on_track = [r for r in ball if r.defect_orientation.placement == "on_track"]
    assert len(on_track) == 30 and len(ball) == 40


def test_cwru_like_preset_is_balanced(presets):
    plan = make_plan(presets["cwru_like_12k"])
    ranges = {1797.0: (300, 400), 1772.0: (400, 500), 1750.0: (500, 600), 1730.0: (600, 700)}
    pairs = Counter((r.label, r.speed_rpm) for r in plan)
    assert {speed for _, speed in pairs} == set(ranges)
    assert len({r.label for r in plan}) == 10  # Normal, IR/OR@6/B x 007/014/021
    assert set(pairs.values()) == {10}
    for r in plan:
        low, high = ranges[r.speed_rpm]
        assert low <= r.radial_load_n <= high
        assert r.duration_s == 1.0 and r.fs_hz == 12000.0
        if r.fault_type == "outer":
            assert r.defect_orientation == SpallPosition(clock=6) and r.label.endswith("@6")
            assert r.defect_orientation.as_dict() == {"clock": 6}


def test_niu2017_preset_conditions(presets):
    config = presets["niu2017"]
    plan = make_plan(config)
    assert config.bearing.bearing.name == "niu2017"
    expected = {(NIU_SPEED_RPM, fa, fr, angle) for fa, fr, angle in NIU_CONDITIONS.values()}
    got = Counter((r.speed_rpm, r.axial_load_n, r.radial_load_n, r.contact_angle_deg)
                  for r in plan if r.fault_type == "ball")
    assert set(got) == expected and set(got.values()) == {40}
    for r in plan:
        point = config.operating.points[r.operating_point]
        assert point.contact_angle_deg == r.contact_angle_deg
        assert config.bearing.at(r.contact_angle_deg).geometry.contact_angle_deg == (
            r.contact_angle_deg)
        if r.fault_type == "ball":
            assert r.label == "B118" and r.defect_diameter_m == 3e-3
    assert {r.fault_type for r in plan} == {"normal", "ball"}


# --------------------------------------------------------------------------------------------
# Determinism scheme
# --------------------------------------------------------------------------------------------
def test_plan_follows_the_documented_streams():
    data = base(operating={"speed_rpm": {"distribution": "uniform", "low": 1000.0,
                                         "high": 2000.0},
                           "radial_load_n": [100.0, 200.0, 300.0]})
    plan = plan_of(data)
    n = len(plan)
    sequences = np.random.SeedSequence(data["seed"]).spawn(n)
    for i, r in enumerate(plan):
        u = np.random.default_rng(sequences[i]).random(N_DRAWS)
        assert r.speed_rpm == 1000.0 + float(u[DRAW_SLOTS["speed_rpm"]]) * 1000.0
        assert r.radial_load_n == [100.0, 200.0, 300.0][int(u[DRAW_SLOTS["radial_load_n"]]
                                                            * 3)]
        child = np.random.SeedSequence(data["seed"], spawn_key=(i, 0))
        assert r.seed == int(child.generate_state(1, dtype=np.uint64)[0]) >> 1


def test_one_spec_changes_only_its_own_field():
    plan = plan_of(base())
    other = plan_of(base(operating={**BASE["operating"], "radial_load_n": {
        "distribution": "normal", "mean": 450.0, "std": 50.0, "low": 300.0, "high": 600.0}}))
    assert [r.radial_load_n for r in plan] != [r.radial_load_n for r in other]
    assert {r.record_id for r in plan}.isdisjoint(r.record_id for r in other)
    for a, b in zip(plan, other, strict=True):
        assert (a.speed_rpm, a.defect_diameter_m, a.defect_orientation, a.seed, a.label) == (
            b.speed_rpm, b.defect_diameter_m, b.defect_orientation, b.seed, b.label)


def test_draw_slots_are_distinct_and_independent():
    slots = dict(DRAW_SLOTS)
    attitude = slots.pop("attitude")
    used = [*slots.values(), attitude, attitude + 1, attitude + 2]
    assert len(set(used)) == len(used) and max(used) < N_DRAWS
    plan = plan_of(base(classes={"normal": N_LARGE}, operating={
        "speed_rpm": {"distribution": "uniform", "low": 1000.0, "high": 2000.0},
        "axial_load_n": {"distribution": "uniform", "low": 0.0, "high": 1.0},
        "radial_load_n": {"distribution": "uniform", "low": 100.0, "high": 101.0}}))
    columns = np.array([[r.speed_rpm, r.axial_load_n, r.radial_load_n] for r in plan]).T
    corr = np.corrcoef(columns)
    # Independent fields: |r| < 5/sqrt(n) = 0.11.
    assert np.all(np.abs(corr[np.triu_indices(3, 1)]) < 5 / math.sqrt(N_LARGE))


def test_integers_and_floats_hash_alike():
    ints = base(seed=7, operating={"speed_rpm": 1797, "axial_load_n": 0, "radial_load_n": [300,
                                                                                          600]},
                record={"duration_s": 1, "settle_s": 0, "fs_hz": 12000})
    floats = base(seed=7.0, operating={"speed_rpm": 1797.0, "axial_load_n": 0.0,
                                       "radial_load_n": [300.0, 600.0]},
                  record={"duration_s": 1.0, "settle_s": 0.0, "fs_hz": 12000.0})
    assert config_from_dict(ints).config_hash == config_from_dict(floats).config_hash
    assert plan_json(plan_of(ints)) == plan_json(plan_of(floats))


def test_seed_and_content_change_the_plan():
    plan = plan_json(plan_of(base()))
    assert plan_json(plan_of(base(seed=8))) != plan
    assert plan_json(plan_of(base(description="other"))) != plan  # ids carry the hash


def test_ordering_is_class_by_class_whatever_the_classes_key_order():
    data = base(classes={"ball": 3, "normal": 1, "outer": 2})
    plan = plan_of(data)
    assert [r.fault_type for r in plan] == ["normal", "outer", "outer", "ball", "ball", "ball"]
    assert [r.class_position for r in plan] == [0, 0, 1, 0, 1, 2]


# --------------------------------------------------------------------------------------------
# Splits
# --------------------------------------------------------------------------------------------
N_LARGE = 2000


def _large(split: dict, **extra) -> dict:
    return base(classes={"normal": 500, "inner": 500, "outer": 500, "ball": 500},
                split=split, **extra)


def test_hash_splits_by_run_with_binomial_fractions():
    fractions = {"train": 0.7, "val": 0.15, "test": 0.15}
    config = config_from_dict(_large(fractions))
    plan = make_plan(config)
    assert len(plan) == N_LARGE
    expected = assign_splits([r.run_id for r in plan], fractions, seed=config.seed)
    assert all(r.split == expected[r.run_id] for r in plan)
    got = Counter(r.split for r in plan)
    for name, f in fractions.items():
        # 4 binomial standard deviations: 0.041 for train, 0.032 for val and test.
        assert abs(got[name] / N_LARGE - f) < 4 * math.sqrt(f * (1 - f) / N_LARGE)


@pytest.mark.parametrize("stratify", ["none", "fault_type", "label"])
def test_quota_splits_are_exact(stratify):
    fractions = {"train": 0.6, "val": 0.3, "test": 0.1}
    plan = plan_of(_large({**fractions, "method": "quota", "stratify": stratify}))
    got = Counter(r.split for r in plan)
    key = {"none": None, "fault_type": "fault_type", "label": "label"}[stratify]
    strata = 1 if key is None else len({getattr(r, key) for r in plan})
    for name in SPLITS:  # exact to one run per stratum
        assert abs(got[name] - fractions[name] * N_LARGE) <= strata
    if key is not None:
        for value in {getattr(r, key) for r in plan}:
            group = [r for r in plan if getattr(r, key) == value]
            counts = Counter(r.split for r in group)
            for name in SPLITS:
                assert abs(counts[name] - fractions[name] * len(group)) <= 1


# --------------------------------------------------------------------------------------------
# Distributions
# --------------------------------------------------------------------------------------------
def _loads(spec) -> list[float]:
    plan = plan_of(base(classes={"normal": N_LARGE},
                        operating={"speed_rpm": 1797.0, "radial_load_n": spec}))
    return [r.radial_load_n for r in plan]


def test_uniform_values_stay_in_range():
    values = _loads({"distribution": "uniform", "low": 100.0, "high": 900.0})
    assert all(100.0 <= v <= 900.0 for v in values)
    assert min(values) < 110.0 and max(values) > 890.0
    # Mean of U(100, 900): 500, standard error 800/sqrt(12·2000) = 5.2; 5 of them.
    assert abs(statistics.fmean(values) - 500.0) < 26.0


def test_normal_is_truncated_not_clipped():
    values = _loads({"distribution": "normal", "mean": 500.0, "std": 100.0, "low": 300.0,
                     "high": 700.0})
    assert all(300.0 <= v <= 700.0 for v in values)
    assert 300.0 not in values and 700.0 not in values
    # N(500, 100²) truncated at ±2σ: std 88.0; standard error of the mean 2.0, 5 of them.
    assert abs(statistics.fmean(values) - 500.0) < 10.0
    assert statistics.pstdev(values) == pytest.approx(88.0, rel=0.05)
    # Far in the upper tail (the inverse CDF works from the accurate lower tail).
    tail = _loads({"distribution": "normal", "mean": 0.0, "std": 1.0, "low": 5.0, "high": 6.0})
    assert all(5.0 <= v <= 6.0 for v in tail) and 5.0 not in tail
    assert 5.1 < statistics.median(tail) < 5.3  # exact median 5.134


def test_list_values_are_drawn_from_the_list():
    speeds = [1730.0, 1750.0, 1772.0, 1797.0]
    plan = plan_of(base(classes={"normal": N_LARGE}, operating={"speed_rpm": speeds,
                                                                "radial_load_n": 300.0}))
    counts = Counter(r.speed_rpm for r in plan)
    assert set(counts) == set(speeds)
    # Binomial(2000, 1/4): 500 ± 19.4; 5 standard deviations.
    assert all(abs(n - 500) < 97 for n in counts.values())


def test_cycle_values_follow_the_class_position():
    plan = plan_of(base(classes={"inner": 7, "ball": 5},
                        defects={"diameter_m": {"distribution": "cycle",
                                                "values": [1e-4, 2e-4, 3e-4]}}))
    for r in plan:
        assert r.defect_diameter_m == [1e-4, 2e-4, 3e-4][r.class_position % 3]


def test_random_ball_orientations_are_unit_and_isotropic():
    plan = plan_of(base(classes={"ball": N_LARGE}, defects={"diameter_m": 3e-4}))
    directions = np.array([r.defect_orientation.direction for r in plan])
    attitudes = np.array([r.defect_orientation.attitude for r in plan])
    assert np.allclose(np.linalg.norm(directions, axis=1), 1.0, atol=1e-12)
    assert np.allclose(np.linalg.norm(attitudes, axis=1), 1.0, atol=1e-12)
    # Uniform on the sphere: each component has mean 0, variance 1/3 (standard error 0.0129)
    # and E[x²] = 1/3 with variance 4/45 (standard error 0.0067); 5 standard errors.
    assert np.all(np.abs(directions.mean(axis=0)) < 5 * math.sqrt(1 / 3 / N_LARGE))
    assert np.all(np.abs((directions**2).mean(axis=0) - 1 / 3) < 5 * math.sqrt(4 / 45 / N_LARGE))
    # Uniform unit quaternions: each component mean 0, E[q_k²] = 1/4 (variance 1/4 and 1/48).
    assert np.all(np.abs(attitudes.mean(axis=0)) < 5 * math.sqrt(1 / 4 / N_LARGE))
    assert np.all(np.abs((attitudes**2).mean(axis=0) - 1 / 4) < 5 * math.sqrt(1 / 48 / N_LARGE))


def test_fixed_ball_orientation_is_normalised_and_applied():
    plan = plan_of(base(classes={"ball": 3}, defects={
        "diameter_in": 0.007, "ball_orientation": {"direction": [0, 0, 2],
                                                   "attitude": [2, 0, 0, 0]}}))
    assert all(r.defect_orientation.as_dict() == {"direction": [0.0, 0.0, 1.0],
                                                  "attitude": [1.0, 0.0, 0.0, 0.0]}
               for r in plan)


def test_outer_clock_and_inner_angle():
    plan = plan_of(base(classes={"outer": 400, "inner": 400}, defects={
        "diameter_in": 0.014, "outer_clock": "random", "inner_angle_deg": "random"}))
    clocks = Counter(r.defect_orientation.clock for r in plan if r.fault_type == "outer")
    assert set(clocks) == set(range(1, 13))
    assert all(r.label == f"OR014@{r.defect_orientation.clock}" for r in plan
               if r.fault_type == "outer")
    angles = [r.defect_orientation.angle_deg for r in plan if r.fault_type == "inner"]
    assert all(0.0 <= a < 360.0 for a in angles) and max(angles) - min(angles) > 340.0
    listed = plan_of(base(classes={"outer": 200}, defects={"diameter_in": 0.021,
                                                           "outer_clock": [3, 12]}))
    assert {r.label for r in listed} == {"OR021@3", "OR021@12"}


def test_race_spall_defaults_and_overrides():
    plan = plan_of(base(classes={"inner": 1, "outer": 1, "ball": 1, "normal": 1}))
    for r in plan:
        if r.fault_type in ("inner", "outer"):
            assert r.defect_depth_m == pytest.approx(0.011 * INCH_M)
            assert r.defect_length_m == r.defect_width_m == r.defect_diameter_m
        else:
            assert r.defect_depth_m == r.defect_length_m == r.defect_width_m == 0.0
        if r.fault_type == "normal":
            assert r.defect_diameter_m == 0.0 and r.defect_orientation == NoOrientation()
            assert r.defect_orientation.as_dict() == {}
            assert r.label == "Normal"
    plan = plan_of(base(classes={"inner": 2}, defects={
        "diameter_m": 2e-4, "depth_m": 1e-4, "length_in": 0.02, "width_m": "diameter"}))
    assert all(r.defect_length_m == pytest.approx(0.02 * INCH_M) and r.defect_width_m == 2e-4
               and r.defect_depth_m == 1e-4 for r in plan)


# --------------------------------------------------------------------------------------------
# Defaults, bearing forms, channels
# --------------------------------------------------------------------------------------------
def test_minimal_config_gets_every_default():
    config = config_from_dict({
        "name": "minimal", "seed": 0, "shard_size": 1, "bearing": "niu2017",
        "operating": {"speed_rpm": 5000, "axial_load_n": 500}, "classes": {"normal": 1},
        "record": {"duration_s": 0.1, "fs_hz": 12000}})
    r = config.resolved()
    assert r["description"] == "" and "defects" not in r
    # A load must be given (the niu2017 bearing has no rotor weight); the other defaults to 0 N.
    assert r["operating"] == {"speed_rpm": 5000.0, "axial_load_n": 500.0, "radial_load_n": 0.0}
    assert r["classes"] == {"normal": 1, "inner": 0, "outer": 0, "ball": 0}
    assert r["record"] == {"duration_s": 0.1, "settle_s": 0.1, "fs_hz": 12000.0,
                           "channels": ["housing_z_accel"]}
    assert r["sensor"] == {"model": "modal", "modes": [],
                           "background_psd": {"housing_z_accel": 0.0},
                           "sensor_noise_rms": {"housing_z_accel": 0.0},
                           "shaft_1x_amplitude": {"housing_z_accel": 0.0},
                           "speed_fluctuation": 0.0}
    # The model defaults are the seed paper's (Eq. 18 with mu_max 0.08, u_sat 1 m/s).
    assert r["model"] == {"traction_law": "niu2017", "traction_max": 0.08,
                          "traction_saturation_speed_m_s": 1.0, "race_damping_s_m": 0.5,
                          "gravity_m_s2": 0.0, "lubricant": True, "ball_grade": None,
                          "drag_fluctuation": 0.0, "drag_correlation_s": 2e-3}
    assert r["split"] == {"train": 0.7, "val": 0.15, "test": 0.15, "method": "hash",
                          "stratify": "none"}
    assert r["bearing"]["name"] == "niu2017" and r["bearing"]["contact_angle_deg"] == 20.0
    defects = config_from_dict(base()).resolved()["defects"]
    assert defects == {"diameter_in": [0.007, 0.014], "depth_in": 0.011, "length_m": "diameter",
                       "width_m": "diameter", "ball_orientation": "random", "outer_clock": 6,
                       "inner_angle_deg": "random", "ball_on_track_fraction": 0.0,
                       "strike_min_dip_fraction": 0.02}


def test_inline_and_path_bearings_equal_the_preset(tmp_path):
    preset = config_from_dict(base())
    with (CONFIGS / "bearings" / "cwru_6205_de.toml").open("rb") as fh:
        bearing = tomllib.load(fh)
    inline = config_from_dict(base(bearing=bearing))
    assert inline.config_hash == preset.config_hash
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "mine.toml").write_bytes(
        (CONFIGS / "bearings" / "cwru_6205_de.toml").read_bytes())
    by_path = load_config(write(tmp_path, base(bearing={"path": "sub/mine.toml"})))
    assert by_path.config_hash == preset.config_hash
    assert plan_json(make_plan(by_path)) == plan_json(make_plan(preset))
    override = config_from_dict(base(bearing={"preset": "cwru_6205_de",
                                              "contact_angle_deg": 5}))
    assert {r.contact_angle_deg for r in make_plan(override)} == {5.0}
    assert override.config_hash != preset.config_hash


def test_channels_match_simcore_and_row_ids():
    from simcore.simulate import CHANNEL_NAMES, channel_column

    # simcore's housing channels, and the tacho, which datagen makes from the shaft angle
    assert CHANNELS == (*CHANNEL_NAMES, "tacho")
    assert channel_column("housing_z_accel") == "housing_z_accel_m_s2"
    assert channel_column("housing_y_disp") == "housing_y_disp_m"
    r = plan_of(base())[0]
    assert r.channel_record_id("housing_y_accel") == f"{r.record_id}-housing_y_accel"
    with pytest.raises(InputError, match="housing_z_vel"):
        r.channel_record_id("housing_z_vel")


def test_sensor_amplitude_table_and_orientation_json():
    config = config_from_dict(base(sensor={"shaft_1x_amplitude": {"housing_y_accel": 0.3},
                                           "speed_fluctuation": 0.002}))
    assert config.sensor.shaft_1x() == {"housing_z_accel": 0.0, "housing_y_accel": 0.3}
    plan = make_plan(config)
    outer = next(r for r in plan if r.fault_type == "outer")
    assert outer.defect_orientation.json() == '{"clock": 6}'
    assert json.loads(next(r for r in plan if r.fault_type == "ball").defect_orientation.json())


# --------------------------------------------------------------------------------------------
# Bad configs: one line, naming the key
# --------------------------------------------------------------------------------------------
def S(*path_and_value):
    """Patch: set the value at a key path (ints index lists)."""
    *path, value = path_and_value

    def patch(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return patch


def D(*path):
    """Patch: delete the key at a path."""
    def patch(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]
    return patch


def inline(patch):
    """Patch applied to the base config with its bearing given inline."""
    def apply(data):
        data["bearing"] = _inline_bearing()
        patch(data)
    return apply


def both(*patches):
    def apply(data):
        for patch in patches:
            patch(data)
    return apply


def _inline_bearing() -> dict:
    with (CONFIGS / "bearings" / "cwru_6205_de.toml").open("rb") as fh:
        return tomllib.load(fh)


BAD = [
    ("unknown top-level key", S("colour", "red"), "colour"),
    ("unknown bearing key", S("bearing", "model", "x"), "bearing.model"),
    ("unknown operating key", S("operating", "speed", 5.0), "operating.speed"),
    ("unknown class", S("classes", "cage", 3), "classes.cage"),
    ("unknown defects key", S("defects", "diameter_mm", 0.2), "defects.diameter_mm"),
    ("unknown record key", S("record", "length_s", 1.0), "record.length_s"),
    ("unknown sensor key", S("sensor", "gain", 1.0), "sensor.gain"),
    ("unknown split key", S("split", "holdout", 0.1), "split.holdout"),
    ("unknown distribution key", S("operating", "radial_load_n", "mean", 3.0),
     "operating.radial_load_n.mean"),
    ("unknown mode key", S("sensor", "modes", 0, "q", 10.0), "sensor.modes[0].q"),
    ("unknown point key", S("operating", {"points": [{"speed_rpm": 1.0, "angle": 3.0}]}),
     "operating.points[0].angle"),
    ("fs is a string", S("record", "fs_hz", "12k"), "record.fs_hz"),
    ("seed is a float", S("seed", 1.5), "seed"),
    ("shard_size is a boolean", S("shard_size", True), "shard_size"),
    ("channels is a string", S("record", "channels", "housing_z_accel"), "record.channels"),
    ("count is a string", S("classes", "inner", "six"), "classes.inner"),
    ("name is a number", S("name", 3), "name"),
    ("operating is not a table", S("operating", 5.0), "operating"),
    ("speed is a string", S("operating", "speed_rpm", "fast"), "operating.speed_rpm"),
    ("duration is infinite", S("record", "duration_s", math.inf), "record.duration_s"),
    ("negative load", S("operating", "axial_load_n", -10.0), "operating.axial_load_n"),
    ("negative load in a list", S("operating", "radial_load_n", [100.0, -5.0]),
     "operating.radial_load_n[1]"),
    ("negative uniform low", S("operating", "radial_load_n", "low", -5.0),
     "operating.radial_load_n.low"),
    ("zero speed", S("operating", "speed_rpm", 0.0), "operating.speed_rpm"),
    ("empty list", S("operating", "speed_rpm", []), "operating.speed_rpm"),
    ("unknown distribution", S("operating", "radial_load_n", "distribution", "gamma"),
     "operating.radial_load_n.distribution"),
    ("distribution missing", D("operating", "radial_load_n", "distribution"),
     "operating.radial_load_n.distribution"),
    ("low > high", S("operating", "radial_load_n", "low", 700.0), "operating.radial_load_n.low"),
    ("normal std 0", S("operating", "radial_load_n", {"distribution": "normal", "mean": 1.0,
                                                     "std": 0.0, "low": 0.0, "high": 2.0}),
     "operating.radial_load_n.std"),
    ("normal mass ~0", S("operating", "radial_load_n", {"distribution": "normal", "mean": 0.0,
                                                       "std": 1.0, "low": 40.0, "high": 50.0}),
     "operating.radial_load_n"),
    ("points with a top-level speed", S("operating", "points", [{"speed_rpm": 1.0}]),
     "operating.speed_rpm"),
    ("point contact angle", S("operating", {"points": [{"speed_rpm": 1.0}, {
        "speed_rpm": 1.0, "contact_angle_deg": 70.0}]}), "operating.points[1].contact_angle_deg"),
    ("bad point_choice", S("operating", {"points": [{"speed_rpm": 1.0}],
                                         "point_choice": "shuffle"}), "operating.point_choice"),
    ("all-zero counts", S("classes", {"normal": 0, "ball": 0}), "classes"),
    ("negative count", S("classes", "ball", -1), "classes.ball"),
    ("both diameter_m and diameter_in", S("defects", "diameter_m", 1e-4), "defects.diameter_m"),
    ("no diameter", D("defects", "diameter_in"), "defects.diameter_m"),
    ("diameter beyond the ball", S("defects", "diameter_in", 0.5), "defects.diameter_in"),
    ("diameter rounds to zero", S("defects", {"diameter_m": {"distribution": "uniform",
                                                            "low": 1e-6, "high": 1e-4}}),
     "defects.diameter_m.low"),
    ("negative depth", S("defects", "depth_in", -0.01), "defects.depth_in"),
    ("width as a word", S("defects", "width_m", "wide"), "defects.width_m"),
    ("outer_clock 13", S("defects", "outer_clock", 13), "defects.outer_clock"),
    ("outer_clock 0 in a list", S("defects", "outer_clock", [3, 0]), "defects.outer_clock[1]"),
    ("outer_clock uniform", S("defects", "outer_clock", {"distribution": "uniform", "low": 1,
                                                        "high": 12}),
     "defects.outer_clock.distribution"),
    ("inner angle 400", S("defects", "inner_angle_deg", 400.0), "defects.inner_angle_deg"),
    ("ball orientation word", S("defects", "ball_orientation", "sometimes"),
     "defects.ball_orientation"),
    ("zero pit direction", S("defects", "ball_orientation", {"direction": [0, 0, 0],
                                                            "attitude": [1, 0, 0, 0]}),
     "defects.ball_orientation.direction"),
    ("short attitude", S("defects", "ball_orientation", {"direction": [0, 0, 1],
                                                        "attitude": [1, 0, 0]}),
     "defects.ball_orientation.attitude"),
    ("on-track fraction above 1", S("defects", "ball_on_track_fraction", 1.5),
     "defects.ball_on_track_fraction"),
    ("strike dip above 1", S("defects", "strike_min_dip_fraction", 1.5),
     "defects.strike_min_dip_fraction"),
    ("on-track fraction with a fixed orientation",
     both(S("defects", "ball_orientation", {"direction": [0, 0, 1], "attitude": [1, 0, 0, 0]}),
          S("defects", "ball_on_track_fraction", 0.5)), "defects.ball_on_track_fraction"),
    ("fault class without defects", D("defects"), "defects"),
    ("bad channel name", S("record", "channels", ["housing_z_accel", "shaft_x"]),
     "record.channels[1]"),
    ("duplicate channel", S("record", "channels", ["housing_z_accel", "housing_z_accel"]),
     "record.channels"),
    ("no channels", S("record", "channels", []), "record.channels"),
    ("fs too low", S("record", "fs_hz", 500.0), "record.fs_hz"),
    ("fs too high", S("record", "fs_hz", 250000.0), "record.fs_hz"),
    ("zero duration", S("record", "duration_s", 0.0), "record.duration_s"),
    ("record too long", S("record", "duration_s", 59.99), "record.duration_s"),
    ("negative settle", S("record", "settle_s", -0.1), "record.settle_s"),
    ("unknown integration method", S("record", "integration_method", "rk4"),
     "record.integration_method: must be one of dopri5, rk23, rk3x, rk3x5, ros34pw2, auto"),
    ("missing record", D("record"), "record"),
    ("mode above Nyquist", S("sensor", "modes", 0, "frequency_hz", 6000.0),
     "sensor.modes[0].frequency_hz"),
    ("damping 1", S("sensor", "modes", 0, "damping_ratio", 1.0),
     "sensor.modes[0].damping_ratio"),
    ("damping 0", S("sensor", "modes", 0, "damping_ratio", 0.0),
     "sensor.modes[0].damping_ratio"),
    ("mode not a table", S("sensor", "modes", [3000.0]), "sensor.modes[0]"),
    ("the former SNR", S("sensor", "snr_db", 20.0), "sensor.snr_db: replaced by"),
    ("the former band-pass", S("sensor", "resonances", []), "sensor.resonances: replaced by"),
    ("the former noise floor", S("sensor", "noise_rms", 0.1), "sensor.noise_rms: replaced by"),
    ("missing sensor file", S("sensor", "from", "no_such_sensor.toml"), "sensor.from"),
    ("speed fluctuation 0.5", S("sensor", "speed_fluctuation", 0.5), "sensor.speed_fluctuation"),
    ("sensor model", S("sensor", "model", "shaft"), "sensor.model"),
    ("1x amplitude ambiguous", both(S("record", "channels", ["housing_z_accel",
                                                             "housing_z_disp"]),
                                    S("sensor", "shaft_1x_amplitude", 0.1)),
     "sensor.shaft_1x_amplitude"),
    ("1x amplitude unknown channel", S("sensor", "shaft_1x_amplitude", {"housing_z_vel": 1.0}),
     "sensor.shaft_1x_amplitude.housing_z_vel"),
    ("negative background", S("sensor", "background_psd", -0.1), "sensor.background_psd"),
    ("negative sensor noise", S("sensor", "sensor_noise_rms", -0.1), "sensor.sensor_noise_rms"),
    ("background ambiguous", both(S("record", "channels", ["housing_z_accel",
                                                           "housing_z_disp"]),
                                  S("sensor", "background_psd", 0.1)), "sensor.background_psd"),
    ("unknown traction law", S("model", {"traction_law": "stribeck"}), "model.traction_law"),
    ("zero saturation speed", S("model", {"traction_saturation_speed_m_s": 0.0}),
     "model.traction_saturation_speed_m_s"),
    ("unknown model key", S("model", {"strips": 7}), "model.strips"),
    ("unknown ball grade", S("model", {"ball_grade": "G11"}), "model.ball_grade"),
    ("lubricant not a boolean", S("model", {"lubricant": 1}), "model.lubricant"),
    ("negative drag fluctuation", S("model", {"drag_fluctuation": -0.1}),
     "model.drag_fluctuation"),
    ("zero drag correlation", S("model", {"drag_correlation_s": 0.0}),
     "model.drag_correlation_s"),
    ("bad inline lubricant", S("bearing", {"preset": "niu2017", "lubricant": {}}), "bearing"),
    ("split sum", S("split", "test", 0.3), "split"),
    ("negative split fraction", S("split", {"train": 0.75, "val": -0.25, "test": 0.5}),
     "split.val"),
    ("split missing key", D("split", "test"), "split.test"),
    ("split method", S("split", "method", "random"), "split.method"),
    ("split stratify", S("split", "stratify", "speed"), "split.stratify"),
    ("negative seed", S("seed", -1), "seed"),
    ("shard_size 0", S("shard_size", 0), "shard_size"),
    ("missing name", D("name"), "name"),
    ("empty name", S("name", " "), "name"),
    ("unknown bearing preset", S("bearing", "preset", "skf6205"), "bearing.preset"),
    ("preset and path", S("bearing", "path", "x.toml"), "bearing"),
    ("missing bearing file", S("bearing", {"path": "nowhere/b.toml"}), "bearing.path"),
    ("zero balls in an inline bearing", inline(S("bearing", "geometry", "balls", 0)),
     "bearing.geometry.balls"),
    ("unknown key in an inline bearing", inline(S("bearing", "cage", "colour", "red")),
     "bearing.cage.colour"),
    ("inline bearing with a preset", inline(S("bearing", "preset", "niu2017")), "bearing"),
    ("contact angle override 60", S("bearing", "contact_angle_deg", 60.0),
     "bearing.contact_angle_deg"),
]


@pytest.mark.parametrize("patch, key", [pytest.param(p, k, id=i) for i, p, k in BAD])
def test_bad_config_names_the_key(tmp_path, patch, key):
    data = copy.deepcopy(BASE)
    patch(data)
    path = write(tmp_path, data)
    with pytest.raises(InputError) as info:
        load_config(path)
    message = str(info.value)
    assert key in message, message
    assert "\n" not in message and "\r" not in message
    assert message.startswith("config.toml: ")


def test_bad_configs_are_many_and_the_base_is_good(tmp_path):
    assert len(BAD) >= 20
    assert load_config(write(tmp_path, BASE)).n_records == 8
    inline = base(bearing=_inline_bearing())
    assert load_config(write(tmp_path, inline)).config_hash == config_from_dict(BASE).config_hash


def test_invalid_toml_syntax(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text('name = "x"\nseed = \n[record\n', encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_config(path)
    message = str(info.value)
    assert "broken.toml" in message and "not valid TOML" in message and "\n" not in message


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_config(tmp_path / "absent.toml")


def test_newline_in_a_key_stays_on_one_line():
    data = base()
    data["sensor"]["bad\nkey"] = 1
    with pytest.raises(InputError) as info:
        config_from_dict(data)
    assert "\n" not in str(info.value) and "sensor." in str(info.value)


def test_on_track_share_is_exact_and_spread():
    """``ball_on_track_fraction``: floor((k+1)f) > floor(kf) puts exactly round-down(n·f) of n
    ball records on the track, never two off-track records more than 1/(1-f) apart."""
    plan = plan_of(base(classes={"ball": 40}, defects={"diameter_in": 0.014,
                                                       "ball_on_track_fraction": 0.75}))
    flags = [r.defect_orientation.placement == "on_track" for r in plan]
    assert sum(flags) == 30
    assert all(sum(flags[i:i + 4]) == 3 for i in range(0, 40, 4))
    for r in plan:
        assert isinstance(r.defect_orientation, PitOrientation)
        o = r.defect_orientation.as_dict()
        if o.get("placement") == "on_track":
            assert set(o) == {"placement", "race", "track_phase_rad", "attitude"}
            assert o["race"] == "inner" and 0.0 <= o["track_phase_rad"] < 2 * math.pi
            assert math.isclose(math.fsum(q * q for q in o["attitude"]), 1.0, rel_tol=1e-12)
        else:
            assert set(o) == {"direction", "attitude"}
    # The default (0) places every pit at random, as before.
    plain = plan_of(base(classes={"ball": 8}))
    assert all("placement" not in r.defect_orientation.as_dict() for r in plain)


def test_jitter_keys_reach_the_records_and_each_record_seeds_its_own():
    """ball_grade and the random drag reach ModelOptions; each record's options carry its seed,
    so two records draw different balls; the bearing's lubricant is in the resolved config."""
    from datagen.record import record_inputs
    from simcore.model import ball_diameters

    config = config_from_dict(base(bearing="cwru_6205_de", classes={"normal": 2}, model={
        "ball_grade": "G16", "drag_fluctuation": 0.5, "drag_correlation_s": 1e-3}))
    plan = make_plan(config)
    assert plan[0].model_options["ball_grade"] == "G16"
    options = [record_inputs(r, config.bearing).options for r in plan]
    assert options[0].seed == plan[0].seed and options[1].seed == plan[1].seed
    assert not np.array_equal(ball_diameters(config.bearing.bearing, options[0]),
                              ball_diameters(config.bearing.bearing, options[1]))
    lub = config.resolved()["bearing"]["lubricant"]
    assert lub["kind"] == "grease" and lub["cavity_oil_fraction"] == 0.1
    assert config_from_dict(config.resolved()).resolved() == config.resolved()


def test_model_section_reaches_the_records():
    plan = plan_of(base(model={"traction_saturation_speed_m_s": 0.1, "race_damping_s_m": 0.0}))
    opts = plan[0].model_options
    assert opts["traction_saturation_speed_m_s"] == 0.1 and opts["race_damping_s_m"] == 0.0
    assert opts["traction_law"] == "niu2017" and opts["traction_max"] == 0.08
    # Changing the model changes the config hash (and so the record ids).
    assert plan[0].record_id != plan_of(base())[0].record_id


def test_config_and_assign_splits_share_one_sum_tolerance():
    """The config's [split] and assign_splits (the CWRU importer's --split-fractions) accept and
    refuse the same sums: 1e-12 off is rounding, 1e-7 off is a typo."""
    for excess, accepted in ((1e-12, True), (1e-7, False)):
        fractions = {"train": 0.5, "val": 0.25, "test": 0.25 + excess}
        if accepted:
            assert config_from_dict(base(split=fractions)).split.fractions == fractions
            assert set(assign_splits(["a", "b"], fractions).values()) <= set(SPLITS)
            continue
        with pytest.raises(InputError, match=r"^split: .*sum to 1"):
            config_from_dict(base(split=fractions))
        with pytest.raises(InputError, match=r"^fractions: .*sum to 1"):
            assign_splits(["a", "b"], fractions)


def test_ball_defect_and_race_spall_from_a_spec():
    """The plan's defects as simcore takes them: a given pit direction as it is, an on-track
    pit placed from the quasi-static solution, spalls at their clock or angle."""
    config = config_from_dict(base(classes={"inner": 1, "outer": 1, "ball": 2}, defects={
        "diameter_in": 0.014, "ball_on_track_fraction": 0.5, "inner_angle_deg": 45.0}))
    plan = make_plan(config)
    inner, outer, given, track = plan  # floor((k + 1)/2) > floor(k/2): k = 1 is on the track
    assert track.defect_orientation.placement == "on_track"
    assert given.defect_orientation.placement == "direction"
    bearing = config.bearing.at(track.contact_angle_deg)
    qs = solve_quasistatic(bearing, track.speed_rpm, track.axial_load_n, track.radial_load_n)
    pit = ball_defect(given, bearing, qs)
    assert pit.direction == given.defect_orientation.direction
    assert pit.attitude == given.defect_orientation.attitude
    assert (pit.ball, pit.diameter_m) == (0, given.defect_diameter_m)
    # At phase 0 and the identity attitude the pit sits on the inner contact itself.
    at_contact = dataclasses.replace(track, defect_orientation=PitOrientation.on_track(
        "inner", 0.0, (1.0, 0.0, 0.0, 0.0)))
    assert ball_defect(at_contact, bearing, qs).direction == pytest.approx(
        pit_direction_at_contact(qs, bearing, 0, "inner"), abs=1e-12)
    # Along the track the pit keeps its angle to the spin axis relative to the cage
    # (at beta from the bearing axis): a turn about that axis, by the phase.
    placed = ball_defect(track, bearing, qs)
    q = np.asarray(track.defect_orientation.attitude)
    w, v = q[0], q[1:]
    d = np.asarray(placed.direction)
    inertial = d + 2 * w * np.cross(v, d) + 2 * np.cross(v, np.cross(v, d))
    psi, beta = qs.azimuth_rad[0], qs.kinematics.attitude_angle_rad[0]
    axis = -math.cos(beta) * np.array([1.0, 0, 0]) + math.sin(beta) * np.array(
        [0.0, -math.sin(psi), math.cos(psi)])
    contact = np.asarray(pit_direction_at_contact(qs, bearing, 0, "inner"))
    assert float(inertial @ axis) == pytest.approx(float(contact @ axis), abs=1e-12)
    turned = math.atan2(float(np.cross(contact - (contact @ axis) * axis,
                                       inertial - (inertial @ axis) * axis) @ axis),
                        float((contact - (contact @ axis) * axis)
                              @ (inertial - (inertial @ axis) * axis)))
    assert turned % (2 * math.pi) == pytest.approx(track.defect_orientation.track_phase_rad,
                                                   abs=1e-9)
    spall = race_spall(outer)
    assert (spall.race, spall.azimuth_deg) == ("outer", 180.0)
    assert (spall.length_m, spall.width_m, spall.depth_m) == (
        outer.defect_length_m, outer.defect_width_m, outer.defect_depth_m)
    assert race_spall(inner).azimuth_deg == 45.0 and race_spall(inner).race == "inner"
    with pytest.raises(InputError, match="no race spall"):
        race_spall(given)
    with pytest.raises(InputError, match="no ball pit"):
        ball_defect(outer, bearing, qs)


def test_a_condition_that_loads_nothing_is_refused_before_any_work():
    """Both loads 0 N at their lowest and gravity off: the inner ring would float in the
    clearance (the quasi-static start has no equilibrium), so the config is refused naming the
    key; the rotor's weight with gravity on is a load."""
    unloaded = {"speed_rpm": 1797.0, "axial_load_n": 0.0,
                "radial_load_n": {"distribution": "uniform", "low": 0.0, "high": 300.0}}
    with pytest.raises(InputError, match=r"^operating\.radial_load_n: the bearing carries no"):
        config_from_dict(base(operating=unloaded))
    points = {"points": [dict(BASE["operating"]), {"speed_rpm": 1797.0}]}
    with pytest.raises(InputError, match=r"^operating\.points\[1\]\.radial_load_n"):
        config_from_dict(base(operating=points))
    config_from_dict(base(operating=unloaded, model={"gravity_m_s2": 9.80665}))


def test_integration_method_reaches_the_plan_and_only_a_non_default_enters_the_hash():
    """``record.integration_method``: the default ("auto") leaves the config's hash and plan
    as without the key (record ids unchanged); another method changes the hash and travels in
    every record spec."""
    from datagen.config import DEFAULT_INTEGRATION_METHOD, config_from_dict
    from datagen.plan import make_plan

    base = load_config(CONFIGS / "demo.toml")
    data = copy.deepcopy(base.given)
    data["record"]["integration_method"] = DEFAULT_INTEGRATION_METHOD
    same = config_from_dict(data)
    assert same.config_hash == config_from_dict(copy.deepcopy(base.given)).config_hash
    assert "integration_method" not in make_plan(same)[0].to_dict()
    data["record"]["integration_method"] = "rk23"
    other = config_from_dict(data)
    assert other.config_hash != same.config_hash
    plan = make_plan(other)
    assert {spec.integration_method for spec in plan} == {"rk23"}
    assert plan[0].to_dict()["integration_method"] == "rk23"
    assert other.resolved()["record"]["integration_method"] == "rk23"
