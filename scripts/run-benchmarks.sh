#!/usr/bin/env bash
# Runs every benchmark program under BUILD_DIR/bench and prints its figures (ns per call of the
# dynamics core; seconds and counters of whole solves of the examples for solver_bench), then
# gaitoptd under HTTP load with its solvers busy (scripts/bench-http.sh, wrk on loopback), then
# several gaitoptd sharing one PostgreSQL database of the script's own (scripts/bench-servers.sh).
# Usage: scripts/run-benchmarks.sh BUILD_DIR [extra Google Benchmark flags...]
# A short --benchmark_min_time keeps dynamics_bench under ~2 minutes; solver_bench runs each
# solve exactly once whatever the flags (about 3 minutes in all). Exits non-zero if any program
# fails or none is found.
set -euo pipefail

if [ $# -lt 1 ]; then
  echo "usage: $0 BUILD_DIR [benchmark flags...]" >&2
  exit 2
fi
build_dir=$1
shift
min_time=${GAITOPT_BENCH_MIN_TIME:-0.25}  # seconds per benchmark (Google Benchmark 1.7 syntax)

programs=()
for f in "$build_dir"/bench/*; do
  if [ -f "$f" ] && [ -x "$f" ]; then programs+=("$f"); fi
done
if [ ${#programs[@]} -eq 0 ]; then
  echo "run-benchmarks: no benchmark programs in $build_dir/bench (build first)" >&2
  exit 1
fi

status=0
for p in "${programs[@]}"; do
  echo "== $p"
  if ! "$p" --benchmark_min_time="$min_time" "$@"; then
    echo "run-benchmarks: $p failed" >&2
    status=1
  fi
done
echo "== scripts/bench-http.sh"
if ! "$(dirname "$0")/bench-http.sh" "$build_dir" "${GAITOPT_BENCH_HTTP_SECONDS:-10}"; then
  echo "run-benchmarks: bench-http.sh failed" >&2
  status=1
fi
echo "== scripts/bench-servers.sh"
if ! "$(dirname "$0")/bench-servers.sh" "$build_dir" "${GAITOPT_BENCH_HTTP_SECONDS:-10}"; then
  echo "run-benchmarks: bench-servers.sh failed" >&2
  status=1
fi
exit $status
