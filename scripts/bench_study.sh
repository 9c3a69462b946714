#!/usr/bin/env bash
# The scaling of a study with its workers (docs/studies.md, "Scaling"; docs/performance.md): a
# 64-analysis sweep of the box beam (8 free-stream speeds by 8 thrust levels, re-meshed to ELEMENTS
# elements, default 20) on a Dask scheduler with 1, then 2 worker processes started here on 127.0.0.1
# (as a cluster is: up before the study). Each study is timed whole (the driver's wall time: its start,
# the checks, the tasks, the files) and by its tasks (first submission to last commit, the driver's
# "ran ... in S s" line); the two results.csv must be equal. One run each, side by side.
#   scripts/bench_study.sh [BUILD] [ELEMENTS]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$(cd "${1:-$ROOT/build}" && pwd)
ELEMENTS=${2:-20}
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

run_with() {  # run_with N: a scheduler and N workers, the study timed, everything stopped
  local n=$1
  local sched="$WORK/scheduler-$n.json"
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
      >>"$WORK/workers-$n.log" 2>&1 &
    PIDS+=($!)
    workers+=($!)
  done
  $PY -c "import distributed,sys; c=distributed.Client(sys.argv[1]); c.wait_for_workers(int(sys.argv[2]), timeout=120); c.close()" \
    "$address" "$n"
  local t0 t1
  t0=$(date +%s.%N)
  $PY -m rotoropt.study "$WORK/study.toml" --out "$WORK/out-$n" --scheduler "$address" 2>"$WORK/study-$n.log"
  t1=$(date +%s.%N)
  WALL[$n]=$(echo "$t1 - $t0" | bc -l)
  TASKS[$n]=$(sed -n 's/^study: ran .* in \([0-9.]*\) s on .*/\1/p' "$WORK/study-$n.log")
  kill "${workers[@]}" "$s" 2>/dev/null || true
  wait "${workers[@]}" "$s" 2>/dev/null || true
}
declare -A WALL TASKS
run_with 1
run_with 2
cmp -s "$WORK/out-1/results.csv" "$WORK/out-2/results.csv" || { echo "results.csv differ between 1 and 2 workers" >&2; exit 1; }
rows=$(($(wc -l <"$WORK/out-1/results.csv") - 1))
printf 'study of %d analyses (box beam, %s elements), results.csv equal\n' "$rows" "$ELEMENTS"
printf '%-10s %10s %10s\n' workers "whole s" "tasks s"
printf '%-10s %10.2f %10.2f\n' 1 "${WALL[1]}" "${TASKS[1]}" 2 "${WALL[2]}" "${TASKS[2]}"
printf 'ratio 2/1: whole %.3f, tasks %.3f (target <= 0.55)\n' \
  "$(echo "${WALL[2]} / ${WALL[1]}" | bc -l)" "$(echo "${TASKS[2]} / ${TASKS[1]}" | bc -l)"
