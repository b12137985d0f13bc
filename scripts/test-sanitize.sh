#!/usr/bin/env bash
# The test suite under the sanitizers (docs/reliability.md):
#   asan  build-asan: everything with -fsanitize=address,undefined (g++), then the whole ctest
#         suite but the long solves below; the Python-driven tests start the sanitized programs.
#   tsan  build-tsan: the programs and tests that run threads, with -fsanitize=thread, then
#         those tests.
# Usage: scripts/test-sanitize.sh [asan|tsan|all] (default all). Environment: JOBS (default
# nproc), ASAN_BUILD_DIR, TSAN_BUILD_DIR. Exits non-zero when a build fails, a test fails or a
# sanitizer reports (every report aborts the program, so its test fails).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
which=${1:-all}
jobs=${JOBS:-$(nproc)}
asan_dir=${ASAN_BUILD_DIR:-$root/build-asan}
tsan_dir=${TSAN_BUILD_DIR:-$root/build-tsan}
supp=$root/tests/sanitizers

# Left out of the ASan run: the solves of whole examples to convergence, each seconds to
# minutes at full speed and ten to fifty times that under ASan on 2 shared cores (the
# five-link example hit its 600 s limit there). The code they run (the minimiser, the
# restoration, the adjoint, the sampler, the job path in gaitoptd) is the code the shorter
# solves run under ASan: gait_solver_test (warm starts, time limits, cancellation), the
# adjoint's gradient tests, and the storage-fault and DDS tests' short jobs through gaitoptd.
#   Minimizers/FiveLinkRunning.*  the faithful example, L-BFGS and CG (13-30 s unsanitized)
#   FreeBase.ThePlanarRunner...   the same on the free base (35 s)
#   five_link_grid_subset         three solves of the grid (40 s)
#   MeshIndependence.*            M = 25, 50, 100 of the faithful problem (225 s)
#   physical_example_five_link    the five-link physical example (194 s)
#   Biped12Running.*              the 3D biped's example (118 s)
#   gaitoptd_service              both models' examples through gaitoptd (120 s)
#   gaitoptd_random_kill          50 real jobs under 10 kills (97-137 s)
#   web_page_browser              the five-link example submitted through the form (40 s);
#                                 the routes the page calls are tested under ASan in-process
# allocation_test is not built under ASan: it counts allocations by replacing malloc, which
# ASan owns; the normal build runs it.
asan_exclude='^(Minimizers/FiveLinkRunning\.|FreeBase\.ThePlanarRunnerOnTheFreeBaseRunsInItsPlane$|five_link_grid_subset$|MeshIndependence\.|physical_example_five_link$|Biped12Running\.|gaitoptd_service$|gaitoptd_random_kill$|web_page_browser$)'

# The tests whose programs run threads: the server's (the stores, HTTP API in-process, the
# connection guard), the shared-model thread test, the solver's cancellation from another
# thread, DDS end to end (gaitoptd's publisher thread, gaitopt-listen, gaitopt-play) and
# several gaitoptd on one database (solver, lease and HTTP threads across servers), and the
# two phases of a solve on two threads (the adjoint's tests with a second thread, a job's).
tsan_tests='^(AdjointGradient\.(ThePartsIntegratedApartAreTheBolzaProblemsArcs|TwoThreadsGiveTheNumbersOfOneBitForBit|CancelFlagStopsTheIntegration)$|JobRun\.|HttpApiTest\.|SqliteJobStoreTest\.|Stores/JobStoreContract\.|Stores/PostgresJobStoreTest\.|JobDocumentCacheTest\.|HttpConnections[A-Za-z]*\.|Models/ThreadSafety\.|GaitSolver\.CancellationAndTimeLimitWithinOneSecond$|gaitopt_dds$|gaitoptd_several_servers$)'
tsan_targets='adjoint_gradient_test job_run_test http_api_test http_connections_test sqlite_job_store_test job_store_test job_document_cache_test thread_safety_test gait_solver_test gaitoptd gaitopt gaitopt-listen gaitopt-play ros2_listener publish_large_trajectory'

stamp() { date -u '+%H:%M:%S'; }
# ":suppressions=FILE" when tests/sanitizers/FILE exists (reports inside uninstrumented system
# libraries only, each entry with its reason).
suppressions() { [ -f "$supp/$1" ] && echo ":suppressions=$supp/$1" || true; }

run_asan() {
  echo "== ASan + UBSan ($asan_dir), $(stamp)"
  local t0=$SECONDS
  nice -n 10 cmake -S "$root" -B "$asan_dir" -DCMAKE_BUILD_TYPE=Release -DGAITOPT_BUILD_BENCH=OFF \
    "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -fno-omit-frame-pointer -g1" >/dev/null
  # gtest_discover_tests runs each test program at build time: under the same options.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    nice -n 10 cmake --build "$asan_dir" -j "$jobs"
  local t1=$SECONDS
  local lsan="print_suppressions=0$(suppressions lsan.supp)"
  local ubsan="halt_on_error=1:print_stacktrace=1$(suppressions ubsan.supp)"
  # DDS end to end and the PostgreSQL store's test (whose gaitoptd are stopped by SIGTERM, so
  # their DDS participant is deleted) apart, with new_delete_type_mismatch off: Fast DDS 2.9
  # deletes each statistics writer (StatisticsWriterImpl, 88 bytes) through its RTPSWriter
  # base (56 bytes), every frame inside libfastrtps, when a participant's entities are deleted;
  # ASan has no suppression for this kind of report. Every other test keeps the check.
  local fastdds_apart='^(gaitopt_dds|gaitoptd_postgres_store)$'
  (cd "$asan_dir" &&
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 LSAN_OPTIONS="$lsan" UBSAN_OPTIONS="$ubsan" \
    nice -n 10 ctest --output-on-failure -j "$jobs" -E "$asan_exclude|$fastdds_apart" &&
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:new_delete_type_mismatch=0 \
    LSAN_OPTIONS="$lsan" UBSAN_OPTIONS="$ubsan" \
    nice -n 10 ctest --output-on-failure -R "$fastdds_apart")
  echo "ASan: build $((t1 - t0)) s, ctest $((SECONDS - t1)) s"
}

run_tsan() {
  echo "== TSan ($tsan_dir), $(stamp)"
  local t0=$SECONDS
  nice -n 10 cmake -S "$root" -B "$tsan_dir" -DCMAKE_BUILD_TYPE=Release -DGAITOPT_BUILD_BENCH=OFF \
    "-DCMAKE_CXX_FLAGS=-fsanitize=thread -g1" >/dev/null
  # shellcheck disable=SC2086
  TSAN_OPTIONS=halt_on_error=1 nice -n 10 cmake --build "$tsan_dir" -j "$jobs" --target $tsan_targets
  local t1=$SECONDS
  (cd "$tsan_dir" &&
    TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1$(suppressions tsan.supp)" \
    nice -n 10 ctest --output-on-failure -j "$jobs" -R "$tsan_tests")
  echo "TSan: build $((t1 - t0)) s, ctest $((SECONDS - t1)) s"
}

case $which in
  asan) run_asan ;;
  tsan) run_tsan ;;
  all) run_asan && run_tsan ;;
  *)
    echo "usage: $0 [asan|tsan|all]" >&2
    exit 2
    ;;
esac
