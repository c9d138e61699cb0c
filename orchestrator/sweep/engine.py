"""The sweep engine: run a spec's points on local worker processes or on a Dask cluster,
append each finished point to the results table, skip finished points on resume.

Both paths run every point inside a `Worker` subprocess with the spec's timeout, so a crash or
a hang fails that point (failure "crash" or "timeout", with the reason) and never the sweep.
"""

from __future__ import annotations

import json
import os
import select
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from encdyn import atomic
from encdyn.errors import UserError
from encdyn.sweep import replicate, table
from encdyn.sweep.check import check_parameters
from encdyn.sweep.grid import Point, expand, overrides
from encdyn.sweep.point import spec_files
from encdyn.sweep.predict import Analysis, analyse
from encdyn.sweep.row import Row
from encdyn.sweep.spec import SweepSpec
from encdyn.sweep.table import RESULT_COLUMNS, ResultsTable
from encdyn.sweep.task import PointTask
from encdyn.sweep.worker import Worker, WorkerDied

TABLE_NAME = "results.csv"
META_NAME = "sweep.json"


@dataclass
class SweepOutcome:
    table: Path
    total: int
    skipped: int  # finished before (resume)
    ran: int
    passed: int
    elapsed_s: float
    analysis: Analysis  # the prediction against the measured rows (also in sweep.json)


def finished_rows(spec: SweepSpec, out_dir: Path) -> list[Row]:
    """The table's rows of this spec's points, in the spec's order (a table resumed under an
    edited spec holds others too; the spec's order groups the legends)."""
    order = {p.id: i for i, p in enumerate(expand(spec))}
    rows = [r for r in table.read(out_dir / TABLE_NAME) if r.id in order]
    return sorted(rows, key=lambda r: order[r.id])


def columns(spec: SweepSpec) -> list[str]:
    params = spec.params
    cols = ["id", "graph", "algorithm", *(["function"] if any(v.function for v in spec.points) else [])]
    cols += ["direction"] if spec.continuation else []
    cols += [*params, "repeat", *(m.name for m in spec.metrics)]
    cols += [f"end:{v}" for v in dict.fromkeys(spec.continuation.carry.values())] if spec.continuation else []
    return cols + list(RESULT_COLUMNS)


def task(spec: SweepSpec, point: Point, out_dir: Path, carried: dict[str, object]) -> PointTask:
    """What a worker needs to run one point (plain data: it is pickled to the worker)."""
    return PointTask(
        id=point.id,
        function=point.function or spec.point_function,
        graph=point.graph,
        algorithm=point.algorithm,
        engine=spec.engine,
        overrides={**spec_files(spec.path.parent, overrides(point.params), str(point.graph)), **carried},
        criteria=dict(spec.criteria),
        stop_time=spec.stop_time,
        step=point.params.get(spec.step_from) if spec.step_from else None,
        stop_periods=((float(point.params[spec.stop_periods[0]]), spec.stop_periods[1])  # type: ignore[arg-type]
                      if spec.stop_periods else None),
        metrics=tuple(spec.metrics),
        end_vars=tuple(sorted(set(spec.continuation.carry.values()))) if spec.continuation else (),
        series_path=str(out_dir / "series" / f"{point.id}.csv") if spec.save_series else None,
        whole_steps=spec.whole_steps,
    )


def _failed(reason: str) -> dict[str, Any]:
    kind = reason.partition(":")[0]
    return {"pass": False, "failure": kind if kind in ("crash", "timeout") else "error", "reason": reason}


class _Run:
    """Bookkeeping shared by both schedulers: readiness of chained points, rows, progress."""

    def __init__(self, spec: SweepSpec, out_dir: Path, resume: bool, progress: bool,
                 limit: int | None, points: list[Point]) -> None:
        self.spec, self.out_dir = spec, out_dir
        self.table = ResultsTable(out_dir / TABLE_NAME, columns(spec))
        self.done = self.table.open(resume)
        points = points[:limit]
        self.total = len(points)
        todo = [p for p in points if p.id not in self.done]
        self.skipped = self.total - len(todo)
        self.waiting: dict[str, list[Point]] = {}
        self.ready: deque[Point] = deque()
        for p in todo:
            if p.after is None or p.after in self.done:
                self.ready.append(p)
            else:
                self.waiting.setdefault(p.after, []).append(p)
        self.ran = self.passed = 0
        self.bar = tqdm(total=len(todo), unit="point", disable=not progress, dynamic_ncols=True,
                        desc=spec.name, file=sys.stderr)

    def carried(self, p: Point) -> dict[str, object]:
        if p.after is None:
            return {}
        prev = self.done.get(p.after, {})
        out: dict[str, object] = {}
        for param, var in p.carry.items():
            value = prev.get(f"end:{var}", "")
            if value != "":
                out[param] = float(value)
        return out

    def task(self, p: Point) -> PointTask:
        return task(self.spec, p, self.out_dir, self.carried(p))

    def finish(self, p: Point, result: dict[str, Any]) -> list[Point]:
        """Record a finished point; return the chained points it makes ready."""
        graph = os.path.relpath(p.graph, self.spec.path.parent)
        row = {**result, **p.columns(), "graph": graph, "id": p.id}
        if row.get("reason"):  # one line in the table (FMU logs span several)
            row["reason"] = " ".join(str(row["reason"]).split())[:400]
        self.table.append(row)
        self.done[p.id] = self.table.rows[p.id]
        self.ran += 1
        self.passed += bool(result.get("pass"))
        self.bar.update(1)
        self.bar.set_postfix(passed=self.passed, failed=self.ran - self.passed)
        return self.waiting.pop(p.id, [])

    def close(self) -> None:
        self.bar.close()
        self.table.close()


def reply_row(reply: dict[str, Any]) -> dict[str, Any]:
    return reply["row"] if reply.get("ok") else _failed(reply["reason"])


def _run_local(run: _Run, n_workers: int) -> None:
    timeout = run.spec.timeout
    functions = tuple(sorted({run.spec.point_function, *(v.function for v in run.spec.points if v.function)}))
    workers = [Worker(preload=functions) for _ in range(max(1, min(n_workers, len(run.ready) or 1)))]
    try:
        while run.ready or any(w.busy for w in workers):
            for w in workers:
                if not w.busy and run.ready:
                    p = _take(run.ready, w.key, {o.key for o in workers if o.busy})
                    try:
                        w.submit(run.task(p), timeout, point=p, key=p.key_group())
                    except WorkerDied as exc:  # the worker could not even start
                        run.ready.extend(run.finish(p, _failed(str(exc))))
            busy = [w for w in workers if w.busy]
            if not busy:  # every free worker failed to start: the next ones try again
                continue
            wait = max(0.0, min(w.deadline for w in busy) - time.monotonic())
            readable, _, _ = select.select([w.fileno for w in busy], [], [], wait)
            now = time.monotonic()
            for w in busy:
                p = w.point
                started = w.deadline - timeout
                if w.fileno in readable:
                    try:
                        result = reply_row(w.collect())
                    except WorkerDied as exc:
                        result = _failed(str(exc))
                elif now >= w.deadline:
                    result = _failed(w.expire(timeout))
                else:
                    continue
                result["elapsed_s"] = round(time.monotonic() - started, 3)
                run.ready.extend(run.finish(p, result))
    finally:
        for w in workers:
            w.close()


def _take(ready: deque[Point], key: object, taken: set[object]) -> Point:
    """The next ready point: one with the worker's last key (it reuses that key), else one whose
    key no other worker is using (so a key is generated once, not once per worker), else any."""
    for wanted in (lambda k: k == key, lambda k: k not in taken):
        for i, p in enumerate(ready):
            if wanted(p.key_group()):
                del ready[i]
                return p
    return ready.popleft()


_local = threading.local()


def dask_point(point_task: PointTask, sys_path: list[str], timeout: float) -> dict[str, Any]:
    """Runs on a Dask worker: the point goes to this thread's own Worker subprocess."""
    worker = getattr(_local, "worker", None)
    if worker is None:
        worker = _local.worker = Worker(sys_path, (point_task.function,))
    started = time.monotonic()
    try:
        result = reply_row(worker.run(point_task, timeout))
    except WorkerDied as exc:
        result = _failed(str(exc))
    result["elapsed_s"] = round(time.monotonic() - started, 3)
    return result


def _connect(address: str) -> Any:
    from distributed import Client

    try:
        return Client(address, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise UserError(f"--scheduler {address}: cannot connect to the Dask scheduler: {exc}") from None


def _run_dask(run: _Run, client: Any) -> None:
    from distributed import as_completed

    futures: dict[Any, Point] = {}

    def submit(points: Iterable[Point]) -> list[Any]:
        new = []
        for p in points:
            f = client.submit(dask_point, run.task(p), sys.path, run.spec.timeout,
                              key=f"encdyn-point-{p.id}", pure=False, retries=0)
            futures[f] = p
            new.append(f)
        return new

    ac = as_completed(submit(list(run.ready)))
    run.ready.clear()
    for fut in ac:
        p = futures.pop(fut)
        try:
            result = fut.result()
        except Exception as exc:  # the Dask worker itself died or the task was lost
            result = _failed(f"crash: the Dask task failed: {type(exc).__name__}: {exc}")
        for f in submit(run.finish(p, result)):
            ac.add(f)


def run_sweep(
    spec: SweepSpec,
    out_dir: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
    on_start: Callable[[int, int, int], None] | None = None,
    limit: int | None = None,
) -> SweepOutcome:
    """Run the spec's points (the first `limit` of them, in run order, when given). With
    adaptive seed replication ([replicate]) in two waves: the first seeds of every cell, then
    the remaining seeds of the edge cells (encdyn.sweep.replicate)."""
    start = time.monotonic()
    points = expand(spec)
    check_parameters(spec, points)  # before the table: a bad parameter writes nothing
    client = _connect(scheduler) if scheduler else None  # before the table: a bad address writes nothing
    total = skipped = ran = passed = 0
    done: dict[str, Row] = {}  # rows finished so far: the next wave chooses from them
    try:
        for i, wave in enumerate(replicate.waves(spec)):
            select = wave(points, done)
            run = _Run(spec, Path(out_dir), resume or i > 0, progress, limit,
                       [p for p in points if select(p)])
            if on_start is not None and (i == 0 or run.total):
                on_start(run.total, run.skipped, i)
            try:
                if client is not None:
                    _run_dask(run, client)
                else:
                    _run_local(run, workers or os.cpu_count() or 1)
            finally:
                run.close()
            if run.waiting:  # only if a predecessor was never run, which expand() rules out
                raise AssertionError(f"chained points never became ready: {sorted(run.waiting)}")
            done = run.done
            total, skipped = total + run.total, skipped + run.skipped
            ran, passed = ran + run.ran, passed + run.passed
    finally:
        if client is not None:
            client.close()
    elapsed = time.monotonic() - start
    analysis = analyse(spec, finished_rows(spec, Path(out_dir)))
    meta = {
        "spec": str(spec.path), "name": spec.name, "table": TABLE_NAME,
        "points": total, "skipped": skipped, "ran": ran,
        "elapsed_s": round(elapsed, 3), "workers": None if scheduler else workers or os.cpu_count() or 1,
        "scheduler": scheduler, "columns": columns(spec), "prediction": analysis.prediction,
    }
    atomic.write_text(Path(out_dir) / META_NAME, json.dumps(meta, indent=2) + "\n")
    return SweepOutcome(Path(out_dir) / TABLE_NAME, total, skipped, ran, passed, elapsed, analysis)


def record(out_dir: Path, **entries: object) -> None:
    """Update sweep.json with these entries (the figures drawn, a prediction made anew)."""
    path = Path(out_dir) / META_NAME
    if path.is_file():
        meta = json.loads(path.read_text())
        meta.update(entries)
        atomic.write_text(path, json.dumps(meta, indent=2) + "\n")
