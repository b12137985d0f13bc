#!/usr/bin/env bash
# Installs, with apt-get, the Debian 12 packages gaitopt builds, tests and benchmarks with.
# Idempotent: packages already installed are left alone and apt is not called at all when
# nothing is missing. Run as root (make run / make test call it).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config clang-format
  # core: linear algebra, URDF parsing, ODE integration with adjoints
  libeigen3-dev liburdfdom-dev liburdfdom-headers-dev libsundials-dev
  # api and clients: JSON, command lines
  nlohmann-json3-dev libcli11-dev
  # server: HTTP, the job stores (SQLite embedded; PostgreSQL's libpq, and the server itself
  # for the store's tests)
  libcpp-httplib-dev libsqlite3-dev libpq-dev postgresql
  # DDS: Fast DDS, its CDR library, the IDL code generator (Java) and tools; ip netns for the
  # two-namespace test
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools iproute2
  # the service tests: responses checked against api/openapi.yaml
  python3 python3-jsonschema python3-yaml
  # tests and benchmarks; MuJoCo is the independent peer for cross-checks (its CMake
  # config names libqhull's include directory without depending on the package)
  libgtest-dev libgmock-dev libbenchmark-dev libmujoco-dev libqhull-dev
  # HTTP load for the service benchmark (scripts/bench-http.sh)
  wrk curl
  # the web page's test: a real headless browser driven by Selenium (tests/browser)
  chromium chromium-driver python3-selenium
)

missing=()
for p in "${packages[@]}"; do
  # dpkg-query prints "install ok installed" only for a fully installed package
  if [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" != "install ok installed" ]; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages: ${missing[*]}" >&2
  echo "install-deps: run as root (or install them with apt-get) and try again" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
