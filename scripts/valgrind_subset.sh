#!/usr/bin/env bash
# A fast Valgrind memcheck subset of the tests: ASan/UBSan do not see reads of
# uninitialised memory, which is what made one case's outcome depend on its path length (an
# EigenSolver's eigenvalues read after its QR iteration failed). Builds an -O1 -g tree in
# ${BUILD_DIR:-build-vg} if needed, then runs the stages end to end (modes, response and trim,
# hub loads, Floquet, the non-finite guards) in the tests and the CLI on a shipped case and two
# hostile ones. Any memcheck error fails the script (--error-exitcode=1).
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
# About 2-3 minutes: memcheck runs ~50 times slower than native, so the slow hostile sweeps and the
# high-mu continuation (a minute each under memcheck) run natively in the full suite only.
FILTER='GenericBlade.ModesAreMassOrthonormal:ModeLabels.*:Response.TrimmedShippedCasesBalanceTheVehicle'
FILTER+=':Response.NonConvergenceNamesTheResidual:Floquet.HoverRigidFlapRootsMatchClosedForm'
FILTER+=':Robustness.*-Robustness.HostileTrimAndFlightEndInANamedConvergenceError'
FILTER+=':Robustness.UnreachableToleranceStopsAtStagnation:Robustness.PathLengthDoesNotChangeTheOutcome'
echo "== valgrind: rotoropt_tests --gtest_filter=$FILTER"
ROTOROPT_TIME_SCALE=100 "${VG[@]}" "$BUILD_DIR/tests/rotoropt_tests" --gtest_filter="$FILTER" --gtest_brief=1
echo "== valgrind: rotoropt analyze cases/boxbeam.toml (structure, trim, hub loads, Floquet)"
"${VG[@]}" "$BUILD_DIR/rotoropt" analyze cases/boxbeam.toml >/dev/null
echo "== valgrind: rotoropt sensitivity cases/boxbeam.toml --method direct (Eq. 8-12, dual numbers)"
"${VG[@]}" "$BUILD_DIR/rotoropt" sensitivity cases/boxbeam.toml --method direct \
  --functions objective,Fz4,theta0,omega_1F,autorotation,alpha_1L,omega_stab_1T >/dev/null
echo "== valgrind: rotoropt analyze cases/boxbeam-multipoint.toml --threads 2 (four conditions on oneTBB threads)"
"${VG[@]}" "$BUILD_DIR/rotoropt" analyze cases/boxbeam-multipoint.toml --threads 2 >/dev/null
# Hostile input through the CLI: exit 3 (or 2 once input ranges refuse it), never 1 (1 is also
# memcheck's error code).
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed 's/^km2 = .*/km2 = 1e300/' cases/generic.toml >"$tmp/km2.toml"
sed 's/^theta1c_deg = .*/theta1c_deg = 1e6/' cases/generic.toml >"$tmp/theta1c.toml"
for f in "$tmp/km2.toml" "$tmp/theta1c.toml"; do
  echo "== valgrind: rotoropt analyze $(basename "$f")"
  set +e
  "${VG[@]}" "$BUILD_DIR/rotoropt" analyze "$f" >/dev/null 2>"$tmp/err"
  rc=$?
  set -e
  if [ "$rc" -ne 3 ] && [ "$rc" -ne 2 ]; then
    cat "$tmp/err"
    echo "expected exit 2 or 3, got $rc"
    exit 1
  fi
done
echo "valgrind subset: clean"
