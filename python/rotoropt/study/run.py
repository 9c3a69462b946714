"""The driver of a study: python3 -m rotoropt.study STUDY.toml --out DIR [--scheduler ADDRESS]
[--workers N] [--resume] (docs/studies.md).

A study is a number of units (a sweep's points, a multi-start's starts, a Monte Carlo's samples), run
by the study's kind (rotoropt.study.<kind>.Kind: its units, the task function, its files). Tasks are
batches of unit indices, submitted to a Dask cluster (a LocalCluster on 127.0.0.1 unless --scheduler
names one); each finished task is committed to DIR/study.sqlite as it ends; at the end the kind's
files (DIR/results.csv, ...) and DIR/study.json are written (temporary file, then rename) from the
database.

Exit status: 0 the study ran (whatever its points' statuses: they are results); 2 bad input (one
line); 6 incomplete: a task raised (a lost worker, ...) and its points are not stored: --resume
analyses them; 130 interrupted (SIGINT): the tasks committed so far stay, --resume continues.
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import importlib
import json
import logging
import os
import sys
import time

from rotoropt.study.spec import Study, StudyInputError, load_study
from rotoropt.study.store import FORMAT, Store

EXIT_INCOMPLETE = 6


def make_kind(study: Study):
    """The kind's runner of `study` (its checks done: StudyInputError otherwise)."""
    return importlib.import_module(f"rotoropt.study.{study.kind}").Kind(study)


def _identity(study: Study, kind) -> dict:
    return {
        "format": FORMAT,
        "kind": study.kind,
        "case": study.case,
        "case_sha256": hashlib.sha256(kind.case_text.encode()).hexdigest(),
        **kind.identity(),
        "units": str(kind.size),
    }


def _open_store(study: Study, kind, out: str, resume: bool) -> Store:
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise StudyInputError(f"--out: cannot create the directory {out} ({e.strerror})") from None
    path = os.path.join(out, "study.sqlite")
    exists = os.path.exists(path)
    if exists and not resume:
        raise StudyInputError(f"{path}: holds a study already: give --resume to continue it, or another --out")
    store = Store(path)
    want = _identity(study, kind)
    have = store.identity()
    if not have:
        store.set_identity(want)
    else:
        for key, value in want.items():
            if have.get(key) != value:
                store.close()
                raise StudyInputError(
                    f"{path}: {key}: the stored study has {have.get(key)!r}, {study.path} gives {value!r} "
                    "(--resume continues the same study)")
    return store


def _write_atomic(path: str, text: str):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _client(scheduler: str | None, workers: int | None):
    import distributed  # only when a study runs

    if scheduler:
        try:
            client = distributed.Client(scheduler, timeout="20s")
        except (OSError, ValueError, TypeError) as e:
            raise StudyInputError(f"--scheduler {scheduler}: cannot connect ({' '.join(str(e).split())})") from None
        try:
            client.wait_for_workers(1, timeout=120)
        except (TimeoutError, distributed.TimeoutError):
            client.close()
            raise StudyInputError(f"--scheduler {scheduler}: no worker joined in 120 s (start them with "
                                  "dask worker ADDRESS)") from None
        return client, None
    cluster = distributed.LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                       processes=True, host="127.0.0.1", dashboard_address=None,
                                       silence_logs=logging.ERROR, preload=["rotoropt.study.worker"])
    return distributed.Client(cluster), cluster


def run_study(study: Study, out: str, scheduler: str | None = None, workers: int | None = None,
              resume: bool = False, log=sys.stderr) -> int:
    """Run `study` into `out`; the exit status (module docstring)."""
    kind = make_kind(study)
    if kind.notice:
        print(kind.notice, file=log)
    store = _open_store(study, kind, out, resume)
    unit = kind.unit
    try:
        n_units = kind.size
        stored = store.stored()
        todo = [i for i in range(n_units) if i not in stored]
        failed = store.failed()
        done = n_units - len(todo)
        errors = []
        if todo:
            import distributed

            try:
                client, cluster = _client(scheduler, workers)
            except StudyInputError:
                if not stored and store.runs() == 0:  # nothing of this study yet: as if never begun
                    store.close()
                    store.remove()
                raise
            try:
                threads = sum(client.nthreads().values())
                batch = study.batch or kind.default_batch(threads)
                # Strided: task k takes the units k, k + n, k + 2n, ... of those to do (n tasks), so that
                # the units' costs (a sweep's fast and slow corners) mix in every task and the tasks
                # cost about the same: with a few tasks per worker, consecutive batches leave one
                # worker with the slow corner while the other waits.
                n_tasks = -(-len(todo) // batch)
                batches = [todo[k::n_tasks] for k in range(n_tasks)]
                run = store.begin_run(scheduler or f"LocalCluster({len(client.nthreads())} workers)", len(todo))
                print(f"study {study.path}: {n_units} {unit}, {done} stored, {len(todo)} to run in "
                      f"{len(batches)} tasks of up to {batch} on {threads} worker threads (run {run})", file=log)
                start = time.monotonic()
                futures = {}
                for task, indices in enumerate(batches):
                    futures[client.submit(kind.task, kind.state, indices, pure=False,
                                          key=f"rotoropt-{study.kind}-{run}-{task}-{os.getpid()}")] = (task, indices)
                pending = len(futures)
                ran = lost = 0
                for future in distributed.as_completed(futures):
                    task, indices = futures[future]
                    pending -= 1
                    try:
                        got, results, seconds, worker = future.result()
                    except Exception as e:  # a task that raised, a worker lost too often: its units stay to do
                        errors.append(f"task {task} ({unit} {', '.join(map(str, indices))}): "
                                      f"{type(e).__name__}: {' '.join(str(e).split())}")
                        print(f"study: {errors[-1]}", file=log)
                        lost += len(indices)
                        continue
                    store.commit_task(run, task, got, results, seconds, worker)
                    ran += len(got)
                    done += len(got)
                    failed += sum(r["status"] != "ok" for r in results)
                    elapsed = time.monotonic() - start
                    left = elapsed / ran * (len(todo) - ran - lost)
                    print(f"study: {done}/{n_units} done, {failed} failed, {min(pending, threads)} tasks "
                          f"running, about {max(left, 0.0):.0f} s left", file=log, flush=True)
                # From the first submission to the last commit: what the workers' number changes.
                print(f"study: ran {ran} {unit} in {len(batches)} tasks in {time.monotonic() - start:.2f} s on "
                      f"{threads} worker threads", file=log)
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
        if errors:
            print(f"study: {len(errors)} task(s) raised; {n_units - len(store.stored())} {unit} not stored: "
                  f"run again with --resume", file=log)
            return EXIT_INCOMPLETE
        results = store.results()
        files = kind.files(results)
        summary, lines = kind.summary(results)
        columns = next(iter(files["results.csv"].splitlines()), "")
        doc = {"format": "rotoropt-study", "format_version": 1, "kind": study.kind, "study": study.path,
               "case": study.case, "unit": unit, "size": n_units, "ok": n_units - failed, "failed": failed,
               "columns": next(csv.reader([columns])) if columns else [], **summary}
        files["study.json"] = json.dumps(doc, indent=1, allow_nan=False) + "\n"
        for name, text in files.items():
            _write_atomic(os.path.join(out, name), text)
        print(f"study {study.path}: {n_units} {unit}, {n_units - failed} ok, {failed} failed, into "
              f"{os.path.join(out, 'results.csv')}", file=log)
        for line in lines:
            print(line, file=log)
        return 0
    finally:
        store.close()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python3 -m rotoropt.study",
                                     description="Run a study of a case on a Dask cluster (docs/studies.md).")
    parser.add_argument("study", help="the study file (TOML)")
    parser.add_argument("--out", required=True, help="directory for study.sqlite and results.csv")
    parser.add_argument("--scheduler", help="a Dask scheduler's address, e.g. tcp://host:8786 "
                        "(default: a local cluster on 127.0.0.1)")
    parser.add_argument("--workers", type=int, help="worker processes of the local cluster (default: the cores)")
    parser.add_argument("--resume", action="store_true", help="continue the study in --out: run only "
                        "the tasks not stored")
    args = parser.parse_args(argv)
    try:
        if args.workers is not None and args.workers < 1:
            raise StudyInputError(f"--workers: expected a positive integer, got {args.workers}")
        if args.workers is not None and args.scheduler:
            raise StudyInputError("--workers: the workers of --scheduler are its own (start them with dask worker)")
        return run_study(load_study(args.study), args.out, args.scheduler, args.workers, args.resume)
    except StudyInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"study: interrupted: the tasks committed to {os.path.join(args.out, 'study.sqlite')} stay; "
              "--resume continues", file=sys.stderr)
        return 130
