"""Shared fixtures of the Python tests: the build, the CLI, and the five paper optimizations (run once
per session, two at a time). The build directory is ROTOROPT_BUILD (default build/)."""
import concurrent.futures
import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("ROTOROPT_BUILD", ROOT / "build")).resolve()
sys.path.insert(0, str(BUILD / "python"))
sys.path.insert(0, str(ROOT / "tests/python"))

# The paper's five optimization cases (docs/optimization.md).
PAPER_CASES = ["generic-opt", "generic-opt-margin", "boxbeam-case1", "boxbeam-case2", "boxbeam-case3"]


def run_cli(*args, check=True, env=None):
    """Runs build/rotoropt with `args` from the repository root (`env`: variables to add); returns the
    CompletedProcess."""
    p = subprocess.run([str(BUILD / "rotoropt"), *map(str, args)], cwd=ROOT, capture_output=True, text=True,
                       timeout=600, env=dict(os.environ, **(env or {})))
    if check and p.returncode != 0:
        raise AssertionError(f"rotoropt {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p


def run_study(*args, timeout=300):
    """Runs `/usr/bin/python3 -m rotoropt.study` with `args` from the repository root, the build's
    package on PYTHONPATH; returns the CompletedProcess with its wall time as `.seconds`."""
    import time

    start = time.monotonic()
    p = subprocess.run(["/usr/bin/python3", "-m", "rotoropt.study", *map(str, args)], cwd=ROOT,
                       env=dict(os.environ, PYTHONPATH=str(BUILD / "python")), capture_output=True, text=True,
                       timeout=timeout)
    p.seconds = time.monotonic() - start
    return p


def cli_json(*args):
    return json.loads(run_cli(*args, "--json", "-").stdout)


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def paper_runs(tmp_path_factory):
    """{case name: run directory} of `rotoropt optimize` on the five paper cases."""
    base = tmp_path_factory.mktemp("paper_runs")
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        runs = {name: pool.submit(run_cli, "optimize", f"cases/{name}.toml", "--out", base / name)
                for name in PAPER_CASES}
        for name, future in runs.items():
            future.result()
    return {name: base / name for name in PAPER_CASES}
