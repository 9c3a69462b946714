"""rotoropt.study on Dask (docs/studies.md): a sweep study's results.csv is `rotoropt sweep`'s sweep.csv
byte for byte (the reference is the command itself, run here on the same grid), on a local cluster and
on a scheduler and workers started here; --resume analyses only the points not stored; bad study input
is one line naming the file and the key, exit 2."""
import json
import os
import sqlite3
import subprocess
import time

import pytest

from conftest import BUILD, ROOT, run_cli, run_study as study

pytest.importorskip("distributed", reason="rotoropt.study runs on Dask: apt-get install python3-distributed")

PYTHON = "/usr/bin/python3"
CASE = ROOT / "cases/boxbeam.toml"
# 16 points: four free-stream speeds by four thrust levels, all of which trim.
PARAMETERS = {"flight.flight_speed": "0.1:0.25:0.05", "trim.CW_over_sigma": [0.06, 0.07, 0.08, 0.09]}
CLI_PARAMETERS = ["flight.flight_speed=0.1:0.25:0.05", "trim.CW_over_sigma=0.06,0.07,0.08,0.09"]
ENV = dict(os.environ, PYTHONPATH=str(BUILD / "python"))


def write_study(path, batch=None, **extra):
    lines = [f'case = "{CASE}"', 'kind = "sweep"']
    if batch:
        lines.append(f"batch = {batch}")
    lines += [f"{k} = {json.dumps(v)}" for k, v in extra.items()]
    lines.append("[parameters]")
    lines += [f'"{k}" = {json.dumps(v)}' for k, v in PARAMETERS.items()]
    path.write_text("\n".join(lines) + "\n")
    return path




def tasks_of_run(out, run):
    with sqlite3.connect(out / "study.sqlite") as db:
        return db.execute("SELECT task, first, count FROM tasks WHERE run = ?", (run,)).fetchall()


def points_of_run(out, run):
    with sqlite3.connect(out / "study.sqlite") as db:
        return sorted(i for (i,) in db.execute("SELECT idx FROM points WHERE run = ?", (run,)))


@pytest.fixture(scope="module")
def sweep_csv(tmp_path_factory):
    """The reference: `rotoropt sweep` over the same grid."""
    out = tmp_path_factory.mktemp("sweep")
    args = ["sweep", CASE, "--threads", "2", "--out", out]
    for p in CLI_PARAMETERS:
        args += ["--parameter", p]
    run_cli(*args)
    text = (out / "sweep.csv").read_bytes()
    assert text.count(b"\n") == 17
    return text


def test_local_cluster_gives_the_sweep_byte_for_byte(tmp_path, sweep_csv):
    out = tmp_path / "out"
    p = study(write_study(tmp_path / "study.toml"), "--out", out, "--workers", "2")
    assert p.returncode == 0, p.stderr
    assert (out / "results.csv").read_bytes() == sweep_csv
    assert "16/16 done" in p.stderr
    # Every point in exactly one task; the default batch gives several tasks per worker thread.
    tasks = tasks_of_run(out, 1)
    assert sum(c for _, _, c in tasks) == 16 and len(tasks) >= 4
    assert points_of_run(out, 1) == list(range(16))
    print(f"local cluster, 2 workers: {p.seconds:.1f} s")


@pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")  # Debian's tornado
def test_scheduler_and_workers_started_here_give_the_sweep(tmp_path, sweep_csv):
    from dask_cluster import dask_cluster

    with dask_cluster(tmp_path, ENV, workers=2) as (address, scheduler, _):
        out = tmp_path / "out"
        p = study(write_study(tmp_path / "study.toml"), "--out", out, "--scheduler", address)
        assert p.returncode == 0, p.stderr
        assert (out / "results.csv").read_bytes() == sweep_csv
        # The tasks ran on the two workers started here (their pids, under their nannies), not in the
        # driver or the scheduler.
        with sqlite3.connect(out / "study.sqlite") as db:
            pids = {w.rsplit(":", 1)[1] for (w,) in db.execute("SELECT worker FROM tasks")}
        assert len(pids) == 2 and str(scheduler.pid) not in pids
        print(f"scheduler and 2 workers: {p.seconds:.1f} s")


def test_multiblade_roots_and_a_refused_point_give_the_sweep(tmp_path):
    """The root columns are the union over the points (a bad_input row has none), the multiblade ones
    after the blade-frame ones; the refused point's message names the case as the study resolves it
    (relative to the study file)."""
    text = CASE.read_text().replace("[analysis]\n", '[analysis]\nstability_coordinates = "multiblade"\n', 1)
    (tmp_path / "multiblade.toml").write_text(text)
    # 2 t_b < h_s is a cross-key check: t_b = 0.5 with h_s = 0.9 is refused, each value alone is not.
    grid = {"blade.boxbeam.t_b": [0.3, 0.5], "blade.boxbeam.h_s": [0.9, 1.2]}
    out = tmp_path / "sweep"
    args = ["sweep", tmp_path / "multiblade.toml", "--threads", "2", "--out", out]
    for k, v in grid.items():
        args += ["--parameter", f"{k}={','.join(map(str, v))}"]
    run_cli(*args)
    reference = (out / "sweep.csv").read_bytes()
    assert b"bad_input" in reference and b"alpha_1F_regressive" in reference
    body = 'case = "multiblade.toml"\nkind = "sweep"\nbatch = 1\n[parameters]\n'
    body += "".join(f'"{k}" = {json.dumps(v)}\n' for k, v in grid.items())
    (tmp_path / "study.toml").write_text(body)
    p = study(tmp_path / "study.toml", "--out", tmp_path / "out", "--workers", "1")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "out/results.csv").read_bytes() == reference
    assert "3 ok, 1 failed" in p.stderr


def test_resume_analyses_only_the_points_not_stored(tmp_path, sweep_csv):
    out = tmp_path / "out"
    study_file = write_study(tmp_path / "study.toml", batch=2)
    p = study(study_file, "--out", out, "--workers", "2")
    assert p.returncode == 0, p.stderr
    # A run stopped part way: half the tasks' points (and the tasks) gone, results.csv gone.
    with sqlite3.connect(out / "study.sqlite") as db:
        lost = sorted(i for (i,) in db.execute("SELECT idx FROM points WHERE task % 2 = 1"))
        db.execute("DELETE FROM points WHERE task % 2 = 1")
        db.execute("DELETE FROM tasks WHERE task % 2 = 1")
    (out / "results.csv").unlink()
    assert len(lost) == 8
    again = study(study_file, "--out", out)
    assert again.returncode == 2 and "--resume" in again.stderr  # not over a stored study by mistake
    p = study(study_file, "--out", out, "--workers", "2", "--resume")
    assert p.returncode == 0, p.stderr
    assert "8 stored, 8 to run in 4 tasks" in p.stderr
    assert points_of_run(out, 2) == lost  # exactly the missing points, each once
    assert sum(c for _, _, c in tasks_of_run(out, 2)) == 8
    assert (out / "results.csv").read_bytes() == sweep_csv
    # Nothing left to do: no task, the same file again.
    (out / "results.csv").unlink()
    p = study(study_file, "--out", out, "--resume")
    assert p.returncode == 0, p.stderr
    assert tasks_of_run(out, 3) == [] and "to analyse" not in p.stderr
    assert (out / "results.csv").read_bytes() == sweep_csv


def test_resume_after_an_interrupted_run(tmp_path, sweep_csv):
    """The driver interrupted (SIGINT) after its first task: the tasks committed stay, --resume
    analyses only the others."""
    import signal

    out = tmp_path / "out"
    study_file = write_study(tmp_path / "study.toml", batch=1)
    driver = subprocess.Popen([PYTHON, "-m", "rotoropt.study", str(study_file), "--out", str(out), "--workers",
                               "1"], cwd=ROOT, env=ENV, stderr=subprocess.PIPE, text=True)
    try:
        for line in driver.stderr:
            if " done, " in line:
                driver.send_signal(signal.SIGINT)
                break
        rest = driver.communicate(timeout=60)[1]
    finally:
        if driver.poll() is None:
            driver.kill()
            driver.wait(timeout=10)
    assert driver.returncode == 130, rest
    assert not (out / "results.csv").exists()
    stored = points_of_run(out, 1)
    assert 1 <= len(stored) < 16
    p = study(study_file, "--out", out, "--workers", "2", "--resume")
    assert p.returncode == 0, p.stderr
    assert points_of_run(out, 2) == sorted(set(range(16)) - set(stored))
    assert (out / "results.csv").read_bytes() == sweep_csv


def test_resume_of_another_study_is_refused(tmp_path):
    from rotoropt.study import load_study
    from rotoropt.study.run import _open_store, make_kind

    out = tmp_path / "out"
    other = tmp_path / "other.toml"
    other.write_text(f'case = "{CASE}"\nkind = "sweep"\n[parameters]\n"trim.CW_over_sigma" = [0.07]\n')
    first = load_study(str(other))
    _open_store(first, make_kind(first), str(out), resume=False).close()  # its identity, no point
    p = study(write_study(tmp_path / "study.toml"), "--out", out, "--resume")
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "study.sqlite: parameters: " in lines[0], p.stderr


@pytest.mark.parametrize("body, key, problem", [
    ('case = "{case}"\nkind = "survey"\n[parameters]\n"trim.CW_over_sigma" = [0.07]\n', "kind",
     "expected one of 'sweep'"),
    ('case = "{case}"\n[parameters]\n"trim.CW_over_sigma" = [0.07]\n', "kind", "missing"),
    ('case = "{case}"\nkind = "sweep"\n', "parameters", "missing"),
    ('kind = "sweep"\n[parameters]\n"trim.CW_over_sigma" = [0.07]\n', "case", "missing"),
    ('case = "no-such.toml"\nkind = "sweep"\n[parameters]\n"trim.CW_over_sigma" = [0.07]\n', "case",
     "no-such.toml"),
    ('case = "{case}"\nkind = "sweep"\nbatch = 0\n[parameters]\n"trim.CW_over_sigma" = [0.07]\n', "batch",
     "positive integer"),
    ('case = "{case}"\nkind = "sweep"\nthreads = 2\n[parameters]\n"trim.CW_over_sigma" = [0.07]\n',
     "threads", "unknown key"),
    ('case = "{case}"\nkind = "sweep"\n[parameters]\n"trim.CW_over_sigma" = [0.07, "x"]\n',
     "parameters.trim.CW_over_sigma", "expected numbers"),
    # A value outside its key's range: the case reader's message, under the study's key.
    ('case = "{case}"\nkind = "sweep"\n[parameters]\nflight.flight_speed = "0.1:0.7:0.3"\n',
     "parameters.flight.flight_speed", "must be in [0, 0.5]"),
    ('case = "{case}"\nkind = "sweep"\n[parameters]\nflight.flight_speed = "0.3:0.1:0.1"\n',
     "parameters.flight.flight_speed", "below START"),
])
def test_bad_study_input_is_one_line_naming_the_file_and_key(tmp_path, body, key, problem):
    path = tmp_path / "study.toml"
    path.write_text(body.replace("{case}", str(CASE)))
    p = study(path, "--out", tmp_path / "out")
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert lines[0].startswith(f"error: {path}: {key}: ") and problem in lines[0], lines[0]
    assert not (tmp_path / "out").exists()  # nothing written


def test_a_scheduler_that_cannot_be_reached_is_one_line_and_leaves_no_study(tmp_path):
    p = study(write_study(tmp_path / "study.toml"), "--out", tmp_path / "out", "--scheduler", "nonsense://x")
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --scheduler nonsense://x: cannot connect"), p.stderr
    assert not (tmp_path / "out/study.sqlite").exists()  # the next run needs no --resume


# Loaded by each `dask worker --preload` of the kill tests: every sweep task marks its start
# (MARKS/<worker pid>-<first point>) and takes 0.3 s longer, so that a test can kill a process while a
# task is running. The driver pickles rotoropt.study.sweep.analyse_batch by its name; a worker resolves
# the name to this wrapper.
SLOW_TASKS = '''
import os, pathlib, time
import rotoropt.study.sweep as sweep
_analyse = sweep.__dict__.setdefault("_unwrapped_analyse_batch", sweep.analyse_batch)  # Dask imports this twice
def analyse_batch(state, indices):
    (pathlib.Path(os.environ["ROTOROPT_TEST_MARKS"]) / f"{os.getpid()}-{indices[0]}").touch()
    time.sleep(0.3)
    return _analyse(state, indices)
sweep.analyse_batch = analyse_batch
'''


def slow_cluster_env(tmp_path):
    marks = tmp_path / "marks"
    marks.mkdir()
    preload = tmp_path / "slow_tasks.py"
    preload.write_text(SLOW_TASKS)
    return preload, marks, dict(ENV, ROTOROPT_TEST_MARKS=str(marks))


def started(marks, pid):
    return {int(m.name.split("-")[1]) for m in marks.iterdir() if m.name.startswith(f"{pid}-")}


def committed(out, pid=None):
    """The points committed (by the worker of process `pid`, if given)."""
    if not (out / "study.sqlite").exists():
        return set()
    try:
        with sqlite3.connect(out / "study.sqlite") as db:
            rows = db.execute("SELECT p.idx, t.worker FROM points p JOIN tasks t ON p.run = t.run AND p.task = t.task")
            return {i for i, w in rows if pid is None or w.endswith(f":{pid}")}
    except sqlite3.OperationalError:  # the driver is creating it: no table yet
        return set()


def wait_for(condition, driver, seconds=60):
    deadline = time.monotonic() + seconds
    while not condition():
        assert driver.poll() is None, f"the driver ended first: {driver.communicate()[1]}"
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


@pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")
def test_a_worker_killed_while_the_sweep_runs_loses_nothing(tmp_path, sweep_csv):
    """SIGKILL of one of two workers (no nanny to restart it) while it runs a task: the scheduler
    gives that task to the other worker, every row is there and identical to the run without a kill."""
    from dask_cluster import dask_cluster

    preload, marks, env = slow_cluster_env(tmp_path)
    out = tmp_path / "out"
    with dask_cluster(tmp_path, env, workers=2, preload=preload, nanny=False) as (address, _, workers):
        victim, survivor = workers
        driver = subprocess.Popen([PYTHON, "-m", "rotoropt.study", str(write_study(tmp_path / "study.toml", batch=1)),
                                   "--out", str(out), "--scheduler", address], cwd=ROOT, env=ENV,
                                  stderr=subprocess.PIPE, text=True)
        try:
            # Once the victim has committed a task and begun another one (running: not committed).
            wait_for(lambda: committed(out, victim.pid) and started(marks, victim.pid) - committed(out), driver)
            victim.kill()
            victim.wait(timeout=10)
            err = driver.communicate(timeout=120)[1]
        finally:
            if driver.poll() is None:
                driver.kill()
                driver.wait(timeout=10)
    assert driver.returncode == 0, err
    assert (out / "results.csv").read_bytes() == sweep_csv
    assert committed(out) == set(range(16))
    lost = started(marks, victim.pid) - committed(out, victim.pid)  # begun by the victim, never ended there
    assert lost, "the victim was killed with no task running"
    assert lost <= committed(out, survivor.pid)  # redone by the other worker
    print(f"killed worker: points {sorted(lost)} redone by the other worker")


@pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")
def test_a_killed_driver_resumes_without_redoing_the_stored_tasks(tmp_path, sweep_csv):
    """SIGKILL of the driver part way (no handler runs): the tasks committed stay, and --resume on the
    same cluster runs exactly the others."""
    from dask_cluster import dask_cluster

    preload, marks, env = slow_cluster_env(tmp_path)
    out = tmp_path / "out"
    study_file = write_study(tmp_path / "study.toml", batch=1)
    with dask_cluster(tmp_path, env, workers=2, preload=preload) as (address, _, _):
        driver = subprocess.Popen([PYTHON, "-m", "rotoropt.study", str(study_file), "--out", str(out),
                                   "--scheduler", address], cwd=ROOT, env=ENV, stderr=subprocess.DEVNULL)
        try:
            wait_for(lambda: len(committed(out)) >= 4, driver)
            driver.kill()
            driver.wait(timeout=10)
        finally:
            if driver.poll() is None:
                driver.kill()
                driver.wait(timeout=10)
        assert driver.returncode == -9
        assert not (out / "results.csv").exists()
        stored = points_of_run(out, 1)
        assert 4 <= len(stored) < 16
        p = study(study_file, "--out", out, "--scheduler", address, "--resume")
    assert p.returncode == 0, p.stderr
    assert f"{len(stored)} stored, {16 - len(stored)} to run" in p.stderr
    assert points_of_run(out, 2) == sorted(set(range(16)) - set(stored))
    assert (out / "results.csv").read_bytes() == sweep_csv
