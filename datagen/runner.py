"""The sweep runner: a dataset config in, a labelled Parquet dataset out.

``python -m datagen --config configs/X.toml --out DIR`` (see :mod:`datagen.__main__`) calls
:func:`generate`. Every option and the output directory are checked before anything is written
(:func:`check_options`, :func:`check_output`); the plan (:func:`datagen.plan.make_plan`) is then
produced record by record (:func:`datagen.record.produce_record`: one simulation run per
record, one row per record and channel, and the retry policy) and assembled into shards.

Failures
    A record that fails on its retry goes to ``failures.parquet`` and the other records go on.
    A record that succeeds on its retry is an ordinary record (its tolerance is listed under
    ``generation.retried`` in the manifest).
Execution
    joblib: ``loky`` processes by default (``workers`` = ``os.cpu_count()``), or joblib's
    ``dask`` backend on a ``distributed.Client`` (``scheduler`` address, or a LocalCluster of
    ``workers`` single-threaded processes). Numba is compiled once in the parent (a tiny
    simulation, :func:`datagen.record.warm_up`) before the fan-out, so workers load the
    kernels from the on-disk cache (``NUMBA_CACHE_DIR``, which :mod:`datagen.__main__` sets
    before numba is imported), and each worker runs one thread
    (:data:`datagen.record.WORKER_ENV`). ``workers = 1`` runs in-process.
Output layout
    The dataset is built in ``DIR.incomplete`` (:func:`simcore.atomic.incomplete_dir`) and
    renamed to ``DIR`` when complete (:func:`simcore.atomic.publish`):
    ``records/SPLIT-SSSSS-of-NNNNN.parquet`` (each split sharded on its own, ``shard_size``
    records a shard in plan order, :func:`datagen.shards.plan_shards`; written atomically by
    the parent when all their records are done), ``manifest.json``, ``failures.parquet`` (only
    if some record failed), the ``README.md`` card and ``examples.png`` (:mod:`datagen.card`).
    While running, ``DIR.incomplete/.bearingsim-run.json`` holds the config hash and the
    schema version (for ``--resume``) and ``.failures.parquet`` the failures so far (hidden
    files, removed before the rename).
Resume
    ``resume=True`` continues ``DIR.incomplete``: shards already complete
    (:func:`datagen.shards.missing_shards`) are kept, not recomputed; a different config
    (hash), or a run started by a bearingsim of another schema version, is refused. Without
    ``resume`` an existing ``DIR`` or ``DIR.incomplete`` is an error unless ``overwrite``.
    Resuming a complete ``DIR`` of the same config does nothing.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from datagen.config import BearingSpec, DatasetConfig
from datagen.labels import class_map
from datagen.manifest import (
    MANIFEST_NAME,
    RecordCounter,
    build_manifest,
    package_version,
    read_manifest,
    write_manifest,
)
from datagen.plan import RecordSpec, make_plan, plan_summary
from datagen.record import FIRST_RTOL, RETRY_RTOL, WORKER_ENV, produce_record, warm_up
from datagen.schema import FAILURE_SCHEMA, SCHEMA_VERSION, to_failure_table, to_record_table
from datagen.shards import (
    FAILURES_NAME,
    RECORDS_DIR,
    missing_shards,
    plan_shards,
    shard_entry,
    write_failures,
    write_parquet,
    write_shard,
)
from simcore.atomic import (
    atomic_write_bytes,
    check_replaceable,
    incomplete_dir,
    publish,
    remove,
)
from simcore.errors import InputError, check_number

BACKENDS = ("loky", "dask")
MAX_WORKERS = 4096
RUN_STATE_NAME = ".bearingsim-run.json"
PARTIAL_FAILURES_NAME = ".failures.parquet"
#: Fixed real-time factor of ``--dry-run``'s estimate: simulated s per CPU s (settling
#: included), measured with the default integration method "auto" on the first 3 records of each
#: class of each preset's plan (``python -m datagen.bench``, one worker: record inputs,
#: simulation, sensor path and writing): the demo (cwru_6205_de at 1730-1797 rpm, 300-700 N,
#: u_sat = 0.1 m/s, 12 kHz) 6.84 s simulated in 14.5 s, 0.47; cwru_like_12k 12.6 s in 25.8 s,
#: 0.49. The heavy presets run 1.6-3 times slower (Paderborn 0.25, XJTU-SY 0.26-0.30, IMS
#: 0.16-0.18: their configs' cost comments; docs/model.md §6, "Heavy loads").
DRY_RUN_RTF = 0.48


# --------------------------------------------------------------------------------------------
# Progress
# --------------------------------------------------------------------------------------------
class Progress:
    """A tiny progress bar with ETA on stderr (silent when ``quiet``)."""

    def __init__(self, total: int, *, quiet: bool = False, stream=None, width: int = 30,
                 done: int = 0) -> None:
        self.total, self.done, self.quiet, self.width = total, done, quiet, width
        self.initial = done
        self.stream = sys.stderr if stream is None else stream
        self.start = time.perf_counter()
        self._last = 0.0

    def update(self, n: int = 1, *, force: bool = False) -> None:
        self.done += n
        if self.quiet:
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.2 and self.done < self.total:
            return
        self._last = now
        elapsed = now - self.start
        fresh = self.done - self.initial
        frac = self.done / self.total if self.total else 1.0
        if fresh > 0 and self.done < self.total:
            eta = _clock(elapsed / fresh * (self.total - self.done))
        elif self.done >= self.total:
            eta = "done"
        else:
            eta = "?"
        filled = int(round(frac * self.width))
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r[{bar}] {self.done}/{self.total} records "
                          f"{_clock(elapsed)} elapsed, ETA {eta} ")
        self.stream.flush()

    def close(self) -> None:
        if not self.quiet:
            self.update(0, force=True)
            self.stream.write("\n")
            self.stream.flush()


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


# --------------------------------------------------------------------------------------------
# Options and checks
# --------------------------------------------------------------------------------------------
@dataclass
class RunOptions:
    """What ``python -m datagen`` was asked to do (see :func:`check_options`)."""

    workers: int | None = None
    backend: str = "loky"
    scheduler: str | None = None
    resume: bool = False
    overwrite: bool = False
    quiet: bool = False
    dry_run: bool = False


def check_options(options: RunOptions) -> RunOptions:
    """Validate the options; fill in the default worker count.

    Raises
    ------
    InputError
        One line naming the option.
    """
    workers = options.workers
    if workers is None:
        workers = os.cpu_count() or 1
    workers = check_number("--workers", workers, integer=True, low=1, high=MAX_WORKERS)
    if options.backend not in BACKENDS:
        raise InputError(f"--backend: must be one of {', '.join(BACKENDS)} "
                         f"(got {options.backend!r})")
    if options.scheduler is not None:
        if options.backend != "dask":
            raise InputError("--scheduler: only with --backend dask")
        if not options.scheduler.strip():
            raise InputError("--scheduler: must not be empty")
    if options.resume and options.overwrite:
        raise InputError("--resume: cannot be combined with --overwrite")
    if options.backend == "dask":
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise InputError("--backend: dask needs the 'distributed' package "
                             "(pip install bearingsim[dask])") from None
    return RunOptions(workers=workers, backend=options.backend, scheduler=options.scheduler,
                      resume=options.resume, overwrite=options.overwrite, quiet=options.quiet,
                      dry_run=options.dry_run)


def _blank(directory: Path) -> bool:
    """Nothing in ``directory`` but hidden temporary files (a run killed as it started)."""
    return all(p.name.startswith(".") and ".tmp-" in p.name for p in directory.iterdir())


def _read_run_state(work: Path) -> dict[str, Any]:
    path = work / RUN_STATE_NAME
    if not path.is_file() and (work / MANIFEST_NAME).is_file():
        # killed between removing the run state and the rename: the manifest has the hash
        return {"config_hash": read_manifest(work).get("config_hash"),
                "schema_version": SCHEMA_VERSION}
    try:
        state = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"--resume: {work} is not a bearingsim generation (no "
                         f"{RUN_STATE_NAME}); remove it or use --overwrite") from None
    except (OSError, ValueError) as exc:
        raise InputError(f"--resume: cannot read {path}: {exc}") from None
    if not isinstance(state, dict) or "config_hash" not in state:
        raise InputError(f"--resume: {path} is damaged; remove {work} or use --overwrite")
    if state.get("schema_version", 1) != SCHEMA_VERSION:
        raise InputError(f"--resume: {work} was started by a bearingsim writing schema version "
                         f"{state.get('schema_version', 1)} (this one writes {SCHEMA_VERSION}); "
                         f"use --overwrite to start again")
    return state


def check_output(config: DatasetConfig, out: Path, options: RunOptions) -> str:
    """Decide what to do with the output paths, writing nothing.

    Returns
    -------
    str
        ``"fresh"`` (start in a new ``DIR.incomplete``), ``"resume"`` (continue it) or
        ``"done"`` (``--resume`` of a complete dataset of the same config).
    """
    work = incomplete_dir(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {out} exists and is not a directory")
    if work.exists() and not work.is_dir():
        raise InputError(f"--out: {work} exists and is not a directory")
    if options.resume:
        if out.exists() and (out / MANIFEST_NAME).is_file():
            manifest = read_manifest(out)
            if manifest.get("config_hash") != config.config_hash:
                raise InputError(f"--resume: {out} was generated from a different config "
                                 f"(hash {str(manifest.get('config_hash'))[:12]}, this config "
                                 f"{config.config_hash[:12]})")
            return "done"
        if out.exists() and any(out.iterdir()):
            raise InputError(f"--out: {out} exists and is not a bearingsim dataset")
        if work.exists() and _blank(work):
            return "fresh"
        if work.exists():
            state = _read_run_state(work)
            if state["config_hash"] != config.config_hash:
                raise InputError(f"--resume: {work} was started from a different config "
                                 f"(hash {str(state['config_hash'])[:12]}, this config "
                                 f"{config.config_hash[:12]})")
            return "resume"
        return "fresh"
    if work.exists() and not options.overwrite:
        raise InputError(f"--out: {work} exists (an interrupted run: use --resume to finish "
                         "it or --overwrite to start again)")
    check_replaceable(out, options.overwrite, MANIFEST_NAME)
    if options.overwrite and work.exists() and not (work / RUN_STATE_NAME).is_file() \
            and not (work / MANIFEST_NAME).is_file() and not _blank(work):
        raise InputError(f"--out: {work} is not a bearingsim generation; refusing to "
                         "overwrite it")
    return "fresh"


# --------------------------------------------------------------------------------------------
# Dry run
# --------------------------------------------------------------------------------------------
def estimate_seconds(plan: Sequence[RecordSpec], workers: int) -> float:
    """Wall-time estimate [s] from the fixed :data:`DRY_RUN_RTF` (no timing run)."""
    simulated = math.fsum(r.settle_s + r.duration_s for r in plan)
    return simulated / DRY_RUN_RTF / max(1, min(workers, len(plan) or 1))


def dry_run_text(config: DatasetConfig, plan: Sequence[RecordSpec], workers: int) -> str:
    """What ``--dry-run`` prints: counts per class and split, and the time estimate."""
    s = plan_summary(list(plan))
    n_shards = len(plan_shards([r.split for r in plan], config.shard_size))
    lines = [f"config {config.name} (hash {config.config_hash[:12]}): {s['records']} records, "
             f"{s['rows']} rows, {n_shards} shard(s) of up to {config.shard_size} records "
             f"(each split sharded on its own)",
             "per class (fault type): " + ", ".join(f"{k} {v}" for k, v in
                                                    s["fault_type"].items()),
             "per label: " + ", ".join(f"{k} {v}" for k, v in s["label"].items()),
             "per split: " + ", ".join(f"{k} {v}" for k, v in s["split"].items())]
    for split, counts in s["split_fault_type"].items():
        lines.append(f"  {split}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    if "sequences" in s:
        lines.append("run-to-failure sequences per split (each one run): " + ", ".join(
            f"{k} {v}" for k, v in s["sequences"].items()))
    est = estimate_seconds(plan, workers)
    lines.append(f"simulated {s['simulated_s']:.3g} s ({s['recorded_s']:.3g} s recorded); "
                 f"estimated time on {workers} worker(s): {_clock(est)} (fixed estimate at "
                 f"{DRY_RUN_RTF} simulated s per CPU s, compilation excluded; no timing run)")
    lines.append("dry run: nothing written")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Execution
# --------------------------------------------------------------------------------------------
def _iter_results(todo: list[RecordSpec], bearing_spec: BearingSpec, version: str,
                  options: RunOptions):
    """Results of :func:`produce_record` for ``todo``, in completion order."""
    if not todo:
        return
    if options.workers == 1 and options.backend == "loky":
        for spec in todo:
            yield produce_record(spec, bearing_spec, version)
        return
    import joblib

    calls = (joblib.delayed(produce_record)(spec, bearing_spec, version) for spec in todo)
    if options.backend == "loky":
        with joblib.parallel_config(backend="loky", inner_max_num_threads=1):
            parallel = joblib.Parallel(n_jobs=min(options.workers, len(todo)),
                                       return_as="generator_unordered", batch_size=1,
                                       pre_dispatch="2*n_jobs")
            yield from parallel(calls)
        return
    import distributed

    cluster = None
    if options.scheduler:
        client = distributed.Client(options.scheduler)
    else:
        cluster = distributed.LocalCluster(
            n_workers=options.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, env=dict(WORKER_ENV), silence_logs=40)
        client = distributed.Client(cluster)
    try:
        with joblib.parallel_config(backend="dask"):
            parallel = joblib.Parallel(return_as="generator_unordered", batch_size=1)
            yield from parallel(calls)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _write_partial_failures(work: Path, failures: dict[int, dict[str, Any]]) -> None:
    path = work / PARTIAL_FAILURES_NAME
    table = to_failure_table([failures[i] for i in sorted(failures)])
    write_parquet(table, path)


def _read_partial_failures(work: Path, plan: Sequence[RecordSpec]) -> dict[int, dict]:
    """Failures recorded so far (the hidden partial file and, after a kill during the final
    steps, the final ``failures.parquet``), keyed by position in ``plan``."""
    index = {spec.record_id: p for p, spec in enumerate(plan)}
    out: dict[int, dict] = {}
    for path in (work / FAILURES_NAME, work / PARTIAL_FAILURES_NAME):
        if path.is_file():
            rows = pq.read_table(path).cast(FAILURE_SCHEMA).to_pylist()
            out.update({index[r["record_id"]]: r for r in rows if r["record_id"] in index})
    return out


def generate(config: DatasetConfig, out: str | os.PathLike, options: RunOptions | None = None,
             *, plan: Sequence[RecordSpec] | None = None,
             log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Generate the dataset of ``config`` into ``out`` (see the module docstring).

    Parameters
    ----------
    config : DatasetConfig
        A validated config.
    out : path
        The dataset directory to create.
    options : RunOptions, optional
    plan : sequence of RecordSpec, optional
        A subset of ``make_plan(config)`` to generate instead of the whole plan (benchmarks).
    log : callable, optional
        Receives progress lines (default: stderr unless quiet).

    Returns
    -------
    dict
        The manifest written (for ``done``: the existing one), plus under the key
        ``"_run"`` the run's statistics (not written).

    Raises
    ------
    InputError
        Bad options or output paths, raised before anything is written.
    """
    options = check_options(options or RunOptions())
    out = Path(out)
    if log is None:
        log = (lambda _line: None) if options.quiet else (
            lambda line: print(line, file=sys.stderr, flush=True))
    full_plan = make_plan(config) if plan is None else list(plan)
    if options.dry_run:
        print(dry_run_text(config, full_plan, options.workers), flush=True)
        return {"_run": {"dry_run": True}}
    mode = check_output(config, out, options)
    if mode == "done":
        log(f"{out} is already complete (same config); nothing to do")
        manifest = read_manifest(out)
        manifest["_run"] = {"records_done": 0, "wall_s": 0.0}
        return manifest
    work = incomplete_dir(out)
    start = time.perf_counter()
    if mode == "fresh":
        if work.exists():
            remove(work)
        work.mkdir(parents=True)
        state = {"config_hash": config.config_hash, "schema_version": SCHEMA_VERSION,
                 "records": len(full_plan), "shard_size": config.shard_size}
        text = json.dumps(state, indent=2) + "\n"
        atomic_write_bytes(work / RUN_STATE_NAME, text.encode())
    manifest, stats = _build(config, full_plan, work, options, log)
    for name in (RUN_STATE_NAME, PARTIAL_FAILURES_NAME):
        (work / name).unlink(missing_ok=True)
    publish(work, out)
    stats["wall_s"] = time.perf_counter() - start
    log(f"wrote {manifest['counts']['records']} rows of {len(full_plan)} records "
        f"({manifest['failures']} failed) to {out} in {_clock(stats['wall_s'])}")
    manifest["_run"] = stats
    return manifest


def _build(config: DatasetConfig, plan: list[RecordSpec], work: Path, options: RunOptions,
           log: Callable[[str], None]) -> tuple[dict[str, Any], dict[str, Any]]:
    version = package_version()
    layout = plan_shards([spec.split for spec in plan], config.shard_size)
    shard_of = {p: k for k, shard in enumerate(layout) for p in shard.members}
    missing = set(missing_shards(work, layout))
    failures = {i: f for i, f in _read_partial_failures(work, plan).items()
                if shard_of[i] not in missing}
    todo = [plan[p] for k in sorted(missing) for p in layout[k].members]
    kept = len(layout) - len(missing)
    if kept:
        log(f"resuming: {kept} of {len(layout)} shard(s) complete, {len(todo)} record(s) to go")
    compile_s = warm_up(todo, config.bearing) if todo else 0.0
    progress = Progress(len(plan), quiet=options.quiet, done=len(plan) - len(todo))
    pending: dict[int, dict[int, dict[str, Any]]] = {k: {} for k in missing}
    retried: dict[int, float] = {}
    sim_start = time.perf_counter()
    cpu_s = 0.0
    position = {spec.index: p for p, spec in enumerate(plan)}  # a subset plan has gaps
    for result in _iter_results(todo, config.bearing, version, options):
        index = position[result["index"]]
        k = shard_of[index]
        pending[k][index] = result
        cpu_s += result["wall_s"]
        if result["failure"] is not None:
            failures[index] = result["failure"]
        elif result["attempts"] > 1:
            retried[index] = result["rtol"]
        progress.update()
        if len(pending[k]) == len(layout[k].members):
            done = pending.pop(k)
            if any(done[i]["failure"] is not None for i in done):
                _write_partial_failures(work, failures)
            rows = [row for i in sorted(done) if done[i]["rows"] for row in done[i]["rows"]]
            shard = layout[k]
            write_shard(rows, work, shard.split, shard.index, shard.total)
    progress.close()
    sim_wall = time.perf_counter() - sim_start
    if pending:  # pragma: no cover - a backend that lost results
        raise RuntimeError(f"records of shard(s) {sorted(pending)} never completed")
    counter = RecordCounter()
    labels: set[str] = set()
    entries = []
    for shard in layout:
        path = work / RECORDS_DIR / shard.name
        table = to_record_table(pq.read_table(path))
        counter.add(table)
        labels.update(table.column("label").to_pylist())
        entries.append(shard_entry(work, path))
    failure_info = write_failures([failures[i] for i in sorted(failures)], work)
    manifest = build_manifest(
        config=config.given, config_resolved=config.resolved(), class_map=class_map(labels),
        counts=counter.to_dict(), channel_units=counter.channel_units(),
        bearing=config.bearing.at(), shards=entries,
        failures=0 if failure_info is None else failure_info["rows"],
        extra={"generation": {
            "records_planned": len(plan),
            "records_failed": len(failures),
            "rows_per_record": len(config.record.channels),
            "record_id": ("record_id" if len(config.record.channels) == 1
                          else "record_id-channel"),
            "integration_method": config.record.integration_method,
            "rtol": FIRST_RTOL, "retry_rtol": RETRY_RTOL,
            "retried": {plan[i].record_id: retried[i] for i in sorted(retried)},
            "sensor": ("datagen.sensor (speed warp, structural modes, shaft 1x, background "
                       "and sensor noise)"),
        }})
    write_manifest(work, manifest)
    from datagen.card import write_card

    write_card(work, manifest, config)
    stats = {"records_done": len(todo), "shards_written": len(missing), "compile_s": compile_s,
             "simulate_wall_s": sim_wall, "worker_cpu_s": cpu_s,
             "records_per_s": len(todo) / sim_wall if sim_wall > 0 and todo else 0.0}
    return manifest, stats


__all__ = ["BACKENDS", "DRY_RUN_RTF", "RunOptions", "check_options", "check_output",
           "dry_run_text", "estimate_seconds", "generate"]
