# The two set-up commands (see README): `make run` and `make test`; plus `make bench`.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: deps configure build test test-long test-containers bench run format clean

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

bench: build
	./scripts/run-benchmarks.sh $(BUILD_DIR)

# gaitoptd on its defaults (127.0.0.1:8080, ./gaitopt.db); prints how to submit a job with curl.
run: build
	./scripts/run-server.sh $(BUILD_DIR)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD_DIR)
