"""`cmake --install` into a temporary prefix P, used as it stands: the installed program (and the IPOPT
module it opens from P/lib/rotoropt), the installed Python package with PYTHONPATH=
P/lib/python3/dist-packages, and a downstream CMake project built against P with find_package(rotoropt)
(README.md, "Install"). Each against the build tree's program on the same case."""
import json
import math
import os
import pathlib
import shutil
import subprocess
import textwrap

import pytest

from conftest import BUILD, ROOT, cli_json

CASE = "cases/boxbeam.toml"
PYTHON = "/usr/bin/python3"
CMAKE = shutil.which("cmake") or "cmake"


def cache_value(key):
    """The value of `key` in the build's CMakeCache.txt, or None."""
    for line in (BUILD / "CMakeCache.txt").read_text().splitlines():
        if line.startswith(key + ":"):
            return line.split("=", 1)[1]
    return None


def run(args, **kw):
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=300, **kw)
    assert p.returncode == 0, f"{' '.join(map(str, args))}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p


@pytest.fixture(scope="module")
def prefix(tmp_path_factory):
    p = tmp_path_factory.mktemp("prefix")
    run([CMAKE, "--install", BUILD, "--prefix", p])
    return p


@pytest.fixture(scope="module")
def build_objective():
    return cli_json("analyze", CASE, "--no-stability")["objective"]


def without_build_tree(env=None):
    """The environment with nothing pointing into the build tree or at other libraries."""
    e = {k: v for k, v in os.environ.items()
         if k not in ("PYTHONPATH", "LD_LIBRARY_PATH", "ROTOROPT_IPOPT_PLUGIN", "ROTOROPT_BUILD")}
    return dict(e, **(env or {}))


def test_the_installed_layout(prefix):
    for f in ("bin/rotoropt", "lib/rotoropt/librotoropt_ipopt.so", "lib/librotoropt.a",
              "include/rotoropt/commands/commands.hpp", "include/rotoropt/input/case_input.hpp",
              "lib/cmake/rotoropt/rotoroptConfig.cmake", "lib/cmake/rotoropt/rotoroptConfigVersion.cmake",
              "lib/cmake/rotoropt/rotoroptTargets.cmake", "lib/python3/dist-packages/rotoropt/__init__.py",
              "lib/python3/dist-packages/rotoropt/study/__init__.py"):
        assert (prefix / f).is_file(), f
    assert list((prefix / "lib/python3/dist-packages/rotoropt").glob("_core.*.so"))


def one_ipopt_iteration(tmp_path):
    """The generic blade's optimization with IPOPT, stopped after one iteration: exit status 4 (the
    iteration limit) once the IPOPT module is opened, 2 (InputError) if it cannot be found."""
    case = tmp_path / "ipopt.toml"
    case.write_text((ROOT / "cases/generic-opt.toml").read_text().replace(
        'optimizer = "slsqp"', 'optimizer = "ipopt"').replace("max_iterations = 40", "max_iterations = 1"))
    return case


def test_the_installed_program_gives_the_build_programs_objective_and_opens_its_ipopt_module(
        prefix, tmp_path, build_objective):
    program = prefix / "bin/rotoropt"
    p = run([program, "analyze", CASE, "--no-stability", "--json", "-"], cwd=ROOT, env=without_build_tree())
    assert json.loads(p.stdout)["objective"] == build_objective
    p = subprocess.run([program, "optimize", one_ipopt_iteration(tmp_path), "--out", tmp_path / "run"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300, env=without_build_tree())
    assert p.returncode == 4, p.stderr
    assert (tmp_path / "run/history.json").is_file()


def package_run(site, tmp_path):
    """{file, core, objective, ipopt_exit_status} of the package `rotoropt` imported from `site` in a
    fresh /usr/bin/python3: where it was found, J of CASE, and one_ipopt_iteration's exit status."""
    script = textwrap.dedent(f"""
        import json, rotoropt, rotoropt.study, rotoropt._core
        case = rotoropt.Case.load({CASE!r})
        ipopt = rotoropt.optimize(rotoropt.Case.load({str(one_ipopt_iteration(tmp_path))!r}),
                                  out={str(tmp_path / "run")!r})
        print(json.dumps({{"file": rotoropt.__file__, "core": rotoropt._core.__file__,
                          "objective": case.analyze(stability=False)["objective"],
                          "ipopt_exit_status": ipopt["exit_status"]}}))
        """)
    p = run([PYTHON, "-c", script], cwd=ROOT, env=without_build_tree({"PYTHONPATH": str(site)}))
    return json.loads(p.stdout.splitlines()[-1])


def test_the_installed_package_imports_from_the_prefix_analyses_and_opens_the_ipopt_module(
        prefix, tmp_path, build_objective):
    out = package_run(prefix / "lib/python3/dist-packages", tmp_path)
    for f in ("file", "core"):
        assert pathlib.Path(out[f]).resolve().is_relative_to(prefix.resolve()), out[f]
    assert out["objective"] == build_objective
    assert out["ipopt_exit_status"] == 4


def test_the_build_trees_package_opens_the_ipopt_module(tmp_path, build_objective):
    out = package_run(BUILD / "python", tmp_path)
    assert pathlib.Path(out["core"]).resolve().parent == (BUILD / "python/rotoropt").resolve()
    assert out["objective"] == build_objective
    assert out["ipopt_exit_status"] == 4


DOWNSTREAM_CMAKE = """\
cmake_minimum_required(VERSION 3.25)
project(downstream LANGUAGES CXX)
find_package(rotoropt 0.1 REQUIRED)
add_executable(app main.cpp)
target_link_libraries(app PRIVATE rotoropt::rotoropt)
"""

DOWNSTREAM_MAIN = """\
// A program of its own on the installed library: read a case, analyse it, print the objective J.
#include <cstdio>

#include "rotoropt/commands/commands.hpp"
#include "rotoropt/input/case_input.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const rotoropt::input::CaseInput c = rotoropt::input::read_case(argv[1]);
  const rotoropt::commands::Report r = rotoropt::commands::analyze(c, /*with_stability=*/false);
  std::printf("%.17g\\n", r.json["objective"].get<double>());
}
"""


def test_a_downstream_cmake_project_builds_against_the_prefix_and_analyses(prefix, tmp_path, build_objective):
    src = tmp_path / "downstream"
    src.mkdir()
    (src / "CMakeLists.txt").write_text(DOWNSTREAM_CMAKE)
    (src / "main.cpp").write_text(DOWNSTREAM_MAIN)
    configure = [CMAKE, "-S", src, "-B", src / "build", f"-DCMAKE_PREFIX_PATH={prefix}",
                 "-DCMAKE_BUILD_TYPE=Release"]
    compiler = cache_value("CMAKE_CXX_COMPILER")
    if compiler:
        configure.append(f"-DCMAKE_CXX_COMPILER={compiler}")
    run(configure)
    run([CMAKE, "--build", src / "build"])
    p = run([src / "build/app", CASE], cwd=ROOT, env=without_build_tree())
    assert math.isclose(float(p.stdout), build_objective, rel_tol=1e-12, abs_tol=0.0), (p.stdout, build_objective)
