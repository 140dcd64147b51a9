# The two README commands are `scripts/setup && make demo` and `scripts/setup && make test`.
# Everything builds with CMake + Ninja into build/ (release), build-asan/ (ASan+UBSan),
# build-arm64/ (ARM64 cross build, run under qemu-user) and build-fuzz/ (libFuzzer, clang).

JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
SHARED ?= $(abspath ../shared)
BUILD := build

.PHONY: all build demo test test-unit test-asan test-arm64 test-fuzz bench clean

all: build

build:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DNAVEE_WERROR=ON $(CMAKE_FLAGS) >/dev/null
	cmake --build $(BUILD) -j $(JOBS)

# The main job: see README.md ("What the demo shows").
demo: build
	scripts/demo $(BUILD)

test: test-unit test-asan test-arm64 test-fuzz
	@echo "make test: all suites passed"

test-unit: build
	cd $(BUILD) && NAVEE_SHARED_DIR=$(SHARED) ctest --output-on-failure -j $(JOBS) --timeout 600

# Parser and kernel tests under AddressSanitizer + UndefinedBehaviorSanitizer.
test-asan:
	cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNAVEE_WERROR=ON -DNAVEE_SANITIZE=ON \
	  -DNAVEE_BUILD_APPS=OFF -DNAVEE_BUILD_BENCH=OFF >/dev/null
	cmake --build build-asan -j $(JOBS)
	cd build-asan && NAVEE_SHARED_DIR=$(SHARED) ctest --output-on-failure -j $(JOBS) -L "parser|kernels" --timeout 900

# NEON kernels: cross-compiled with g++-aarch64-linux-gnu, run under qemu-aarch64.
test-arm64:
	cmake -S . -B build-arm64 -G Ninja -DCMAKE_BUILD_TYPE=Release -DNAVEE_WERROR=ON -DNAVEE_KERNELS_ONLY=ON \
	  -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-toolchain.cmake >/dev/null
	cmake --build build-arm64 -j $(JOBS)
	cd build-arm64 && NAVEE_SHARED_DIR=$(SHARED) ctest --output-on-failure -j $(JOBS) --timeout 900

# A short libFuzzer run per target (the corpus starts from the fixtures).
test-fuzz:
	CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNAVEE_FUZZ=ON \
	  -DNAVEE_BUILD_APPS=OFF -DNAVEE_BUILD_BENCH=OFF -DNAVEE_BUILD_TESTS=ON >/dev/null
	cmake --build build-fuzz -j $(JOBS) --target navee_fuzz_all
	scripts/run-fuzzers build-fuzz $(SHARED)

bench: build
	scripts/bench $(BUILD)

clean:
	rm -rf build build-asan build-arm64 build-fuzz
