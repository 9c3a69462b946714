"""A real Dask cluster for the study tests: `dask scheduler` and `dask worker` processes on 127.0.0.1,
each started here and stopped by its own handle (terminate, then kill), whatever the test did."""
import contextlib
import json
import subprocess
import time

PYTHON = "/usr/bin/python3"


def _stop(procs):
    for proc in reversed(procs):
        if proc.poll() is None:
            proc.terminate()
    for proc in reversed(procs):
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


@contextlib.contextmanager
def dask_cluster(tmp_path, env, workers=2, preload=None, nanny=True):
    """Yields (address, scheduler, [worker processes]) once every worker has joined. preload: a file
    each worker runs at its start (dask worker --preload); nanny=False makes each worker process the
    one started here (so that killing it kills the worker, with no nanny to restart it)."""
    scheduler_file = tmp_path / "scheduler.json"
    procs = []
    try:
        procs.append(subprocess.Popen(
            [PYTHON, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(scheduler_file)],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 30
        while not scheduler_file.exists() and time.monotonic() < deadline:
            assert procs[0].poll() is None, "the scheduler exited"
            time.sleep(0.2)
        time.sleep(0.2)  # written whole
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        extra = (["--preload", str(preload)] if preload else []) + ([] if nanny else ["--no-nanny"])
        for _ in range(workers):
            procs.append(subprocess.Popen(
                [PYTHON, "-m", "distributed.cli.dask_worker", address, "--nworkers", "1", "--nthreads", "1",
                 "--host", "127.0.0.1", "--no-dashboard", *extra],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        import distributed

        with distributed.Client(address, timeout="30s") as client:  # every worker joined: all get tasks
            client.wait_for_workers(workers, timeout=120)
        yield address, procs[0], procs[1:]
    finally:
        _stop(procs)
