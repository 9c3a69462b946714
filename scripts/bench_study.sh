#!/usr/bin/env bash
# The scaling of a study with its workers (docs/studies.md, "Scaling"; docs/performance.md): a
# 64-analysis sweep of the box beam (8 free-stream speeds by 8 thrust levels, re-meshed to ELEMENTS
# elements, default 50: the blade of the studies that outgrow one machine) on a Dask scheduler with
# 1, then 2 worker processes started here on 127.0.0.1 (as a cluster is: up before the study), ROUNDS
# times alternated (default 1). Each study is timed whole (the driver's wall time: its start, the
# checks, the tasks, the files) and by its tasks (first submission to last commit, the driver's
# "ran ... in S s" line); every results.csv must be equal. Beside each, the same grid by
# `rotoropt sweep --threads 1` and `--threads 2` (oneTBB threads in one process, no Dask): what the
# machine's two cores give this work at best.
#   scripts/bench_study.sh [BUILD] [ELEMENTS] [ROUNDS]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$(cd "${1:-$ROOT/build}" && pwd)
ELEMENTS=${2:-50}
ROUNDS=${3:-1}
PY=/usr/bin/python3
export PYTHONPATH="$BUILD/python"
WORK=$(mktemp -d)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
cat >"$WORK/study.toml" <<TOML
case = "$ROOT/cases/boxbeam.toml"
kind = "sweep"
elements = $ELEMENTS
[parameters]
"flight.flight_speed" = "0.05:0.26:0.03"
"trim.CW_over_sigma" = "0.055:0.09:0.005"
TOML

run_with() {  # run_with N R: a scheduler and N workers, the study timed (round R), everything stopped
  local n=$1 r=$2
  local sched="$WORK/scheduler-$n-$r.json"
  $PY -m distributed.cli.dask_scheduler --host 127.0.0.1 --port 0 --no-dashboard --scheduler-file "$sched" \
    >"$WORK/scheduler-$n.log" 2>&1 &
  PIDS+=($!)
  local s=$!
  for _ in $(seq 150); do [[ -s $sched ]] && break; sleep 0.2; done
  sleep 0.3
  local address
  address=$($PY -c "import json,sys; print(json.load(open(sys.argv[1]))['address'])" "$sched")
  local workers=()
  for _ in $(seq "$n"); do
    $PY -m distributed.cli.dask_worker "$address" --nworkers 1 --nthreads 1 --host 127.0.0.1 --no-dashboard \
      --preload rotoropt.study.worker \
      >>"$WORK/workers-$n.log" 2>&1 &
    PIDS+=($!)
    workers+=($!)
  done
  $PY -c "import distributed,sys; c=distributed.Client(sys.argv[1]); c.wait_for_workers(int(sys.argv[2]), timeout=120); c.close()" \
    "$address" "$n"
  local t0 t1
  t0=$(date +%s.%N)
  $PY -m rotoropt.study "$WORK/study.toml" --out "$WORK/out-$n-$r" --scheduler "$address" 2>"$WORK/study-$n-$r.log"
  t1=$(date +%s.%N)
  cmp -s "$WORK/out-$n-$r/results.csv" "$WORK/out-1-1/results.csv" ||
    { echo "results.csv of $n workers (round $r) differs from the first" >&2; exit 1; }
  WALL[$n-$r]=$(echo "$t1 - $t0" | bc -l)
  TASKS[$n-$r]=$(sed -n 's/^study: ran .* in \([0-9.]*\) s on .*/\1/p' "$WORK/study-$n-$r.log")
  kill "${workers[@]}" "$s" 2>/dev/null || true
  wait "${workers[@]}" "$s" 2>/dev/null || true
}
native() {  # native N R: the same grid by rotoropt sweep --threads N (oneTBB, no Dask), timed whole
  local t0 t1
  t0=$(date +%s.%N)
  "$BUILD/rotoropt" sweep "$ROOT/cases/boxbeam.toml" --elements "$ELEMENTS" --threads "$1" \
    --parameter flight.flight_speed=0.05:0.26:0.03 --parameter trim.CW_over_sigma=0.055:0.09:0.005 \
    --out "$WORK/native-$1-$2" >/dev/null 2>&1
  t1=$(date +%s.%N)
  NATIVE[$1-$2]=$(echo "$t1 - $t0" | bc -l)
}
declare -A WALL TASKS NATIVE
for r in $(seq "$ROUNDS"); do
  run_with 1 "$r"
  run_with 2 "$r"
  native 1 "$r"
  native 2 "$r"
done
rows=$(($(wc -l <"$WORK/out-1-1/results.csv") - 1))
printf 'study of %d analyses (box beam, %s elements), every results.csv equal\n' "$rows" "$ELEMENTS"
printf '%-6s %-8s %10s %10s\n' round workers "whole s" "tasks s"
for r in $(seq "$ROUNDS"); do
  for n in 1 2; do printf '%-6s %-8s %10.2f %10.2f\n' "$r" "$n" "${WALL[$n-$r]}" "${TASKS[$n-$r]}"; done
  printf '%-6s ratio 2/1: whole %.3f, tasks %.3f (target <= 0.55); rotoropt sweep --threads 1, 2: %.2f, %.2f s, ratio %.3f\n' \
    "$r" "$(echo "${WALL[2-$r]} / ${WALL[1-$r]}" | bc -l)" "$(echo "${TASKS[2-$r]} / ${TASKS[1-$r]}" | bc -l)" \
    "${NATIVE[1-$r]}" "${NATIVE[2-$r]}" "$(echo "${NATIVE[2-$r]} / ${NATIVE[1-$r]}" | bc -l)"
done
