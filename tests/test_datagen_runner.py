"""The sweep runner (datagen.runner, python -m datagen) and the sensor path (datagen.sensor)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from datagen import __main__ as cli
from datagen import record, runner
from datagen.config import load_config
from datagen.manifest import read_manifest
from datagen.plan import make_plan
from datagen.schema import RECORD_COLUMNS, SCHEMA_VERSION
from datagen.shards import read_dataset, read_failures
from simcore import simulate as simulate_module
from simcore.atomic import incomplete_dir
from simcore.defects import pit_direction_on_track
from simcore.errors import InputError
from simcore.integrator import Status

ROOT = Path(__file__).resolve().parent.parent

TINY = """
name = "tiny"
seed = {seed}
shard_size = 3

[bearing]
preset = "cwru_6205_de"

[operating]
speed_rpm = 1797.0
radial_load_n = {{ distribution = "uniform", low = 300.0, high = 600.0 }}

[classes]
normal = 2
inner = 2
outer = 2
ball = 2

[defects]
diameter_in = [0.007, 0.014, 0.021]
outer_clock = 6

[record]
duration_s = 0.05
settle_s = 0.02
fs_hz = 12000.0
channels = {channels}

[sensor]
modes = [{{ frequency_hz = 3000.0, damping_ratio = 0.05, gain = 1.0 }}]
sensor_noise_rms = {{ housing_z_accel = 0.005 }}
shaft_1x_amplitude = {shaft}
speed_fluctuation = 0.002

[split]
train = 0.7
val = 0.15
test = 0.15
method = "quota"         # 6, 1 and 1 of the 8 runs: every split has records
"""


def write_config(directory: Path, name: str = "tiny.toml", *, seed: int = 7,
                 channels: str = '["housing_z_accel"]', shaft: str = "0.1") -> Path:
    path = directory / name
    path.write_text(TINY.format(seed=seed, channels=channels, shaft=shaft))
    return path


def signal_hashes(directory: Path) -> dict[str, str]:
    table = read_dataset(directory)
    return {rid: hashlib.sha256(np.asarray(sig, dtype=np.float32).tobytes()).hexdigest()
            for rid, sig in zip(table.column("record_id").to_pylist(),
                                table.column("signal").to_numpy(zero_copy_only=False),
                                strict=True)}


#: Columns that are NaN for these records (simulated, not run-to-failure), and NaN != NaN.
NAN_COLUMNS = ["load_hp", "life_fraction", "rul_s"]


def same_records(a: Path, b: Path) -> bool:
    """Equal record tables, the :data:`NAN_COLUMNS` all NaN on both sides."""
    ta, tb = read_dataset(a), read_dataset(b)
    nan = all(math.isnan(v) for t in (ta, tb) for c in NAN_COLUMNS
              for v in t.column(c).to_pylist())
    return nan and ta.drop_columns(NAN_COLUMNS).equals(tb.drop_columns(NAN_COLUMNS))


HF_SPLIT = {"train": "train", "val": "validation", "test": "test"}


def plan_order(plan) -> list:
    """The records in the datasets' row order: split by split, each in plan order."""
    return [s for split in ("train", "val", "test") for s in plan if s.split == split]


def expected_shard_files(plan, size: int) -> list[str]:
    """Shard files of ``plan`` at ``size`` records a shard, each split sharded on its own."""
    files = []
    for split in ("train", "val", "test"):
        n = sum(s.split == split for s in plan)
        total = math.ceil(n / size)
        files += [f"records/{HF_SPLIT[split]}-{i:05d}-of-{total:05d}.parquet"
                  for i in range(total)]
    return files


def listing(directory: Path) -> list[str]:
    return sorted(str(p.relative_to(directory)) for p in directory.rglob("*"))


def quiet(**kw) -> runner.RunOptions:
    return runner.RunOptions(quiet=True, **kw)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    return write_config(tmp_path_factory.mktemp("cfg"))


@pytest.fixture(scope="module")
def reference(tiny, tmp_path_factory) -> Path:
    """The tiny dataset generated in-process on one worker."""
    out = tmp_path_factory.mktemp("ref") / "data"
    runner.generate(load_config(tiny), out, quiet(workers=1))
    return out


# --------------------------------------------------------------------------------------------
# End to end
# --------------------------------------------------------------------------------------------
def test_end_to_end(reference, tiny):
    config = load_config(tiny)
    assert not incomplete_dir(reference).exists()
    df = pd.read_parquet(reference / "records")
    table = pq.read_table(reference / "records")
    assert tuple(df.columns) == RECORD_COLUMNS
    assert tuple(table.schema.names) == RECORD_COLUMNS
    manifest = json.loads((reference / "manifest.json").read_text())
    assert manifest["counts"]["records"] == len(df) == config.n_records
    assert manifest["counts"]["fault_type"] == {"normal": 2, "inner": 2, "outer": 2, "ball": 2}
    assert manifest["counts"]["fault_type"] == df["fault_type"].value_counts().to_dict()
    assert manifest["counts"]["split"] == df["split"].value_counts().to_dict()
    assert manifest["config_hash"] == config.config_hash
    plan = make_plan(config)
    assert [s["file"] for s in manifest["shards"]] == expected_shard_files(plan, 3)
    assert sum(s["rows"] for s in manifest["shards"]) == len(df)
    assert manifest["channel_units"] == {"housing_z_accel": "m/s^2"}
    assert (df["unit"] == "m/s^2").all()
    assert manifest["failures"] == 0 and not (reference / "failures.parquet").exists()
    card = (reference / "README.md").read_text()
    assert "| Normal | normal |" in card and "tiny" in card
    assert not any(p.name.startswith(".") for p in reference.rglob("*"))
    in_order = plan_order(plan)  # the shards' order: train, val, test, each in plan order
    ordered = read_dataset(reference).to_pandas()  # (pandas reads the files by name)
    assert ordered["record_id"].tolist() == [s.record_id for s in in_order]
    assert sorted(df["record_id"]) == sorted(s.record_id for s in plan)
    assert (df["source"] == "simulated").all()
    assert ordered["seed"].tolist() == [s.seed for s in in_order]
    assert all(len(sig) == 600 for sig in df["signal"])
    assert all(np.isfinite(sig).all() and np.std(sig) > 0 for sig in df["signal"])
    normal = df[df.fault_type == "normal"]
    assert (normal.strikes_inner == 0).all() and (normal.strikes_outer == 0).all()
    inner = df[df.fault_type == "inner"]
    assert (inner.strikes_inner > 0).all()
    outer = df[df.fault_type == "outer"]
    assert (outer.strikes_outer > 0).all()


def test_every_split_in_its_own_shards(reference, tiny):
    """The files named after a split hold exactly that split's records (pyarrow alone)."""
    plan = make_plan(load_config(tiny))
    assert {s.split for s in plan} == {"train", "val", "test"}
    manifest = read_manifest(reference)
    for split, name in HF_SPLIT.items():
        files = sorted((reference / "records").glob(f"{name}-*-of-*.parquet"))
        assert [f"records/{f.name}" for f in files] == [
            f for f in expected_shard_files(plan, 3) if f.startswith(f"records/{name}-")]
        table = pa.concat_tables([pq.read_table(f) for f in files])
        assert table.column("split").to_pylist() == [split] * table.num_rows
        assert table.column("record_id").to_pylist() == [s.record_id for s in plan
                                                         if s.split == split]
        assert table.num_rows == manifest["counts"]["split"][split]
        assert all(pq.ParquetFile(f).metadata.num_rows <= 3 for f in files)
    card = (reference / "README.md").read_text()
    assert card.startswith("---\nconfigs:\n- config_name: default\n")
    assert "    path: records/validation-*.parquet" in card and "## Layout" in card


def test_hugging_face_datasets_reads_the_three_splits(reference, tiny, tmp_path, monkeypatch):
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")
    datasets = pytest.importorskip("datasets")
    plan = make_plan(load_config(tiny))
    want = {HF_SPLIT[split]: [s.record_id for s in plan if s.split == split]
            for split in ("train", "val", "test")}
    for source in ({"path": "parquet", "data_dir": str(reference)},  # split from file names
                   {"path": str(reference)}):                        # the card's YAML header
        ds = datasets.load_dataset(**source, cache_dir=str(tmp_path / "hf"))
        assert set(ds) == set(want)
        for name, ids in want.items():
            assert ds[name]["record_id"] == ids
            assert set(ds[name]["split"]) == {"val" if name == "validation" else name}
            assert ds[name]["unit"] == ["m/s^2"] * len(ids)
        row = ds["train"][0]
        ref = read_dataset(reference).to_pandas().set_index("record_id")
        assert np.asarray(row["signal"], np.float32).tobytes() == \
            ref.loc[row["record_id"], "signal"].tobytes()


def test_resume_refuses_a_run_of_another_schema_version(tiny, tmp_path):
    config = load_config(tiny)
    out = tmp_path / "old"
    work = incomplete_dir(out)
    (work / "records").mkdir(parents=True)
    (work / runner.RUN_STATE_NAME).write_text(json.dumps(
        {"config_hash": config.config_hash, "records": 8, "shard_size": 3}))  # version 1
    (work / "records" / "part-00000-of-00003.parquet").write_bytes(b"old")
    with pytest.raises(InputError, match=f"schema version 1 .*writes {SCHEMA_VERSION}.*"
                                         "--overwrite"):
        runner.generate(config, out, quiet(workers=1, resume=True))
    assert (work / "records" / "part-00000-of-00003.parquet").read_bytes() == b"old"


def test_several_channels_rows_and_ids(tmp_path):
    cfg = write_config(tmp_path, channels='["housing_z_accel", "housing_y_vel"]',
                       shaft="{ housing_z_accel = 0.1, housing_y_vel = 0.0 }")
    config = load_config(cfg)
    plan = make_plan(config)[:2]
    out = tmp_path / "two"
    runner.generate(config, out, quiet(workers=1), plan=plan)
    df = read_dataset(out).to_pandas()
    assert df["record_id"].tolist() == [s.channel_record_id(ch) for s in plan_order(plan)
                                        for ch in s.channels]
    assert df["run_id"].tolist() == [s.run_id for s in plan_order(plan) for _ in s.channels]
    assert set(df["channel"]) == {"housing_z_accel", "housing_y_vel"}
    assert dict(zip(df["channel"], df["unit"], strict=True)) == {
        "housing_z_accel": "m/s^2", "housing_y_vel": "m/s"}
    assert read_manifest(out)["channel_units"] == {"housing_y_vel": "m/s",
                                                   "housing_z_accel": "m/s^2"}


def spy_on_simulate(monkeypatch) -> list:
    """Wrap datagen.record's simulate(): the returned list collects every result it gives."""
    seen = []
    real_simulate = record.simulate

    def spy(bearing, operating, **kw):
        seen.append(real_simulate(bearing, operating, **kw))
        return seen[-1]

    monkeypatch.setattr(record, "simulate", spy)
    return seen


def test_a_record_integrates_the_filters_of_its_channels_only(tmp_path, monkeypatch):
    """simulate() is asked for the record's channels, so that the state carries anti-alias
    filter states for those two only (FILTER_ORDER each, after the balls)."""
    from simcore.kernels import layout as L

    config = load_config(write_config(tmp_path, channels='["housing_z_accel", "housing_y_vel"]',
                                      shaft="{ housing_z_accel = 0.1 }"))
    spec = make_plan(config)[0]
    seen = spy_on_simulate(monkeypatch)
    out = record.produce_record(spec, config.bearing, "test")
    assert out["failure"] is None and len(seen) == 1
    assert seen[0].channels == spec.channels == ("housing_z_accel", "housing_y_vel")
    balls = config.bearing.at(spec.contact_angle_deg).geometry.balls
    assert seen[0].final_state.size == L.state_size(balls, 2) == L.state_size(balls, 0) + 22


def test_a_record_runs_its_configs_integration_method(tmp_path, monkeypatch):
    """``record.integration_method`` reaches simulate() for the record and for the warm-up
    (which compiles that method's kernel), and the manifest names it."""
    config = load_config(write_config(tmp_path))
    spec = dataclasses.replace(make_plan(config)[0], integration_method="rk23")
    seen = spy_on_simulate(monkeypatch)
    record.warm_up([spec], config.bearing)
    out = record.produce_record(spec, config.bearing, "test")
    assert out["failure"] is None
    assert [r.method for r in seen] == ["rk23", "rk23"]


# --------------------------------------------------------------------------------------------
# Determinism
# --------------------------------------------------------------------------------------------
def test_identical_for_two_workers(reference, tiny, tmp_path):
    out = tmp_path / "w2"
    runner.generate(load_config(tiny), out, quiet(workers=2))
    assert signal_hashes(out) == signal_hashes(reference)
    assert same_records(out, reference)


def test_identical_for_dask_local_cluster(reference, tiny, tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "dask"
    runner.generate(load_config(tiny), out, quiet(workers=2, backend="dask"))
    assert signal_hashes(out) == signal_hashes(reference)
    assert same_records(out, reference)


def test_dask_scheduler_address(reference, tiny, tmp_path):
    distributed = pytest.importorskip("distributed")
    config = load_config(tiny)
    plan = make_plan(config)[:3]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        out = tmp_path / "sched"
        runner.generate(config, out, quiet(workers=1, backend="dask",
                                           scheduler=cluster.scheduler_address), plan=plan)
    got = signal_hashes(out)
    want = signal_hashes(reference)
    assert got == {s.record_id: want[s.record_id] for s in plan}


# --------------------------------------------------------------------------------------------
# kill -9 and --resume
# --------------------------------------------------------------------------------------------
def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "datagen", *args]


def test_kill_then_resume_matches_uninterrupted(reference, tiny, tmp_path):
    out = tmp_path / "killed"
    work = incomplete_dir(out)
    proc = subprocess.Popen(_cli("--config", str(tiny), "--out", str(out), "--workers", "1",
                                 "--quiet"), cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 150
        while time.monotonic() < deadline and proc.poll() is None:
            if list((work / "records").glob("*-of-*.parquet")):
                break
            time.sleep(0.02)
        assert proc.poll() is None, proc.stderr.read().decode()
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert not out.exists() and work.is_dir()
    first = sorted((work / "records").glob("*-of-*.parquet"))
    n_shards = len(expected_shard_files(make_plan(load_config(tiny)), 3))
    assert 1 <= len(first) < n_shards
    stamps = {p.name: p.stat().st_mtime_ns for p in first}
    # without --resume an interrupted run is an error
    bad = subprocess.run(_cli("--config", str(tiny), "--out", str(out), "--quiet"), cwd=ROOT,
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--resume" in bad.stderr
    done = subprocess.run(_cli("--config", str(tiny), "--out", str(out), "--workers", "1",
                               "--resume", "--quiet"), cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert not work.exists()
    for name, stamp in stamps.items():  # completed shards were not recomputed
        assert (out / "records" / name).stat().st_mtime_ns == stamp
    read_dataset(out, verify=True)
    assert same_records(out, reference)
    manifest = json.loads((out / "manifest.json").read_text())
    ref_manifest = json.loads((reference / "manifest.json").read_text())
    assert manifest["counts"] == ref_manifest["counts"]
    assert manifest["shards"] == ref_manifest["shards"]
    # resuming a complete dataset of the same config does nothing
    again = subprocess.run(_cli("--config", str(tiny), "--out", str(out), "--resume",
                                "--quiet"), cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert same_records(out, reference)


def test_resume_after_kills_at_the_edges(reference, tiny, tmp_path):
    config = load_config(tiny)
    plan = make_plan(config)[:3]
    want = signal_hashes(reference)
    # killed as it started: DIR.incomplete holds only a temporary file -> a fresh start
    out = tmp_path / "edge"
    work = incomplete_dir(out)
    work.mkdir()
    (work / ".x.tmp-1-abc").write_text("")
    runner.generate(config, out, quiet(workers=1, resume=True), plan=plan)
    assert signal_hashes(out) == {s.record_id: want[s.record_id] for s in plan}
    # killed after the run state was removed, before the rename: finished from the manifest
    os.replace(out, work)
    stamps = {p.name: p.stat().st_mtime_ns for p in (work / "records").iterdir()}
    assert sorted(stamps) == sorted(f.split("/")[1] for f in expected_shard_files(plan, 3))
    manifest = runner.generate(config, out, quiet(workers=1, resume=True), plan=plan)
    assert manifest["_run"]["records_done"] == 0
    assert {p.name: p.stat().st_mtime_ns for p in (out / "records").iterdir()} == stamps
    assert not work.exists()


# --------------------------------------------------------------------------------------------
# Bad configs and arguments: one line, exit 2, nothing written
# --------------------------------------------------------------------------------------------
def _bad_cases(tmp: Path, tiny: Path, reference: Path) -> list[tuple[list[str], str]]:
    def cfg(name: str, text: str) -> str:
        path = tmp / name
        path.write_text(text)
        return str(path)

    base = tiny.read_text()
    other = str(write_config(tmp, "other.toml", seed=8))
    stale = tmp / "stale.incomplete"
    stale.mkdir()
    (stale / "junk.txt").write_text("x")
    out = str(tmp / "new")
    return [
        (["--config", str(tmp / "missing.toml"), "--out", out], "no such file"),
        (["--config", cfg("syntax.toml", "name = "), "--out", out], "not valid TOML"),
        (["--config", cfg("unknown.toml", base + "\nbogus = 1\n"), "--out", out], "bogus"),
        (["--config", cfg("seed.toml", base.replace("seed = 7", "seed = -1")), "--out", out],
         "seed"),
        (["--config", cfg("shard.toml", base.replace("shard_size = 3", "shard_size = 0")),
          "--out", out], "shard_size"),
        (["--config", cfg("fs.toml", base.replace("fs_hz = 12000.0", "fs_hz = 10.0")),
          "--out", out], "record.fs_hz"),
        (["--config", cfg("chan.toml", base.replace('["housing_z_accel"]', '["mic"]')),
          "--out", out], "record.channels"),
        (["--config", cfg("noise.toml", base.replace("housing_z_accel = 0.005",
                                                     "housing_z_accel = -1.0")),
          "--out", out], "sensor.sensor_noise_rms.housing_z_accel"),
        (["--config", cfg("load.toml", base.replace("low = 300.0", "low = -5.0")),
          "--out", out], "operating.radial_load_n"),
        (["--config", cfg("preset.toml", base.replace("cwru_6205_de", "nope")), "--out", out],
         "bearing"),
        (["--config", str(tiny), "--out", str(reference)], "already exists"),
        (["--config", str(tiny), "--out", str(reference), "--resume", "--overwrite"],
         "--overwrite"),
        (["--config", other, "--out", str(reference), "--resume"], "different config"),
        (["--config", str(tiny), "--out", str(tmp / "stale")], "--resume"),
        (["--config", str(tiny), "--out", str(tmp / "stale"), "--resume"],
         "not a bearingsim generation"),
        (["--config", str(tiny), "--out", str(tmp / "stale"), "--overwrite"],
         "not a bearingsim generation"),
        (["--config", str(tiny), "--out", out, "--workers", "0"], "--workers"),
        (["--config", str(tiny), "--out", out, "--workers", "two"], "--workers"),
        (["--config", str(tiny), "--out", out, "--workers", "-3"], "--workers"),
        (["--config", str(tiny), "--out", out, "--backend", "spark"], "--backend"),
        (["--config", str(tiny), "--out", out, "--scheduler", "tcp://127.0.0.1:1"],
         "--scheduler"),
        (["--config", str(tiny), "--out", out, "--backend", "dask", "--scheduler", " "],
         "--scheduler"),
        (["--config", str(tiny), "--out", out, "--frobnicate"], "unrecognized"),
        (["--config", str(tiny), "--out", out, "--workers"], "--workers"),
        (["--config", str(tiny), "--out", str(tiny)], "not a directory"),
    ]


def test_bad_configs_and_arguments(reference, tiny, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", os.environ.get("NUMBA_CACHE_DIR") or
                       cli.numba_cache_dir({}))
    cases = _bad_cases(tmp_path, tiny, reference)
    assert len(cases) >= 20
    ref_before = {p: p.stat().st_mtime_ns for p in reference.rglob("*")}
    before = listing(tmp_path)
    for argv, needle in cases:
        code = cli.main(argv)
        err = capsys.readouterr().err
        assert code == 2, (argv, err)
        assert err.count("\n") == 1 and err.startswith("error: "), (argv, err)
        assert needle in err, (argv, err)
        assert listing(tmp_path) == before, argv
    assert {p: p.stat().st_mtime_ns for p in reference.rglob("*")} == ref_before


@pytest.mark.parametrize("workers", [0, -1, 4097, 1.5, True])
def test_bad_worker_counts_for_python_callers(workers):
    with pytest.raises(InputError, match="^--workers: must be"):
        runner.check_options(runner.RunOptions(workers=workers))
    assert runner.check_options(runner.RunOptions(workers=3)).workers == 3


def test_bad_config_via_subprocess(tmp_path):
    path = write_config(tmp_path)
    path.write_text(path.read_text().replace("duration_s = 0.05", "duration_s = -1"))
    res = subprocess.run(_cli("--config", str(path), "--out", str(tmp_path / "o")), cwd=ROOT,
                         capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "record.duration_s" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tiny.toml"]


def test_dry_run_writes_nothing(tiny, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", os.environ.get("NUMBA_CACHE_DIR") or
                       cli.numba_cache_dir({}))
    code = cli.main(["--config", str(tiny), "--out", str(tmp_path / "d"), "--dry-run"])
    text = capsys.readouterr().out
    assert code == 0
    assert "8 records" in text and "normal 2, inner 2, outer 2, ball 2" in text
    assert "estimated time" in text and "fixed estimate" in text
    assert list(tmp_path.iterdir()) == []


_WATCH_NUMBA = """
import importlib.abc, json, os, sys

seen = []


class Watch(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name == "numba" and not seen:
            seen.append(os.environ.get("NUMBA_CACHE_DIR"))
        return None


sys.meta_path.insert(0, Watch())
from datagen.__main__ import main

code = main(sys.argv[1:])
import numba

print(json.dumps({"code": code, "at_import": seen, "cache_dir": numba.config.CACHE_DIR,
                  "exists": os.path.isdir(numba.config.CACHE_DIR)}))
"""


@pytest.mark.parametrize("temporary", [False, True])
def test_numba_cache_dir_is_set_before_numba_is_imported(tiny, tmp_path, temporary):
    """numba reads NUMBA_CACHE_DIR once, at import: the parent must see the directory the
    workers get, or its compilation before the fan-out is lost on them."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "BEARINGSIM_NUMBA_CACHE")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "xdg")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    if temporary:
        env["BEARINGSIM_NUMBA_CACHE"] = "0"
    res = subprocess.run([sys.executable, "-c", _WATCH_NUMBA, "--config", str(tiny), "--out",
                          str(tmp_path / "d"), "--dry-run"], cwd=ROOT, env=env,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout.strip().splitlines()[-1])
    assert got["code"] == 0 and len(got["at_import"]) == 1
    assert got["at_import"][0] == got["cache_dir"]
    if temporary:  # a directory of this run only, removed at the end
        assert "bearingsim-numba-" in got["cache_dir"] and not got["exists"]
    else:
        assert got["cache_dir"] == str(tmp_path / "xdg" / "bearingsim" / "numba")
    assert not (tmp_path / "d").exists()


def test_entry_points_import_no_numba():
    """The modules that set NUMBA_CACHE_DIR must not import numba themselves."""
    script = ("import sys, datagen.__main__, datagen.bench; "
              "print(sorted(m for m in sys.modules if m.split('.')[0] == 'numba'))")
    res = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True,
                         text=True, env={**os.environ, "PYTHONPATH": str(ROOT)}, check=True)
    assert res.stdout.strip() == "[]"


# --------------------------------------------------------------------------------------------
# Failures and the retry
# --------------------------------------------------------------------------------------------
def test_failure_is_retried_once_then_recorded(tiny, tmp_path, monkeypatch):
    config = load_config(tiny)
    plan = make_plan(config)
    doomed = plan[3]              # an inner record: raises on every attempt
    flaky = plan[5]               # an outer record: a failed status on the first attempt only
    real = record.simulate
    calls: dict[float, list[float]] = {}

    def fake(bearing, operating, **kw):
        calls.setdefault(operating.radial_load_n, []).append(kw.get("rtol"))
        if operating.radial_load_n == doomed.radial_load_n and kw["duration_s"] > 0.01:
            raise FloatingPointError("forced failure")
        result = real(bearing, operating, **kw)
        if operating.radial_load_n == flaky.radial_load_n and \
                len(calls[operating.radial_load_n]) == 1:
            return dataclasses.replace(result, status=Status.STEP_UNDERFLOW, message="forced")
        return result

    monkeypatch.setattr(record, "simulate", fake)
    out = tmp_path / "f"
    manifest = runner.generate(config, out, quiet(workers=1))
    assert calls[doomed.radial_load_n] == [record.FIRST_RTOL, record.RETRY_RTOL]
    assert calls[flaky.radial_load_n] == [record.FIRST_RTOL, record.RETRY_RTOL]
    failures = read_failures(out).to_pylist()
    assert [f["record_id"] for f in failures] == [doomed.record_id]
    assert failures[0]["error_type"] == "FloatingPointError"
    assert failures[0]["error_message"] == "forced failure"
    assert failures[0]["seed"] == doomed.seed
    assert len(json.loads(failures[0]["params_json"])["attempts"]) == 2
    df = read_dataset(out).to_pandas()
    assert len(df) == len(plan) - 1 and doomed.record_id not in set(df.record_id)
    assert flaky.record_id in set(df.record_id)
    assert manifest["failures"] == 1
    assert manifest["generation"]["retried"] == {flaky.record_id: record.RETRY_RTOL}
    assert manifest["generation"]["integration_method"] == "auto"  # the default
    assert manifest["counts"]["records"] == len(plan) - 1


def test_one_pass_per_stage_for_an_on_track_pit(tmp_path, monkeypatch):
    """One record, retry included: the quasi-static equilibrium is solved and ModelOptions
    built once; simulate() starts from that very solution (it solves none itself), and the pit
    and the row's defect_orientation carry the direction placed from it."""
    path = write_config(tmp_path)
    path.write_text(path.read_text().replace("outer_clock = 6",
                                             "outer_clock = 6\nball_on_track_fraction = 1.0"))
    config = load_config(path)
    spec = next(s for s in make_plan(config) if s.fault_type == "ball")
    pit = spec.defect_orientation
    assert pit.placement == "on_track" and pit.direction is None
    solves, built, calls, inside = [], [], [], []
    real_solve, real_options, real_simulate = (record.solve_start, record.ModelOptions,
                                               record.simulate)
    inner_solve = simulate_module.solve_start

    def solve(*args, **kw):
        solves.append(real_solve(*args, **kw))
        return solves[-1]

    def options(**kw):
        built.append(kw)
        return real_options(**kw)

    def fake(bearing, operating, **kw):
        calls.append(kw)
        result = real_simulate(bearing, operating, **kw)
        if len(calls) == 1:  # the first attempt fails: the retry must reuse the inputs
            return dataclasses.replace(result, status=Status.STEP_UNDERFLOW, message="forced")
        return result

    monkeypatch.setattr(record, "solve_start", solve)
    monkeypatch.setattr(record, "ModelOptions", options)
    monkeypatch.setattr(record, "simulate", fake)
    monkeypatch.setattr(simulate_module, "solve_start",
                        lambda *a, **kw: inside.append(a) or inner_solve(*a, **kw))
    out = record.produce_record(spec, config.bearing, "test")
    assert out["failure"] is None and out["attempts"] == 2
    assert len(solves) == 1 and len(built) == 1 and inside == []
    assert [kw["quasistatic"] for kw in calls] == [solves[0], solves[0]]
    assert calls[0]["quasistatic"] is solves[0] and calls[1]["quasistatic"] is solves[0]
    assert calls[0]["options"] is calls[1]["options"]
    bearing = config.bearing.at(spec.contact_angle_deg)
    want = pit_direction_on_track(solves[0], bearing, 0, "inner", pit.track_phase_rad,
                                  pit.attitude)
    assert all(kw["ball_defect"].direction == want for kw in calls)
    row = json.loads(out["rows"][0]["defect_orientation"])
    assert row == {"placement": "on_track", "race": "inner",
                   "track_phase_rad": pit.track_phase_rad, "attitude": list(pit.attitude),
                   "direction": list(want)}


# --------------------------------------------------------------------------------------------
# The sensor path against closed forms
# --------------------------------------------------------------------------------------------
