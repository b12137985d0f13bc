#!/bin/sh
# The end-to-end client of docker/compose.replicas.yaml, run in its `e2e` container: two
# gaitoptd, A and B, on one PostgreSQL database act as one service.
#   - a job submitted to A is read from B: succeeded, run once by one of the two (its
#     "server"), its result the same bytes from both;
#   - a long job submitted to A is cancelled, once it runs, through the replica that does not
#     run it; both then read it cancelled;
#   - an Idempotency-Key used on A and replayed on B returns the same job (202,
#     Idempotent-Replayed: true); on B the key with another job is 409 idempotency_key_reused.
# Prints one "e2e: ..." line per check and "e2e: PASS replicas" last; exits non-zero at the
# first failure.
set -eu
a=${GAITOPT_SERVER_A:-http://gaitoptd-a:8080}
b=${GAITOPT_SERVER_B:-http://gaitoptd-b:8080}
examples=/usr/local/share/gaitopt/examples
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "e2e: FAIL: $*"; exit 1; }
ok() { echo "e2e: ok: $*"; }

# A top-level field of a document gaitoptd wrote (two-space indent, one key a line: nested
# keys never match); empty when absent or null. The image has no jq.
field() { sed -n "s/^  \"$1\": \"\([^\"]*\)\".*/\1/p" "$2"; }
number() { sed -n "s/^  \"$1\": \([0-9][0-9]*\).*/\1/p" "$2"; }

wait_healthy() {
  i=0
  until curl -fsS "$1/healthz" >/dev/null 2>&1; do
    i=$((i + 1))
    # Long enough for the database's first start (initdb) and the replica's --db-wait.
    [ "$i" -le 360 ] || fail "gaitoptd at $1 never answered /healthz"
    sleep 0.5
  done
  ok "gaitoptd answers at $1"
}

# post SERVER FILE [KEY]: POST /v1/jobs; the body to $tmp/post.json, the headers to
# $tmp/post.headers; prints the HTTP status.
post() {
  curl -sS -o "$tmp/post.json" -D "$tmp/post.headers" -w '%{http_code}' \
    -H 'Content-Type: application/json' ${3:+-H} ${3:+"Idempotency-Key: $3"} \
    --data-binary "@$2" "$1/v1/jobs" || echo 000
}

# get_job SERVER ID: the job document to $tmp/job.json.
get_job() {
  code=$(curl -sS -o "$tmp/job.json" -w '%{http_code}' "$1/v1/jobs/$2") || code=000
  [ "$code" = 200 ] || fail "GET $1/v1/jobs/$2 answered HTTP $code"
}

# wait_status SERVER ID STATUS SECONDS: polls until the job has STATUS; fails on another end.
wait_status() {
  t0=$(date +%s)
  while :; do
    get_job "$1" "$2"
    now=$(field status "$tmp/job.json")
    [ "$now" = "$3" ] && return 0
    case $now in
      succeeded | failed | cancelled) fail "job $2 is $now on $1, expected $3" ;;
    esac
    [ $(($(date +%s) - t0)) -lt "$4" ] || fail "job $2 still $now on $1 after $4 s, expected $3"
    sleep 0.5
  done
}

# fetch_result SERVER ID FILE
fetch_result() {
  code=$(curl -sS -o "$3" -w '%{http_code}' "$1/v1/jobs/$2/result") || code=000
  [ "$code" = 200 ] || fail "the result of $2 from $1 answered HTTP $code"
}

# The URL of the replica a job's "server" names; empty for another name.
url_of() {
  case $1 in
    gaitoptd-a) echo "$a" ;;
    gaitoptd-b) echo "$b" ;;
  esac
}

# check_server ID NAME
check_server() {
  [ -n "$(url_of "$2")" ] || fail "job $1 names server '$2', neither gaitoptd-a nor gaitoptd-b"
}

wait_healthy "$a"
wait_healthy "$b"

# Submitted to A, read from B.
code=$(post "$a" "$examples/five_link_running.json")
[ "$code" = 202 ] || fail "submitting to A answered HTTP $code: $(cat "$tmp/post.json")"
id1=$(field id "$tmp/post.json")
ok "submitted the five-link example to A as $id1"
wait_status "$b" "$id1" succeeded 1800
ran_on=$(field server "$tmp/job.json")
check_server "$id1" "$ran_on"
attempts=$(number attempts "$tmp/job.json")
[ "$attempts" = 1 ] || fail "job $id1 has attempts '$attempts', expected 1: one replica runs it once"
get_job "$a" "$id1"
[ "$(field status "$tmp/job.json")" = succeeded ] || fail "A does not read $id1 succeeded"
ok "A and B read $id1 succeeded; it ran once, on $ran_on"
fetch_result "$a" "$id1" "$tmp/result_a.json"
fetch_result "$b" "$id1" "$tmp/result_b.json"
cmp -s "$tmp/result_a.json" "$tmp/result_b.json" || fail "the result of $id1 differs between A and B"
ok "its result is the same $(wc -c <"$tmp/result_b.json") bytes from A and B"

# Cancelled through the replica that does not run it. The 3D example runs long enough (about
# 100 s) to be caught running.
code=$(post "$a" "$examples/biped12_running.json")
[ "$code" = 202 ] || fail "submitting to A answered HTTP $code: $(cat "$tmp/post.json")"
id2=$(field id "$tmp/post.json")
wait_status "$b" "$id2" running 300
runner=$(field server "$tmp/job.json")
check_server "$id2" "$runner"
runner_url=$(url_of "$runner")
if [ "$runner" = gaitoptd-a ]; then other=gaitoptd-b; else other=gaitoptd-a; fi
other_url=$(url_of "$other")
ok "submitted the 3D example to A as $id2; it runs on $runner"
t0=$(date +%s)
code=$(curl -sS -o "$tmp/cancel.json" -w '%{http_code}' -X DELETE "$other_url/v1/jobs/$id2") \
  || code=000
[ "$code" = 202 ] || fail "cancelling $id2 through $other answered HTTP $code, expected 202: $(cat "$tmp/cancel.json")"
wait_status "$runner_url" "$id2" cancelled 60
get_job "$other_url" "$id2"
[ "$(field status "$tmp/job.json")" = cancelled ] || fail "$other does not read $id2 cancelled"
# The status alone could be the store's; the runner's own gauge says its solver stopped.
i=0
until curl -fsS "$runner_url/metrics" | grep -qx 'gaitopt_jobs_running 0'; do
  i=$((i + 1))
  [ "$i" -le 60 ] || fail "$runner still runs a job 30 s after $id2 read cancelled"
  sleep 0.5
done
ok "cancelled through $other (202): both read it cancelled and $runner's solver stopped within $(($(date +%s) - t0)) s"

# An Idempotency-Key replayed on the other replica. The key is new on every run: $id1 is random.
key="e2e-replicas-$id1"
code=$(post "$a" "$examples/five_link_running.json" "$key")
[ "$code" = 202 ] || fail "submitting to A with an Idempotency-Key answered HTTP $code"
id3=$(field id "$tmp/post.json")
code=$(post "$b" "$examples/five_link_running.json" "$key")
[ "$code" = 202 ] || fail "the replay on B answered HTTP $code, expected 202: $(cat "$tmp/post.json")"
[ "$(field id "$tmp/post.json")" = "$id3" ] \
  || fail "the replay on B returned job '$(field id "$tmp/post.json")', expected $id3"
tr -d '\r' <"$tmp/post.headers" | grep -qi '^Idempotent-Replayed: *true$' \
  || fail "the replay on B has no Idempotent-Replayed: true"
ok "Idempotency-Key used on A for $id3, replayed on B: 202, the same job, Idempotent-Replayed: true"
printf '%s\n' '{"model": {"bundled": "five_link_runner"}, "gait": {"stride": 0.6, "period": 0.5}}' \
  >"$tmp/other_job.json"
code=$(post "$b" "$tmp/other_job.json" "$key")
[ "$code" = 409 ] || fail "the key with another job on B answered HTTP $code, expected 409"
grep -q '"code": "idempotency_key_reused"' "$tmp/post.json" \
  || fail "the key with another job on B is not idempotency_key_reused: $(cat "$tmp/post.json")"
ok "the same key with another job on B: 409 idempotency_key_reused"
# Not needed any further: free its solver thread for the teardown.
curl -sS -o /dev/null -X DELETE "$b/v1/jobs/$id3" || true
echo "e2e: PASS replicas"
