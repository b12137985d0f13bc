#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/, docs/reliability.md) with clang 14 in BUILD_DIR
# (default build-fuzz: the whole project with ASan, UBSan and libFuzzer's coverage,
# -DGAITOPT_FUZZ=ON) and runs each for FUZZ_SECONDS (default 600) from its seed corpus and its
# saved regressions. New inputs the fuzzer keeps go to BUILD_DIR/fuzz/TARGET/corpus, not into
# the source tree; every crash, leak, timeout or out-of-memory input is copied to
# tests/fuzz/regressions/TARGET/, where ctest replays it from then on. Prints each target's
# executions, coverage (cov: edges, ft: features) and corpus size, and exits non-zero when any
# target found something.
# Usage: scripts/fuzz.sh [BUILD_DIR]
# Environment: FUZZ_SECONDS, FUZZ_TARGETS (space-separated, default all), FUZZ_RSS_MB (default
# 2048), FUZZ_TIMEOUT (seconds per input, default 20), FUZZ_CXX (default clang++-14),
# JOBS (build parallelism, default nproc).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=$(realpath -m "${1:-$root/build-fuzz}")
seconds=${FUZZ_SECONDS:-600}
rss_mb=${FUZZ_RSS_MB:-2048}
timeout=${FUZZ_TIMEOUT:-20}
cxx=${FUZZ_CXX:-clang++-14}
jobs=${JOBS:-$(nproc)}
all_targets=$(cd "$root/tests/fuzz" && ls ./*_fuzz.cpp | sed 's|^\./||; s|\.cpp$||')
targets=${FUZZ_TARGETS:-$all_targets}

# Release-like speed with assertions kept (no NDEBUG): Eigen's and the core's checks are part
# of what the fuzzer tests. The tests and benchmarks are not needed to fuzz.
nice -n 10 cmake -S "$root" -B "$build_dir" -DCMAKE_CXX_COMPILER="$cxx" -DGAITOPT_FUZZ=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DGAITOPT_BUILD_TESTS=OFF -DGAITOPT_BUILD_BENCH=OFF >/dev/null
# shellcheck disable=SC2086
nice -n 10 cmake --build "$build_dir" -j "$jobs" --target $targets

# Which dictionary each target's input format takes.
dict_of() {
  case $1 in
    urdf_loader_fuzz) echo urdf ;;
    http_request_fuzz) echo http ;;
    *) echo json ;;
  esac
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

failed=()
summary=()
for t in $targets; do
  work=$build_dir/fuzz/$t
  mkdir -p "$work/corpus" "$work/artifacts"
  seeds=("$root/tests/fuzz/corpus/$t")
  [ -d "$root/tests/fuzz/regressions/$t" ] && seeds+=("$root/tests/fuzz/regressions/$t")
  log=$work/fuzz.log
  echo "== $t: ${seconds} s (log: $log)"
  status=0
  # The first folder is the working corpus libFuzzer adds to; the seeds are only read.
  nice -n 10 "$build_dir/tests/fuzz/$t" "$work/corpus" "${seeds[@]}" \
    -max_total_time="$seconds" -rss_limit_mb="$rss_mb" -timeout="$timeout" \
    -dict="$root/tests/fuzz/dicts/$(dict_of "$t").dict" -artifact_prefix="$work/artifacts/" \
    -print_final_stats=1 >"$log" 2>&1 || status=$?

  found=()
  for a in "$work"/artifacts/{crash,leak,timeout,oom,slow-unit}-*; do
    [ -e "$a" ] || continue
    case $(basename "$a") in slow-unit-*) continue ;; esac  # a note, not a failure
    mkdir -p "$root/tests/fuzz/regressions/$t"
    # A saved regression that still fails is reported under its own name, not saved twice.
    same=""
    for r in "$root/tests/fuzz/regressions/$t"/*; do
      if [ -f "$r" ] && cmp -s "$a" "$r"; then same=$r; fi
    done
    if [ -n "$same" ]; then
      found+=("${same#"$root"/} (still fails)")
    else
      cp "$a" "$root/tests/fuzz/regressions/$t/"
      found+=("tests/fuzz/regressions/$t/$(basename "$a")")
    fi
    rm "$a"
  done
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1 || true)
  corpus=$(grep -o 'corp: [0-9]*/[0-9]*[a-zA-Z]*' "$log" | tail -1 || true)
  summary+=("$t: ${execs:-?} executions, ${cov:-no coverage line}, ${corpus:-?}, exit $status")
  if [ "$status" -ne 0 ] || [ ${#found[@]} -gt 0 ] || grep -q 'ERROR: \(Address\|Leak\|Undefined\)Sanitizer\|runtime error:' "$log"; then
    failed+=("$t")
    echo "   FOUND: ${found[*]:-see the log}"
    grep -m 20 -E 'ERROR:|runtime error:|fuzz property failed|#[0-9]+ 0x' "$log" | head -20 || true
  fi
done

echo
echo "fuzz summary ($(date -u '+%Y-%m-%d %H:%M UTC'), ${seconds} s per target):"
for s in "${summary[@]}"; do echo "  $s"; done
if [ ${#failed[@]} -gt 0 ]; then
  echo "findings in: ${failed[*]} (inputs in tests/fuzz/regressions/, logs in $build_dir/fuzz/)" >&2
  exit 1
fi
