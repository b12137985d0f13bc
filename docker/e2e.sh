#!/bin/sh
# The end-to-end client of docker/compose.yaml, run in the `e2e` container (the gaitopt image):
#   e2e.sh submit   one bad request (its documented error), then the five-link example job:
#                   wait for success, keep the REST result, and check that the listener's DDS
#                   copy (the `received` volume) is equal to it
#   e2e.sh verify   after the server container restarted: the job and its result are still
#                   there, byte for byte
# Prints one "e2e: ..." line per check and "e2e: PASS MODE" last; exits non-zero at the first
# failure.
set -eu
server=${GAITOPT_SERVER:-http://gaitoptd:8080}
state=/var/lib/gaitopt/e2e
received=/var/lib/gaitopt/received

fail() { echo "e2e: FAIL: $*"; exit 1; }
ok() { echo "e2e: ok: $*"; }

wait_healthy() {
  i=0
  until curl -fsS "$server/healthz" >/dev/null 2>&1; do
    i=$((i + 1))
    [ "$i" -le 300 ] || fail "gaitoptd at $server never answered /healthz"
    sleep 0.2
  done
  ok "gaitoptd answers at $server"
}

case "${1:-}" in
  submit)
    wait_healthy
    code=$(curl -sS -o "$state/bad.json" -w '%{http_code}' -H 'Content-Type: application/json' \
      --data '{"model": {"bundled": "five_link_runner"}, "gait": {"stride": -1, "period": 0.5}}' \
      "$server/v1/jobs")
    [ "$code" = 400 ] || fail "a bad job got HTTP $code, expected 400"
    grep -q '"field": "gait.stride"' "$state/bad.json" || fail "the error does not name gait.stride: $(cat "$state/bad.json")"
    grep -q '"code": "invalid_job"' "$state/bad.json" || fail "the error code is not invalid_job"
    ok "a bad job gets 400 invalid_job naming gait.stride"

    id=$(gaitopt --server "$server" submit /usr/local/share/gaitopt/examples/five_link_running.json) \
      || fail "submission failed"
    echo "$id" > "$state/job_id"
    ok "submitted the five-link example as $id"
    gaitopt --server "$server" wait "$id" --timeout 1800 || fail "job $id did not succeed"
    gaitopt --server "$server" result "$id" -o "$state/rest.json" || fail "no result for $id"
    ok "job $id succeeded; REST result $(wc -c < "$state/rest.json") bytes"
    i=0
    until [ -f "$received/$id.json" ]; do
      i=$((i + 1))
      [ "$i" -le 300 ] || fail "the listener never received $id over DDS"
      sleep 0.2
    done
    cmp -s "$state/rest.json" "$received/$id.json" || fail "the DDS copy differs from the REST result"
    ok "the listener's DDS copy equals the REST result"
    echo "e2e: PASS submit"
    ;;
  verify)
    wait_healthy
    id=$(cat "$state/job_id")
    gaitopt --server "$server" status "$id" | grep -q '^status  *succeeded$' \
      || fail "after the restart job $id is not succeeded"
    gaitopt --server "$server" result "$id" -o "$state/after_restart.json" || fail "no result after the restart"
    cmp -s "$state/rest.json" "$state/after_restart.json" || fail "the result changed across the restart"
    ok "after the restart job $id and its result are intact"
    echo "e2e: PASS verify"
    ;;
  *)
    echo "usage: e2e.sh submit|verify" >&2
    exit 2
    ;;
esac
