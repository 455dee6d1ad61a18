# pointguard: `make demo` and `make test` each do the whole set-up from a fresh clone.
BUILD_DIR ?= build
BUILD_TYPE ?= RelWithDebInfo
# Line tables only (-g1): backtraces keep files and lines, and a fresh build takes about 30 %
# less CPU (1,683 against 1,191 s here) and 231 MB of binaries instead of 1.7 GB. DEBUG_INFO=-g
# gives debuggers the variables back.
DEBUG_INFO ?= -g1
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
OPT_FLAGS = -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 $(DEBUG_INFO) -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 $(DEBUG_INFO) -DNDEBUG"

.PHONY: all deps configure build test bench demo clean asan tsan fuzz

all: build

deps:
	@bash tools/deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DPOINTGUARD_WERROR=ON $(OPT_FLAGS) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 900

# Benchmarks are built only here: `make test` does not compile them.
bench: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DPOINTGUARD_WERROR=ON -DPOINTGUARD_BUILD_BENCHMARKS=ON $(OPT_FLAGS) $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS)
	@bash tools/run-benchmarks.sh $(BUILD_DIR)/bin/bench

demo: build
	@bash tools/demo.sh $(BUILD_DIR)/bin/pointguard

# Sanitizer builds, each in its own build directory with clang (docs/input-safety.md).
# asan: ASan + UBSan over the whole suite, with the fuzz targets as libFuzzer binaries (their
# smoke runs are part of the suite). tsan: TSan over the threaded tests only.
SAN_CC ?= clang-14
SAN_CXX ?= clang++-14
SAN_JOBS ?= 2
SAN_FLAGS = -DCMAKE_C_COMPILER=$(SAN_CC) -DCMAKE_CXX_COMPILER=$(SAN_CXX) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" $(CMAKE_FLAGS)
ASAN_DIR ?= build-asan
TSAN_DIR ?= build-tsan
# OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0: OpenCV's gPhoto2 backend, probing USB for a camera that is
# not there, leaks libusb's device list from a driver it unloads (no stack to suppress by):
# CameraFrameSource.CameraThatCannotBeOpenedIsNamed.
SAN_ENV = OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tools/lsan.supp
# The binaries that hold TSAN_TESTS (the DDS fuzz targets' replay tests match dds_).
TSAN_TARGETS ?= pointguard app_tests runtime_tests robot_sim_tests fuzz_dds_targets fuzz_dds_command fuzz_dds_joint_state
TSAN_TESTS ?= runtime|Runtime|Dds|dds_|PipelineRealtime|Recorder|Loop|Spsc|PeriodicThread|StopSignal|Clock

asan: deps
	@cmake -S . -B $(ASAN_DIR) $(SAN_FLAGS) -DPOINTGUARD_SANITIZE=address,undefined -DPOINTGUARD_FUZZ=ON >/dev/null
	@cmake --build $(ASAN_DIR) -j $(SAN_JOBS)
	@cd $(ASAN_DIR) && $(SAN_ENV) ctest --output-on-failure -j $(SAN_JOBS) --timeout 1800

tsan: deps
	@cmake -S . -B $(TSAN_DIR) $(SAN_FLAGS) -DPOINTGUARD_SANITIZE=thread >/dev/null
	@cmake --build $(TSAN_DIR) -j $(SAN_JOBS) --target $(TSAN_TARGETS)
	@cd $(TSAN_DIR) && TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$(CURDIR)/tools/tsan.supp" \
	  ctest --output-on-failure -j $(SAN_JOBS) --timeout 1800 -R '$(TSAN_TESTS)'

# libFuzzer on every target (or FUZZ_TARGETS) for FUZZ_SECONDS each or FUZZ_RUNS executions,
# whichever comes first (two at a time), from its seeds into $(ASAN_DIR)/fuzz-corpus/NAME;
# what it finds lands in $(ASAN_DIR)/fuzz-findings/NAME.
FUZZ_SECONDS ?= 60
FUZZ_RUNS ?= -1
FUZZ_PARALLEL ?= 2
FUZZ_TARGETS ?=
fuzz: deps
	@cmake -S . -B $(ASAN_DIR) $(SAN_FLAGS) -DPOINTGUARD_SANITIZE=address,undefined -DPOINTGUARD_FUZZ=ON >/dev/null
	@cmake --build $(ASAN_DIR) -j $(SAN_JOBS) --target $$(ls tests/fuzz/*_fuzz.cpp | sed 's|.*/\(.*\)_fuzz.cpp|fuzz_\1|')
	@FUZZ_RUNS=$(FUZZ_RUNS) bash tools/fuzz.sh $(ASAN_DIR) $(FUZZ_SECONDS) $(FUZZ_PARALLEL) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD_DIR)
