# The two README commands are `scripts/setup && make demo` and `scripts/setup && make test`.
# Everything builds with CMake + Ninja into build/ (release, GCC), build-sanitize/ (clang: ASan+UBSan
# tests and libFuzzer targets) and build-arm64/ (ARM64 cross build, run under qemu-user).

JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
SHARED ?= $(abspath ../shared)
BUILD := build

.PHONY: all build demo test test-unit test-sanitize test-arm64 bench bench-peer bench-dsvl2 clean

all: build

build:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DNAVEE_WERROR=ON $(CMAKE_FLAGS) >/dev/null
	cmake --build $(BUILD) -j $(JOBS)

# The main job: see README.md ("What the demo shows"). It builds only what the demo runs (the navee command
# and the demo's generators: target navee_demo_programs), so that a fresh machine starts the demo minutes
# sooner than `make build` (every test and benchmark) would let it.
demo:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DNAVEE_WERROR=ON $(CMAKE_FLAGS) >/dev/null
	cmake --build $(BUILD) -j $(JOBS) --target navee_demo_programs
	scripts/demo $(BUILD)

test: test-unit test-sanitize test-arm64
	@echo "make test: all suites passed"

test-unit: build
	cd $(BUILD) && NAVEE_SHARED_DIR=$(SHARED) ctest --output-on-failure -j $(JOBS) --timeout 900

# One clang build serves two checks: the parser and kernel tests under AddressSanitizer +
# UndefinedBehaviorSanitizer, and a short libFuzzer run of every fuzz target (same instrumentation).
SANITIZE_TARGETS := navee_tests_parser_kernels navee_fuzz_all
# Line tables are all a sanitizer report needs for file:line stacks; full debug info (-g) made the clang
# build about a fifth slower for nothing the tests or fuzzers print. -O1, as AddressSanitizer's docs
# recommend: the build is the CI's second-longest step, the sanitized tests run for under a minute.
SANITIZE_CXX_FLAGS := -O1 -gline-tables-only -DNDEBUG
SANITIZE_AREAS := ^(core|kernels|gguf|quant|nav|io|ros|hf)$$
test-sanitize:
	CC=clang CXX=clang++ cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNAVEE_WERROR=ON \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$(SANITIZE_CXX_FLAGS)" \
	  -DNAVEE_FUZZ=ON -DNAVEE_BUILD_APPS=OFF -DNAVEE_BUILD_BENCH=OFF >/dev/null
	cmake --build build-sanitize -j $(JOBS) --target $(SANITIZE_TARGETS)
	cd build-sanitize && NAVEE_SHARED_DIR=$(SHARED) ctest --output-on-failure -j $(JOBS) -L "$(SANITIZE_AREAS)" --timeout 1800
	scripts/run-fuzzers build-sanitize $(SHARED)

# NEON kernels: cross-compiled with g++-aarch64-linux-gnu, run under qemu-aarch64.
test-arm64:
	cmake -S . -B build-arm64 -G Ninja -DCMAKE_BUILD_TYPE=Release -DNAVEE_WERROR=ON -DNAVEE_KERNELS_ONLY=ON \
	  -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-toolchain.cmake >/dev/null
	cmake --build build-arm64 -j $(JOBS)
	cd build-arm64 && NAVEE_SHARED_DIR=$(SHARED) ctest --output-on-failure -j $(JOBS) --timeout 1800

bench: build
	scripts/bench $(BUILD)

# navee against llama.cpp (built once from ../shared/peers, cached in ~/.cache/navee) on the same files,
# alternating; options e.g. BENCH_PEER_ARGS="--types q4_k_m,q8_0,f16 --shapes tinyllama,vicuna7b" (docs/bench.md).
BENCH_PEER_ARGS ?=
bench-peer: build
	NAVEE_SHARED_DIR=$(SHARED) scripts/bench-peer $(BUILD) $(BENCH_PEER_ARGS)

# DeepSeek-VL2 at the real Tiny shape (random weights, 6.7 GB folder cached in ~/.cache/navee): converted
# by navee convert, then tokens/s, vision per tile and latency per exit layer (docs/bench.md);
# e.g. BENCH_DSVL2_ARGS="--types q8_0,bf16" or "--preset vl2-small".
BENCH_DSVL2_ARGS ?=
bench-dsvl2: build
	NAVEE_SHARED_DIR=$(SHARED) scripts/bench-dsvl2 $(BUILD) $(BENCH_DSVL2_ARGS)

clean:
	rm -rf build build-sanitize build-arm64
