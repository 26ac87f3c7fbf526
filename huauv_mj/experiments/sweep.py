"""``huauv sweep``: run a campaign on mujoco.batch, a local process pool or a Ray cluster,
resumably.

Backends: ``batch`` (the default) runs the jobs in batches of up to :data:`BATCH` vehicles
on :class:`~huauv_mj.sim.batch.BatchSimulation`, on every core of this machine; ``local`` runs
one :class:`~huauv_mj.sim.simulation.Simulation` per job on a process pool; ``ray`` sends
batches to a Ray cluster's workers. All give the same records.

Results go to ``DIR/samples.jsonl`` one line per job as each finishes (appended, flushed and
fsynced), so an interrupted campaign loses at most the jobs in flight; rerunning it skips the
jobs already recorded (a torn last line is dropped). ``DIR/campaign.json`` records the
campaign's settings, and a rerun with different settings is refused. The summary is written
atomically to ``summary.csv`` and ``summary.md``.
"""

from __future__ import annotations

import concurrent.futures
import json
import math
import multiprocessing
import os
import socket
from collections.abc import Iterable, Sequence
from pathlib import Path

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.files import atomic_write
from huauv_mj.experiments import campaign, tables
from huauv_mj.experiments.runs import check_writable, worker_init
from huauv_mj.sim.profile import Profile, timed

__all__ = ["check_ray_address", "json_ready", "read_records", "run_sweep", "summarise"]


def json_ready(value):
    """``value`` with every non-finite float (NaN, inf) as None: JSON has no NaN."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    return value


def read_records(path: Path) -> list[dict]:
    """The records in ``samples.jsonl``; a torn last line (no newline) is cut off the file."""
    if not path.exists():
        return []
    raw = path.read_bytes()
    whole = raw[: raw.rfind(b"\n") + 1]
    if len(whole) != len(raw):
        with open(path, "r+b") as f:
            f.truncate(len(whole))
    return [json.loads(line) for line in whole.decode().splitlines() if line.strip()]


def check_ray_address(address: str, timeout: float = 3.0) -> None:
    """Fail fast (ParameterError) unless ``host:port`` accepts a TCP connection."""
    host, _, port = address.rpartition(":")
    host = host.removeprefix("ray://") or "127.0.0.1"
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except (OSError, ValueError) as exc:
        raise ParameterError(f"Ray address {address!r} is unreachable ({exc})") from None


def _local(jobs: list[campaign.Job], workers: int) -> Iterable[dict]:
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(
        workers, mp_context=ctx, initializer=worker_init
    ) as pool:
        futures = [pool.submit(campaign.run_job, job) for job in jobs]
        try:
            for fut in concurrent.futures.as_completed(futures):
                yield fut.result()
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise


BATCH = 256  # jobs per batch: a resumed campaign loses at most the two batches in flight


def _batches(jobs: list[campaign.Job], size: int) -> list[list[campaign.Job]]:
    return [jobs[i : i + size] for i in range(0, len(jobs), size)]


def _batch(jobs: list[campaign.Job], workers: int, profile: Profile | None) -> Iterable[dict]:
    """The batches in turn, each run on a thread of its own while this one sets up the next
    and turns the last one's outcomes into records: the cores are not left idle while one
    thread compiles models and computes metrics."""
    chunks = _batches(jobs, BATCH)
    if not chunks:
        return
    sim = campaign.batch_of(chunks[0], workers, profile)
    with concurrent.futures.ThreadPoolExecutor(1) as runner:
        try:
            running = runner.submit(sim.run)
            for i, chunk in enumerate(chunks):
                last = i + 1 == len(chunks)
                ahead = None if last else campaign.batch_of(chunks[i + 1], workers, profile)
                outcomes = running.result()
                if ahead is not None:
                    sim, running = ahead, runner.submit(ahead.run)
                yield from campaign.records_of(chunk, outcomes, profile)
        finally:  # interrupted (or a batch failed): the one still running stops too
            sim.stopping.set()


def _ray(jobs: list[campaign.Job], address: str | None, workers: int) -> Iterable[dict]:
    try:
        import ray
    except ImportError:
        raise ParameterError("the Ray backend needs Ray: pip install 'huauv-mj[ray]'") from None
    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(campaign.run_jobs)
        size = max(1, min(BATCH, -(-len(jobs) // max(1, workers))))  # a batch per worker
        pending = [remote.remote(chunk, 1) for chunk in _batches(jobs, size)]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield from ray.get(done[0])
    finally:
        if started:
            ray.shutdown()


def run_sweep(
    samples: int,
    controllers: Sequence[str],
    manoeuvres: Sequence[str],
    spreads: dict[str, float],
    out: Path,
    seed: int = 0,
    backend: str = "batch",
    address: str | None = None,
    duration: float | None = None,
    jobs: int | None = None,
    progress: bool = True,
    profile: Profile | None = None,
) -> list[dict]:
    """Run (or resume) a campaign; return every record, in job order. ``profile`` (the batch
    backend's) takes the clocks of the run and of its records' I/O."""
    if backend not in ("batch", "local", "ray"):
        raise ParameterError(f"unknown backend {backend!r}; valid: batch, local, ray")
    if backend == "ray" and address:
        check_ray_address(address)  # before anything is written
    settings = {"seed": seed, "spreads": spreads, "duration": duration}
    out = check_writable(out)
    config = out / "campaign.json"
    if config.exists() and json.loads(config.read_text()) != settings:
        raise ParameterError(f"{out} holds a campaign with other settings ({config})")
    atomic_write(config, lambda f: f.write(json.dumps(settings, indent=1).encode()))
    store = out / "samples.jsonl"
    done = {(r["sample"], r["controller"], r["manoeuvre"]) for r in read_records(store)}
    todo = [
        campaign.Job(campaign.draw(i, seed, spreads), c, m, duration)
        for i in range(samples)
        for c in controllers
        for m in manoeuvres
        if (i, c, m) not in done
    ]
    workers = max(1, jobs or os.cpu_count() or 1)
    if backend == "ray":
        stream = _ray(todo, address, workers)
    elif backend == "local":
        stream = _local(todo, workers)
    else:
        stream = _batch(todo, workers, profile)
    bar = None
    if progress and todo:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), unit="run", desc="sweep", delay=2.0)
    with open(store, "a", encoding="utf-8") as f:
        for record in stream:
            with timed(profile, "records"):
                f.write(json.dumps(json_ready(record)) + "\n")
                f.flush()
                os.fsync(f.fileno())
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    with timed(profile, "records"):
        records = read_records(store)
        wanted = {(i, c, m) for i in range(samples) for c in controllers for m in manoeuvres}
        records = [r for r in records if (r["sample"], r["controller"], r["manoeuvre"]) in wanted]
        records.sort(key=lambda r: (r["sample"], r["controller"], r["manoeuvre"]))
        write_summary(out, records, controllers, manoeuvres)
    return records


def summarise(records: list[dict], controllers: Sequence[str], manoeuvres: Sequence[str]):
    rows = []
    for m in manoeuvres:
        for c in controllers:
            rs = [r for r in records if r["controller"] == c and r["manoeuvre"] == m]
            ok = [r for r in rs if r["success"]]
            over = [r["metrics"]["overshoot_m"] for r in rs if r["metrics"]]
            settle = [
                r["metrics"]["settling_s"]
                for r in rs
                if r["metrics"] and r["metrics"]["settling_s"] is not None
            ]
            causes: dict[str, int] = {}
            for r in rs:
                if not r["success"]:
                    key = r["cause"].split(" (")[0] if r["outcome"] == "completed" else r["cause"]
                    causes[key] = causes.get(key, 0) + 1
            row = {"manoeuvre": m, "controller": c, "runs": len(rs),
                   "success_rate": len(ok) / len(rs) if rs else math.nan}  # fmt: skip
            for q in (50, 90, 99):
                row[f"overshoot_p{q}_m"] = tables.percentile(over, q)
            for q in (50, 90, 99):
                row[f"settling_p{q}_s"] = tables.percentile(settle, q)
            row["failures"] = "; ".join(f"{k}: {v}" for k, v in sorted(causes.items())) or "-"
            rows.append(row)
    return rows


def write_summary(out: Path, records: list[dict], controllers, manoeuvres) -> None:
    rows = summarise(records, controllers, manoeuvres)
    if not rows:
        return
    cell = lambda v: f"{v:.4g}" if isinstance(v, float) else v  # noqa: E731
    csv_text = tables.to_csv(rows, list(rows[0]), cell)
    atomic_write(out / "summary.csv", lambda f: f.write(csv_text.encode()))
    titles = ("manoeuvre", "controller", "runs", "success", "overshoot p50/p90/p99 [m]",
              "settling p50/p90/p99 [s]", "failures")  # fmt: skip

    def cells(r: dict) -> list[str]:
        over = "/".join(f"{r[f'overshoot_p{q}_m']:.3f}" for q in (50, 90, 99))
        settle = "/".join(f"{r[f'settling_p{q}_s']:.2f}" for q in (50, 90, 99))
        rate = f"{100 * r['success_rate']:.1f} %"
        return [r["manoeuvre"], r["controller"], str(r["runs"]), rate, over, settle, r["failures"]]

    text = tables.to_markdown(titles, map(cells, rows))
    atomic_write(out / "summary.md", lambda f: f.write(text.encode()))
