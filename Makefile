# The two set-up commands (see README): `make run` and `make test`; plus `make bench`.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: deps configure build test test-long test-containers test-sanitize fuzz soak bench run format clean

deps:
	./scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The slow solves `make test` leaves out: the five-link runner over the whole stride x period
# grid (13 solves; `make test` runs three of them) and the 3D biped's physical example.
test-long: build
	$(BUILD_DIR)/tests/five_link_grid_test
	$(BUILD_DIR)/tests/physical_example_test --gtest_filter='*/Biped12'

# The containerised end-to-end test (docker/, scripts/test-containers.sh): builds its own image.
test-containers:
	./scripts/test-containers.sh

# The suite under ASan + UBSan (build-asan, the long solves left out) and the threaded tests
# under TSan (build-tsan): scripts/test-sanitize.sh, docs/reliability.md.
test-sanitize:
	./scripts/test-sanitize.sh all

# The libFuzzer targets (tests/fuzz/) built with clang in build-fuzz, FUZZ_SECONDS each; new
# crash inputs land in tests/fuzz/regressions/ (scripts/fuzz.sh).
FUZZ_SECONDS ?= 600
fuzz:
	FUZZ_SECONDS=$(FUZZ_SECONDS) ./scripts/fuzz.sh build-fuzz

# gaitoptd killed (kill -9) at 100 random instants under a stream of 50 real jobs, restarted on
# the same database and checked after each kill (tests/service/random_kill_test.py,
# docs/reliability.md); GAITOPT_SEED=N replays a run's plan. About 10 minutes.
soak: build
	GAITOPTD=$(abspath $(BUILD_DIR))/server/gaitoptd GAITOPT=$(abspath $(BUILD_DIR))/clients/gaitopt \
	  WORKDIR=$(abspath $(BUILD_DIR))/tests/service GAITOPT_MODELS_DIR=$(CURDIR)/models \
	  GAITOPT_KILLS=100 /usr/bin/python3 tests/service/random_kill_test.py

bench: build
	./scripts/run-benchmarks.sh $(BUILD_DIR)

# gaitoptd on its defaults (127.0.0.1:8080, ./gaitopt.db); prints how to submit a job with curl.
run: build
	./scripts/run-server.sh $(BUILD_DIR)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD_DIR)
