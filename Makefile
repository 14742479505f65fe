# Entry points of the README. Every target installs what is missing (scripts/setup),
# configures, builds, and runs.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
GRASPKIT := $(BUILD_DIR)/apps/graspkit/graspkit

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
