# The two commands of the Quick start, plus a few helpers. Every target installs what is missing
# first (scripts/setup is idempotent and fast when all is present).
BUILD ?= build
FUZZ_BUILD ?= build-fuzz
JOBS ?= $(shell nproc)
FUZZ_SECONDS ?= 60
# CTest jobs: one per core. One more (-j3 on 2 cores) was 410 s against 491 s here, but under it
# ServeSlowloris's control loop fell to 43.9 Hz (at least 45 required) in a clean clone: the
# real-time tests need the cores they were written for.
TEST_JOBS ?= $(JOBS)
# No debug info in Makefile builds (same -O2 code as RelWithDebInfo): with -g a torch source
# compiled in 18.0 s into a 10 MB object, with -g0 in 11.2 s into 97 KB, which keeps `make test`
# inside its time budget. For a debuggable build: make CMAKE_FLAGS=-DCMAKE_BUILD_TYPE=RelWithDebInfo
# (plain cmake keeps RelWithDebInfo as its default).
# Unity groups (cmake/unity.cmake): every target's sources a few files per translation unit, so
# the shared headers (and the torch PCH with its template instantiations) are paid once a group.
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" \
  "-DCMAKE_C_FLAGS_RELEASE=-O2 -DNDEBUG" -DVLA_UNITY=ON
# ccache must ignore the precompiled header's timestamps or it never hits.
export CCACHE_SLOPPINESS = pch_defines,time_macros,include_file_mtime,include_file_ctime
export CCACHE_DIR ?= $(CURDIR)/.cache/ccache

.PHONY: all setup build test unit-test fuzz-test demo bench lint clean

all: build

setup:
	bash scripts/setup

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS)

build: setup $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

unit-test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(TEST_JOBS)

# libFuzzer + ASan/UBSan over the safetensors reader, for FUZZ_SECONDS seconds.
fuzz-test: setup
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -G Ninja -DVLA_FUZZ=ON
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target safetensors_fuzz
	rm -rf $(FUZZ_BUILD)/corpus && mkdir -p $(FUZZ_BUILD)/corpus
	$(FUZZ_BUILD)/tests/fuzz/safetensors_fuzz -max_total_time=$(FUZZ_SECONDS) \
	  -artifact_prefix=$(FUZZ_BUILD)/ -dict=tests/fuzz/safetensors.dict -print_final_stats=1 \
	  $(FUZZ_BUILD)/corpus tests/fuzz/corpus

test: unit-test fuzz-test

# The main job: the nav world driven by the shipped trained policy (models/nav_demo), behind
# the web UI and the API on 127.0.0.1 (PORT, default 8000). Ctrl-C stops it.
PORT ?= 8000
demo: build
	$(BUILD)/bin/vla serve --task nav --checkpoint models/nav_demo --port $(PORT)

bench: build
	@for b in $(BUILD)/bench/*_bench; do [ -x "$$b" ] && "$$b"; done

lint:
	bash scripts/lint

clean:
	rm -rf $(BUILD) $(FUZZ_BUILD)
