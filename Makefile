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

.PHONY: setup configure build demo test test-fast clean test-asan fuzz fuzz-build fuzz-corpus

setup:
	./scripts/setup

configure: setup
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	$(GRASPKIT) demo

# Every test, both tiers (tests/CMakeLists.txt: the `fast` and `slow` labels and their rule).
test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# The fast tier only, for the inner loop: under 3 minutes on 2 cores after a build.
test-fast: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS) -L fast

clean:
	rm -rf $(BUILD_DIR)

# --- reliability (docs/reliability.md); neither is part of `make test`.
# The suites that need neither LibTorch nor MuJoCo, built with ASan + UBSan (gcc or clang;
# ASAN_CXX=clang++ for clang). Any sanitizer finding fails the run.
ASAN_DIR ?= build-asan
ASAN_CXX ?= g++
# Left out: the consumer project (not built with the sanitizer runtime) and `compare`, which
# needs the nets layer and does not skip itself without it.
ASAN_EXCLUDE ?= ^cmake_export_consumer$$
SANITIZE := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
test-asan: setup
	cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=$(ASAN_CXX) \
	  -DGRASPKIT_WITH_NETS=OFF -DGRASPKIT_WITH_SIM=OFF -DGRASPKIT_BUILD_BENCH=OFF \
	  "-DCMAKE_CXX_FLAGS=$(SANITIZE) -O1" "-DCMAKE_EXE_LINKER_FLAGS=$(SANITIZE)" \
	  "-DCMAKE_SHARED_LINKER_FLAGS=$(SANITIZE)"
	cmake --build $(ASAN_DIR) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
	UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_DIR) --output-on-failure -j $(JOBS) -E '$(ASAN_EXCLUDE)'

# libFuzzer targets (fuzz/): a clang build in $(FUZZ_DIR), seeds written by fuzz/make_corpus.sh
# with the CLI of `make build`, then each target for FUZZ_SECONDS (execs and crashes per target).
FUZZ_DIR ?= build-fuzz
FUZZ_CXX ?= clang++
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?=
fuzz-build: setup
	cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=$(FUZZ_CXX) \
	  -DGRASPKIT_BUILD_FUZZ=ON -DGRASPKIT_BUILD_TESTS=OFF -DGRASPKIT_BUILD_BENCH=OFF -DGRASPKIT_WITH_SIM=OFF
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzzers

fuzz-corpus: build
	fuzz/make_corpus.sh $(GRASPKIT) $(FUZZ_DIR)/corpus

fuzz: fuzz-build fuzz-corpus
	fuzz/run_fuzzers.sh $(FUZZ_DIR) $(FUZZ_DIR)/corpus $(FUZZ_SECONDS) $(FUZZ_TARGETS)
