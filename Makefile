# Entry points of the README. Every target installs what is missing (scripts/setup),
# configures, builds, and runs.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
GRASPKIT := $(BUILD_DIR)/apps/graspkit/graspkit
# LibTorch's OpenMP threads busy-wait by default, which collapses on a shared 2-core machine
# (docs/detector.md); libgomp reads this at start-up, so it is set for everything make runs.
OMP_WAIT_POLICY ?= PASSIVE
export OMP_WAIT_POLICY

.PHONY: setup configure build demo test clean

setup:
	./scripts/setup

configure: setup
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	$(GRASPKIT) demo

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD_DIR)
