#!/usr/bin/env bash
# make test-containers: gaitopt end to end in containers, with docker/compose.yaml itself.
#   - Docker when an engine answers (docker compose); otherwise podman with the settings this
#     machine needs (../shared/ENVIRONMENT.md: runc, ulimits), installing podman, runc,
#     debootstrap, podman-compose and iptables (netavark's firewall driver) when missing, and
#     making the local Debian 12 base image localhost/debian:bookworm with debootstrap when
#     absent (kept for later runs).
#   - Validates the compose file with docker-compose config; builds the image; checks the
#     runtime image (no compiler, no -dev package, non-root) and reports its size.
#   - Starts gaitoptd and the listener, runs the e2e container (a bad request, the five-link
#     example, the DDS copy equal to the REST one), restarts gaitoptd on its volume, runs e2e
#     again (job and result intact).
#   - Then docker/compose.replicas.yaml: PostgreSQL 15 (docker/postgres.Dockerfile, from the same
#     Debian base) and two gaitoptd replicas on it; its e2e container submits to one replica and
#     reads, cancels and replays an Idempotency-Key on the other (docker/e2e-replicas.sh).
#   - Tears both down, also on failure.
# Exit codes: 0 pass, 1 fail, 77 containers cannot run on this machine for a reason outside
# the project: no root (to install what is missing), no user namespaces, a kernel without
# namespaces, cgroups or netfilter. The reason is printed; .ci/run reports it and goes on.
# Anything the script can fix itself (a package, the base image) that still fails is a failure,
# so a missing install step cannot hide behind 77.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
image=localhost/gaitopt:latest
pg_image=localhost/gaitopt-postgres:15
base=localhost/debian:bookworm
project=gaitopt-e2e
replicas_project=gaitopt-e2e-replicas
start=$(date +%s)

say() { echo "test-containers: $*"; }
cannot_run() {
  echo "test-containers: CANNOT RUN CONTAINERS ON THIS MACHINE: $*"
  exit 77
}
fail() {
  echo "test-containers: FAIL: $*"
  exit 1
}
result() {
  local code=$1
  local took=$(( $(date +%s) - start ))
  if [ "$code" -eq 0 ]; then
    echo "test-containers: PASS (${took} s)"
  elif [ "$code" -ne 77 ]; then
    echo "test-containers: FAIL (exit $code after ${took} s)"
  fi
}

apt_install() {
  local missing=()
  for p in "$@"; do
    [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" = "install ok installed" ] || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  [ "$(id -u)" -eq 0 ] || cannot_run "missing ${missing[*]} and not root to install them"
  say "installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" \
    >/tmp/gaitopt-test-containers-apt.log 2>&1 \
    || { apt-get update -q >/dev/null 2>&1 && DEBIAN_FRONTEND=noninteractive \
           apt-get install -y -q --no-install-recommends "${missing[@]}" \
           >/tmp/gaitopt-test-containers-apt.log 2>&1; } \
    || fail "apt-get could not install ${missing[*]} (/tmp/gaitopt-test-containers-apt.log)"
}

# What containers need from the machine itself, which no package of this script provides.
# Checked before podman runs, so that a podman failure after these pass is the project's.
check_kernel() {
  awk '$3 == "cgroup" || $3 == "cgroup2" { found = 1 } END { exit !found }' /proc/self/mounts \
    || cannot_run "no cgroup file system is mounted"
  local out
  if [ "$(id -u)" -eq 0 ]; then
    out=$(unshare --mount --uts --ipc --net --pid --fork --mount-proc true 2>&1) \
      || cannot_run "the kernel does not give this machine namespaces (unshare: $out)"
  else
    out=$(unshare --user --map-root-user true 2>&1) \
      || cannot_run "no user namespaces for $(id -un) (unshare: $out)"
    grep -q "^$(id -un):" /etc/subuid 2>/dev/null \
      || cannot_run "no subordinate uid range for $(id -un) in /etc/subuid (root must add one)"
  fi
}

# docker-compose (Debian's, v1) validates the file without an engine.
apt_install docker-compose
if docker info >/dev/null 2>&1; then
  engine=docker
  compose=(docker compose -p "$project" -f docker/compose.yaml)
  replicas=(docker compose -p "$replicas_project" -f docker/compose.replicas.yaml)
  base=debian:bookworm
else
  check_kernel
  # netavark and aardvark-dns: container networks whose containers find each other by service
  # name (podman's CNI backend has no DNS without a plugin); iptables: netavark's firewall
  # driver, without which every podman run fails with "netavark: No such file or directory".
  apt_install podman runc debootstrap podman-compose uidmap slirp4netns netavark aardvark-dns \
    iptables
  if [ "$(id -u)" -eq 0 ]; then
    out=$(iptables -t nat -S 2>&1 >/dev/null) \
      || cannot_run "the kernel has no netfilter for netavark's iptables rules (iptables: $out)"
  fi
  engine=podman
  conf_dir="$root/build/containers"
  mkdir -p "$conf_dir"
  cat >"$conf_dir/containers.conf" <<'CONF'
[engine]
runtime = "runc"
[network]
network_backend = "netavark"
[containers]
default_ulimits = ["nofile=4096:4096", "nproc=4096:4096"]
CONF
  export CONTAINERS_CONF="$conf_dir/containers.conf"
  compose=(podman-compose -p "$project" -f docker/compose.yaml)
  replicas=(podman-compose -p "$replicas_project" -f docker/compose.replicas.yaml)
  if ! podman image exists "$base"; then
    [ "$(id -u)" -eq 0 ] || cannot_run "no image $base, and debootstrap needs root to make it"
    say "making $base with debootstrap (once; kept for later runs)"
    rootfs=$(mktemp -d)
    debootstrap --variant=minbase bookworm "$rootfs" >/tmp/gaitopt-debootstrap.log 2>&1 \
      || { rm -rf "$rootfs"; fail "debootstrap failed (/tmp/gaitopt-debootstrap.log)"; }
    tar -C "$rootfs" -c . | podman import - "$base" >/dev/null 2>&1 \
      || { rm -rf "$rootfs"; fail "podman import of the base image failed"; }
    rm -rf "$rootfs"
  fi
  out=$(podman run --rm "$base" true 2>&1) \
    || fail "podman cannot start a container from $base: $(echo "$out" | tail -1)"
fi
say "engine: $engine; base image $base"
export GAITOPT_IMAGE=$image
export GAITOPT_POSTGRES_IMAGE=$pg_image
export GAITOPT_HOST_PORT=${GAITOPT_HOST_PORT:-18080}
export GAITOPT_A_HOST_PORT=${GAITOPT_A_HOST_PORT:-18081}
export GAITOPT_B_HOST_PORT=${GAITOPT_B_HOST_PORT:-18082}
# A new database password each run: the database and its volume live for this run only.
GAITOPT_PG_PASSWORD=$(od -An -tx1 -N16 /dev/urandom | tr -d ' \n')
export GAITOPT_PG_PASSWORD
trap 'code=$?; say "tearing down"; "${compose[@]}" down -v >/dev/null 2>&1 || true
      "${replicas[@]}" down -v >/dev/null 2>&1 || true; result $code' EXIT

docker-compose -f docker/compose.yaml config -q
docker-compose -f docker/compose.replicas.yaml config -q
say "docker/compose.yaml and docker/compose.replicas.yaml pass docker-compose config"

t0=$(date +%s)
$engine build -f docker/Dockerfile --build-arg BASE_IMAGE="$base" -t "$image" . \
  >/tmp/gaitopt-image-build.log 2>&1 \
  || { tail -30 /tmp/gaitopt-image-build.log; say "image build failed (/tmp/gaitopt-image-build.log)"; exit 1; }
size=$($engine image inspect --format '{{.Size}}' "$image")
say "built $image in $(( $(date +%s) - t0 )) s: $(( size / 1000000 )) MB"

# The runtime image: no compiler, no -dev package, a non-root user.
check=$($engine run --rm --entrypoint /bin/sh "$image" -c \
  'command -v gcc cc g++ c++ clang; dpkg-query -W -f="\${Package}\n" | grep -- "-dev$"; id -u' || true)
[ "$check" = 10001 ] || { say "runtime image check failed: $check"; exit 1; }
say "runtime image: no compiler, no -dev packages, runs as uid 10001"

t0=$(date +%s)
$engine build -f docker/postgres.Dockerfile --build-arg BASE_IMAGE="$base" -t "$pg_image" docker \
  >/tmp/gaitopt-postgres-image-build.log 2>&1 \
  || { tail -30 /tmp/gaitopt-postgres-image-build.log
       say "PostgreSQL image build failed (/tmp/gaitopt-postgres-image-build.log)"; exit 1; }
size=$($engine image inspect --format '{{.Size}}' "$pg_image")
say "built $pg_image in $(( $(date +%s) - t0 )) s: $(( size / 1000000 )) MB"

"${compose[@]}" down -v >/dev/null 2>&1 || true
"${compose[@]}" up -d gaitoptd listener >/tmp/gaitopt-compose-up.log 2>&1 \
  || { cat /tmp/gaitopt-compose-up.log; exit 1; }
say "gaitoptd and listener up"
# The e2e container's verdict is its last line ("e2e: PASS MODE"): podman-compose run does not
# pass the container's exit status on.
e2e() {
  local out
  out=$("${compose[@]}" run --rm --no-deps -T e2e "$1" 2>&1) || true
  echo "$out" | grep '^e2e: ' || true
  echo "$out" | grep -qx "e2e: PASS $1" || { echo "$out" | tail -20; say "e2e $1 failed"; exit 1; }
}
e2e submit
say "restarting gaitoptd on its volume"
"${compose[@]}" stop gaitoptd >/dev/null 2>&1
"${compose[@]}" start gaitoptd >/dev/null 2>&1
e2e verify
"${compose[@]}" down -v >/dev/null 2>&1 || true

# Two replicas on one PostgreSQL database.
"${replicas[@]}" down -v >/dev/null 2>&1 || true
"${replicas[@]}" up -d postgres gaitoptd-a gaitoptd-b >/tmp/gaitopt-compose-replicas-up.log 2>&1 \
  || { cat /tmp/gaitopt-compose-replicas-up.log; exit 1; }
say "postgres, gaitoptd-a and gaitoptd-b up"
t0=$(date +%s)
out=$("${replicas[@]}" run --rm --no-deps -T e2e 2>&1) || true
echo "$out" | grep '^e2e: ' || true
if ! echo "$out" | grep -qx "e2e: PASS replicas"; then
  echo "$out" | tail -20
  for s in postgres gaitoptd-a gaitoptd-b; do
    echo "--- $s (last lines)"
    "${replicas[@]}" logs --tail 20 "$s" 2>&1 | grep -v '^exit code:' || true
  done
  say "e2e replicas failed"
  exit 1
fi
say "replicas e2e in $(( $(date +%s) - t0 )) s"
