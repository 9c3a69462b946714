#!/usr/bin/env bash
# A fast Valgrind memcheck subset of the tests (issue 8): ASan/UBSan do not see reads of
# uninitialised memory, which is what made one case's outcome depend on its path length (an
# EigenSolver's eigenvalues read after its QR iteration failed). Builds an -O1 -g tree in
# ${BUILD_DIR:-build-vg} if needed, then runs the stages end to end (modes, response and trim,
# hub loads, Floquet, the hostile-value guards, the high-mu continuation) and the CLI on a shipped
# case and on the path-length repro. Any memcheck error fails the script (--error-exitcode=1).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-vg}
if [ ! -x "$BUILD_DIR/tests/rotoropt_tests" ] || [ ! -x "$BUILD_DIR/rotoropt" ]; then
  BUILD_DIR=$BUILD_DIR BUILD_TYPE=RelWithDebInfo bash scripts/build.sh -DROTOROPT_BENCHMARKS=OFF \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" >/dev/null
else
  cmake --build "$BUILD_DIR" -j"$(nproc)" >/dev/null
fi
VG=(valgrind --tool=memcheck --error-exitcode=1 --track-origins=yes --num-callers=30 -q)
FILTER='GenericBlade.ModesAreMassOrthonormal:ModeLabels.*:Response.TrimmedShippedCasesBalanceTheVehicle'
FILTER+=':Response.NonConvergenceNamesTheResidual:Floquet.HoverRigidFlapRootsMatchClosedForm'
FILTER+=':Floquet.BoxBeamBaselineRootsOfThePapersOrder:Robustness.*:StructureSensitivity.GenericBlade*'
echo "== valgrind: rotoropt_tests --gtest_filter=$FILTER"
"${VG[@]}" "$BUILD_DIR/tests/rotoropt_tests" --gtest_filter="$FILTER" --gtest_brief=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "== valgrind: rotoropt analyze cases/boxbeam.toml"
"${VG[@]}" "$BUILD_DIR/rotoropt" analyze cases/boxbeam.toml >/dev/null
# The path-dependent repro of issue 8: exit 3 (no trim beyond the fold), never 1, whatever the path.
sed 's/^advance_ratio = .*/advance_ratio = 0.999/' cases/generic.toml >"$tmp/mu.toml"
echo "== valgrind: rotoropt analyze (generic, advance_ratio = 0.999)"
set +e
"${VG[@]}" "$BUILD_DIR/rotoropt" analyze "$tmp/mu.toml" >/dev/null 2>"$tmp/err"
rc=$?
set -e
if [ "$rc" -ne 3 ]; then
  cat "$tmp/err"
  echo "expected exit 3, got $rc"
  exit 1
fi
echo "valgrind subset: clean"
