#!/usr/bin/env bash
# Side-by-side benchmark of two builds on this machine, in one run (docs/performance.md): the old
# commit's bench binary and the new one, alternated ROUNDS times so that the machine's load falls on
# both alike; prints the median and the minimum CPU time of each benchmark for each binary, and their
# ratios.
#   scripts/bench_side_by_side.sh OLD_BUILD NEW_BUILD FILTER [ROUNDS]
# e.g. a build of the old commit beside this one:
#   git worktree add /tmp/old 0003f76 && BUILD_DIR=/tmp/old/build bash /tmp/old/scripts/build.sh
#   scripts/bench_side_by_side.sh /tmp/old/build build 'BM_TrimmedAnalysis|BM_AnalysisWithStability|BM_Gradient'
set -euo pipefail
old=$1/bench/rotoropt_bench new=$2/bench/rotoropt_bench filter=$3 rounds=${4:-5}
here=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  for which in old new; do
    bin=$old
    [ "$which" = new ] && bin=$new
    # The benchmarks read cases/ relative to the repository root.
    (cd "$here" && "$bin" --benchmark_filter="$filter" --benchmark_format=json \
      --benchmark_min_time=0.2 >"$tmp/$which.$r.json" 2>/dev/null)
  done
done
/usr/bin/python3 - "$tmp" "$rounds" <<'EOF'
import json, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
times = {"old": {}, "new": {}}
for which in times:
    for r in range(1, rounds + 1):
        for b in json.load(open(f"{tmp}/{which}.{r}.json"))["benchmarks"]:
            scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
            times[which].setdefault(b["name"], []).append(b["cpu_time"] * scale)
# The median and the minimum of the rounds: on a shared machine the load only adds time, so the
# minimum is the steadier estimate of a benchmark's own cost.
print(f"| benchmark | old median (ms) | new median (ms) | new/old | old min | new min | new/old |")
print(f"|---|---|---|---|---|---|---|")
for name in times["old"]:
    o = statistics.median(times["old"][name])
    n = statistics.median(times["new"].get(name, [float("nan")]))
    o1 = min(times["old"][name])
    n1 = min(times["new"].get(name, [float("nan")]))
    print(f"| `{name}` | {o:.3f} | {n:.3f} | {n / o:.3f} | {o1:.3f} | {n1:.3f} | {n1 / o1:.3f} |")
EOF
