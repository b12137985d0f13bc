#!/usr/bin/env bash
# gaitoptd under HTTP load while every solver thread is busy: starts gaitoptd (loopback, a free
# port, a temporary database, 2 solver threads), submits 2 jobs of the biped12 physical example
# (about a minute each) so that both solvers run through the GET measurements, then measures
# with wrk (a second process):
#   1. GET /v1/jobs/{id} at a fixed rate of 1000 requests/s (10 connections, each pacing its
#      requests with wrk's delay() hook): the latency p50 / p99 against the
#      5 ms p99 goal (docs/performance.md);
#   2. GET /v1/jobs/{id}, GET /healthz and POST /v1/jobs (validation and a durable insert; the
#      queue is sized so none is refused) as fast as they go: the throughput.
# Prints wrk's figures. Usage: scripts/bench-http.sh BUILD_DIR [seconds per run, default 10]
set -euo pipefail
build_dir=$1
seconds=${2:-10}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$work"' EXIT

"$build_dir/server/gaitoptd" --port 0 --db "$work/bench.db" --workers 2 --queue-size 100000 \
  --shutdown cancel >"$work/out" 2>"$work/err" &
pid=$!
for _ in $(seq 1 300); do
  grep -q '^gaitoptd listening on ' "$work/out" 2>/dev/null && break
  sleep 0.1
done
url=$(sed -n 's/^gaitoptd listening on //p' "$work/out")
[ -n "$url" ] || { echo "bench-http: gaitoptd did not start" >&2; cat "$work/err" >&2; exit 1; }

submit() {
  curl -sf -H 'Content-Type: application/json' \
    --data-binary @"$root/examples/biped12_running_physical.json" \
    "$url/v1/jobs" | sed -n 's/.*"id": "\(j[0-9a-f]*\)".*/\1/p'
}
busy() { curl -sf "$url/metrics" | sed -n 's/^gaitopt_jobs_running //p'; }
id=$(submit)
submit >/dev/null
sleep 1
echo "== gaitoptd at $url: $(busy) of 2 solver threads busy; wrk -t2 -c16 -d${seconds}s"

cat >"$work/rate.lua" <<'LUA'
-- 10 connections, each waiting 9 ms between its requests (plus its ~1 ms answer): about
-- 1000 requests/s in all.
function delay() return 9 end
LUA
echo "== GET /v1/jobs/$id at a fixed 1000 requests/s (wrk -t2 -c10, 9 ms between requests per connection)"
wrk -t2 -c10 -d"${seconds}s" --latency -s "$work/rate.lua" "$url/v1/jobs/$id"
echo "== $(busy) of 2 solver threads busy after it"
echo "== GET /v1/jobs/$id as fast as it goes"
wrk -t2 -c16 -d"${seconds}s" --latency "$url/v1/jobs/$id"
echo "== $(busy) of 2 solver threads busy after it"
echo "== GET /healthz"
wrk -t2 -c16 -d"${seconds}s" --latency "$url/healthz"
cat >"$work/post.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = [[$(cat "$root/examples/five_link_running.json")]]
LUA
echo "== POST /v1/jobs (validate, insert with synchronous=FULL, enqueue)"
wrk -t2 -c16 -d"${seconds}s" --latency -s "$work/post.lua" "$url/v1/jobs"
echo "== after the load: $(curl -sf "$url/metrics" | grep -E '^gaitopt_(jobs_running|queue_depth) ' | tr '\n' ' ')"
