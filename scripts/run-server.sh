#!/usr/bin/env bash
# `make run`: gaitoptd on its embedded defaults (127.0.0.1:8080, ./gaitopt.db, one solver
# thread per core); once it listens, prints the web page's address first, then how to submit
# the bundled example with curl.
# Ctrl-C stops it gracefully (running jobs finish, or are re-queued after the grace period).
set -euo pipefail
build_dir=${1:-build}
cd "$(dirname "$0")/.."
"$build_dir/server/gaitoptd" "${@:2}" | while IFS= read -r line; do
  case "$line" in
    "gaitoptd listening on "*)
      url=${line#gaitoptd listening on }
      echo "Web page: $url/  (submit the bundled example from its form, follow the solve, watch the robot run)"
      echo "$line"
      cat <<HELP

Or submit the bundled five-link example and follow it with curl:
  curl -s -H 'Content-Type: application/json' --data-binary @examples/five_link_running.json $url/v1/jobs
  curl -s $url/v1/jobs/JOB_ID                 # status and live progress
  curl -s $url/v1/jobs/JOB_ID/result -o result.json
or with the client:  $build_dir/clients/gaitopt --server $url submit examples/five_link_running.json
API: $url/v1/openapi.yaml   metrics: $url/metrics   stop: Ctrl-C
HELP
      ;;
    *) echo "$line" ;;
  esac
done
