#!/usr/bin/env bash
# Several gaitoptd sharing one PostgreSQL database as their job queue. Starts a PostgreSQL 15
# of its own (initdb into a temporary folder, a Unix socket in it and no TCP port, as `nobody`
# when run as root; stopped and removed at exit, failures included), then measures:
#   1. three gaitoptd (1 solver thread each) while two five-link jobs solve: GET /v1/jobs/{id}
#      at 1000 requests/s in all, a third on each server (one wrk per server, each connection
#      pacing its requests with wrk's delay() hook as in bench-http.sh): each server's p50 / p99
#      and the worst p99;
#   2. jobs per minute of 12 short solves submitted round robin, on one server with 2 solver
#      threads, then on two servers with 1 each: the same 2 solver threads, one per core, so the
#      difference is what sharing the queue costs, not more solving. Every job must succeed on
#      its first attempt and be counted by exactly one server, or the script fails.
# Each part gets a fresh database and fresh servers. All traffic stays on loopback and the
# Unix socket. With 10 s runs: under a minute on a quiet 2-core machine, 1.5 min on a busy one.
# Usage: scripts/bench-servers.sh BUILD_DIR [seconds per wrk run, default 10]
set -eEuo pipefail
if [ $# -lt 1 ]; then
  echo "usage: $0 BUILD_DIR [seconds per wrk run]" >&2
  exit 2
fi
build_dir=$(cd "$1" && pwd)
seconds=${2:-10}
root=$(cd "$(dirname "$0")/.." && pwd)
gaitoptd=$build_dir/server/gaitoptd
n_jobs=12
[ -x "$gaitoptd" ] || { echo "bench-servers: no $gaitoptd (build first)" >&2; exit 1; }

bindir=$(pg_config --bindir 2>/dev/null || true)
[ -x "$bindir/initdb" ] || bindir=/usr/lib/postgresql/15/bin  # Debian's postgresql-15
[ -x "$bindir/initdb" ] || { echo "bench-servers: PostgreSQL's initdb not found" >&2; exit 1; }

work=$(mktemp -d /tmp/gaitopt-bench-servers-XXXXXX)  # short: the socket path has a length limit
pg=$work/pg
pids=()  # every gaitoptd and wrk still running, for the cleanup
as_pg=()
if [ "$(id -u)" -eq 0 ]; then  # PostgreSQL refuses to run as root
  chown nobody: "$work"
  as_pg=(runuser -u nobody --)
fi

cleanup() {
  local status=$?
  trap - EXIT INT TERM
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  if [ -f "$pg/data/postmaster.pid" ]; then
    "${as_pg[@]}" "$bindir/pg_ctl" -D "$pg/data" -m fast -w stop >/dev/null 2>&1 || true
  fi
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
trap 'echo "bench-servers: line $LINENO failed: $BASH_COMMAND" >&2' ERR

fail() {
  echo "bench-servers: $*" >&2
  exit 1
}
# curl that never goes through a proxy: everything here is on loopback.
get() { curl -sf --noproxy '*' "$@"; }

echo "== $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, load: $(uptime)"

"${as_pg[@]}" mkdir "$pg"
"${as_pg[@]}" "$bindir/initdb" -D "$pg/data" -U postgres --auth=trust -E UTF8 --no-locale -N \
  >"$work/initdb.log" 2>&1 || { cat "$work/initdb.log" >&2; fail "initdb failed"; }
"${as_pg[@]}" "$bindir/pg_ctl" -D "$pg/data" -l "$pg/log" -w \
  -o "-k $pg -c listen_addresses='' -p 5432" start >/dev/null ||
  { cat "$pg/log" >&2; fail "PostgreSQL did not start"; }
conninfo() { echo "host=$pg port=5432 user=postgres dbname=$1"; }
pg_version=$("$bindir/postgres" --version | sed 's/^[^0-9]*\([0-9.]*\).*/\1/')
echo "== PostgreSQL $pg_version on the Unix socket in $pg"

# start_server NAME DB WORKERS: a gaitoptd on database DB; its URL goes to urls, pid to pids.
urls=()
start_server() {
  local name=$1 db=$2 workers=$3 url=""
  "$gaitoptd" --port 0 --db "$(conninfo "$db")" --workers "$workers" --queue-size 1000 \
    --shutdown cancel >"$work/$name.out" 2>"$work/$name.err" &
  local pid=$!
  pids+=("$pid")
  for _ in $(seq 1 300); do
    grep -q '^gaitoptd listening on ' "$work/$name.out" 2>/dev/null && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  url=$(sed -n 's/^gaitoptd listening on //p' "$work/$name.out")
  [ -n "$url" ] || { cat "$work/$name.err" >&2; fail "gaitoptd $name did not start"; }
  urls+=("$url")
}

# Stops every gaitoptd of a part; --shutdown cancel makes that quick whatever still runs.
stop_servers() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
  urls=()
}

new_database() {
  psql -q -v ON_ERROR_STOP=1 "$(conninfo postgres)" -c "CREATE DATABASE $1" ||
    fail "CREATE DATABASE $1 failed"
}

# submit URL FILE: prints the new job's id.
submit() {
  local id
  id=$(get -H 'Content-Type: application/json' --data-binary @"$2" "$1/v1/jobs" |
    sed -n 's/.*"id": *"\(j[0-9a-f]*\)".*/\1/p')
  [ -n "$id" ] || fail "submitting $2 to $1 failed"
  echo "$id"
}

metric() {  # metric URL NAME: the value of one unlabelled metric
  get "$1/metrics" | sed -n "s/^$2 //p"
}

count_jobs() {  # count_jobs URL STATUS: jobs of that status in the database (at most 100)
  get "$1/v1/jobs?status=$2&limit=100" | { grep -o '"id": *"j' || true; } | wc -l
}

running_total() {
  local total=0 u
  for u in "${urls[@]}"; do total=$((total + $(metric "$u" gaitopt_jobs_running))); done
  echo "$total"
}

# wrk's latency percentile Q (50%, 99%) from its output file, in ms.
percentile_ms() {
  awk -v q="$2" '$1 == q {
    v = $2
    if (v ~ /us$/) { sub(/us$/, "", v); v /= 1000 }
    else if (v ~ /ms$/) { sub(/ms$/, "", v) }
    else if (v ~ /s$/) { sub(/s$/, "", v); v *= 1000 }
    printf "%.2f", v }' "$1"
}

# ---- 1. three servers, status reads at 1000 requests/s in all while two solves run ----------
new_database gaitopt_http
for s in 1 2 3; do start_server "http$s" gaitopt_http 1; done
# A five-link solve takes about 5-10 s here, shorter than the run: whenever fewer than two jobs
# are running or queued, the next one is submitted (round robin), so both cores solve
# throughout. Every 0.2 s it notes how many run, to show that they did.
keep_two_solving() {
  local i=$1 active
  while [ ! -e "$work/stop" ]; do
    active=$(count_jobs "${urls[0]}" running)
    echo "$active" >>"$work/busy.txt"
    if [ $((active + $(count_jobs "${urls[0]}" queued))) -lt 2 ]; then
      submit "${urls[$((i % 3))]}" "$root/examples/five_link_running.json" >>"$work/kept.txt"
      i=$((i + 1))
    fi
    sleep 0.2
  done
}
id=$(submit "${urls[0]}" "$root/examples/five_link_running.json")
submit "${urls[1]}" "$root/examples/five_link_running.json" >/dev/null
sleep 1
echo "== 3 gaitoptd (--workers 1 each) on one database: ${urls[*]}"
echo "   $(running_total) of 3 solver threads busy (two five-link jobs for the 2 cores)"
: >"$work/kept.txt"
keep_two_solving 2 &
keeper=$!
pids+=("$keeper")

cat >"$work/rate.lua" <<'LUA'
-- 10 connections per server, each waiting 29 ms between its requests (plus its answer):
-- about 340 requests/s per server, about 1000 in all over three.
function delay() return 29 end
LUA
echo "== GET /v1/jobs/$id on each server at about 333 requests/s (wrk -t1 -c10 -d${seconds}s," \
  "29 ms between requests per connection; three wrk at once)"
wrk_pids=()
for s in 0 1 2; do
  wrk -t1 -c10 -d"${seconds}s" --latency -s "$work/rate.lua" "${urls[$s]}/v1/jobs/$id" \
    >"$work/wrk$s.txt" 2>&1 &
  wrk_pids+=("$!")
  pids+=("$!")
done
for p in "${wrk_pids[@]}"; do wait "$p" || fail "wrk failed: $(cat "$work"/wrk*.txt)"; done
touch "$work/stop"  # it stops between two requests; a kill mid-request made its pipes fail
wait "$keeper"
busy=$(sort -n "$work/busy.txt" | awk '{ n++; s += $1; if (n == 1) lo = $1 }
  END { printf "min %d, mean %.2f over %d samples", lo, s / n, n }')
echo "   jobs running during the load: $busy; $(wc -l <"$work/kept.txt")" \
  "more five-link jobs submitted to keep two solving"
worst=0
total_rate=0
summary=()
for s in 0 1 2; do
  echo "-- server $((s + 1)) (${urls[$s]})"
  cat "$work/wrk$s.txt"
  ! grep -q 'Non-2xx' "$work/wrk$s.txt" || fail "server $((s + 1)) answered errors"
  p50=$(percentile_ms "$work/wrk$s.txt" 50%)
  p99=$(percentile_ms "$work/wrk$s.txt" 99%)
  rate=$(sed -n 's/^Requests\/sec: *//p' "$work/wrk$s.txt")
  summary+=("server $((s + 1)): p50 $p50 ms, p99 $p99 ms, $rate requests/s")
  worst=$(awk -v a="$worst" -v b="$p99" 'BEGIN { print (b > a ? b : a) }')
  total_rate=$(awk -v a="$total_rate" -v b="$rate" 'BEGIN { printf "%.0f", a + b }')
done
echo "== status reads on three servers, two solves running:"
printf '   %s\n' "${summary[@]}"
echo "   in all $total_rate requests/s; worst p99 $worst ms"
stop_servers

# ---- 2. jobs per minute, one server and two --------------------------------------------------
# A short real solve (tests/service/gaitoptd_harness.py's quick_job): some seconds each.
cat >"$work/quick.json" <<'JSON'
{"model": {"bundled": "five_link_runner"}, "gait": {"stride": 0.5, "period": 0.5},
 "solver": {"gradient_tolerance": 0.5, "max_iterations": 50}, "samples": 200}
JSON

# Checks that every job succeeded on its first attempt, exactly once, and prints the jobs per
# minute from the jobs' own timestamps (milliseconds; not the polling's granularity).
cat >"$work/check_jobs.py" <<'PY'
import datetime, json, sys, urllib.request

name, servers, workers, counted, depth, base, ids = (sys.argv[1], int(sys.argv[2]),
                                                     int(sys.argv[3]), sys.argv[4],
                                                     sys.argv[5], sys.argv[6], sys.argv[7:])
opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # loopback, no proxy

def at(stamp):
    return datetime.datetime.strptime(stamp, "%Y-%m-%dT%H:%M:%S.%fZ").timestamp()

first, last, solve, ran_on = None, None, [], {}
for job_id in ids:
    job = json.load(opener.open(f"{base}/v1/jobs/{job_id}"))
    finishes = [h for h in job["history"] if h["status"] == "succeeded"]
    if job["status"] != "succeeded" or job["attempts"] != 1 or len(finishes) != 1:
        sys.exit(f"bench-servers: {name}: job {job_id} is {job['status']} after "
                 f"{job['attempts']} attempt(s), {len(finishes)} success(es)")
    created, started, finished = (at(job[k])
                                  for k in ("created_at", "started_at", "finished_at"))
    first = created if first is None else min(first, created)
    last = finished if last is None else max(last, finished)
    solve.append(finished - started)
    server = job.get("server") or "?"  # the server whose lease ran the job
    ran_on[server] = ran_on.get(server, 0) + 1
span = last - first
print(f"   {servers} server(s) x {workers} solver thread(s): {len(ids)} jobs in {span:.1f} s "
      f"(first submission to last finish): {60 * len(ids) / span:.1f} jobs/min; "
      f"solve {min(solve):.1f}-{max(solve):.1f} s each")
print(f"   every job succeeded once, on its first attempt; runs finished per server: {counted}"
      f" (jobs by their server: {', '.join(f'{k} {v}' for k, v in sorted(ran_on.items()))});"
      f" queue depth after the submissions:{depth}")
PY

# throughput NAME SERVERS WORKERS: n_jobs quick jobs round robin over SERVERS fresh servers.
throughput() {
  local name=$1 n=$2 workers=$3 i ids=() done_count=0 failed
  new_database "gaitopt_$name"
  for i in $(seq 1 "$n"); do start_server "$name$i" "gaitopt_$name" "$workers"; done
  for i in $(seq 0 $((n_jobs - 1))); do
    ids+=("$(submit "${urls[$((i % n))]}" "$work/quick.json")")
  done
  local depth=""
  for u in "${urls[@]}"; do depth+=" $(metric "$u" gaitopt_queue_depth)"; done
  for _ in $(seq 1 600); do  # 5 minutes at most; a part takes well under one
    done_count=$(count_jobs "${urls[0]}" succeeded)
    failed=$(count_jobs "${urls[0]}" failed)
    [ "$failed" -eq 0 ] || fail "$failed job(s) failed on $name"
    [ "$done_count" -lt "$n_jobs" ] || break
    sleep 0.5
  done
  [ "$done_count" -ge "$n_jobs" ] ||
    fail "$name: only $done_count of $n_jobs jobs succeeded in 5 minutes"
  # Each server counts the runs it finished; their sum shows that no job ran on two servers.
  local counted=() sum=0 c
  for u in "${urls[@]}"; do
    c=$(get "$u/metrics" | sed -n 's/^gaitopt_jobs_finished_total{status="succeeded"} //p')
    counted+=("$c")
    sum=$((sum + c))
  done
  [ "$sum" -eq "$n_jobs" ] || fail "$name: the servers finished $sum runs for $n_jobs jobs"
  python3 "$work/check_jobs.py" "$name" "$n" "$workers" "${counted[*]}" "$depth" "${urls[0]}" \
    "${ids[@]}" || fail "$name: the jobs' check failed"
  stop_servers
}

echo "== jobs per minute: $n_jobs short five-link solves (gradient tolerance 0.5, 200 samples)," \
  "submitted round robin"
echo "   this machine has $(nproc) cores: two servers share the same cores, so the two-server" \
  "figure shows the cost of sharing the queue, not scaling"
throughput one 1 2
throughput two 2 1
