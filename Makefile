# visnav: two commands. `make demo` installs what is missing, builds (Release) and runs the
# default scenario; `make test` builds and runs every test; `make unit` the unit tests only.
BUILD ?= build/release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
VISNAV = $(BUILD)/visnav

# `make test SANITIZE=address,undefined`: the same suite under GCC's sanitizers, in its own build
# folder (the Python module is off: an ASan extension cannot be loaded by an uninstrumented
# python). Any UB report fails its test.
SANITIZE ?=
comma := ,
ifneq ($(SANITIZE),)
BUILD := build/sanitize-$(subst $(comma),-,$(SANITIZE))
SAN_FLAGS = -fsanitize=$(SANITIZE) -fno-sanitize-recover=all -fno-omit-frame-pointer
# `override`: flags given on the command line (CMAKE_FLAGS=...) are kept and these are added.
# The image-mode homing tests take ~25 s in Release and up to ~10 min under ASan on a loaded
# machine, hence the longer per-test timeout.
override CMAKE_FLAGS += -DVISNAV_BUILD_PYTHON=OFF -DVISNAV_BUILD_BENCH=OFF -DVISNAV_TEST_TIMEOUT=2400 \
	"-DCMAKE_CXX_FLAGS=$(SAN_FLAGS)" \
	"-DCMAKE_EXE_LINKER_FLAGS=$(SAN_FLAGS)" "-DCMAKE_SHARED_LINKER_FLAGS=$(SAN_FLAGS)"
# The install test builds an uninstrumented consumer against the instrumented libraries.
CTEST_FLAGS = -LE install
export ASAN_OPTIONS ?= detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS ?= print_stacktrace=1:halt_on_error=1
endif

# `make fuzz`: the libFuzzer harness fuzz/harness.cpp, one per target of fuzz/targets.hpp (clang,
# ASan + UBSan), in build/fuzz, each run for
# FUZZ_RUNS inputs from its seed corpus fuzz/corpus/<name>/ (new inputs go to build/fuzz/corpus,
# crashes to build/fuzz/crashes).
FUZZ_BUILD ?= build/fuzz
FUZZ_RUNS ?= 20000
FUZZERS = calibration pfm image frames_csv scenario ros_map visual_map

.PHONY: all deps configure build demo test unit bench sweeps clean fuzz

all: build

deps:
	@scripts/install-deps

$(BUILD)/build.ninja: CMakeLists.txt
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

configure: deps $(BUILD)/build.ninja

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: configure
	@cmake --build $(BUILD) -j $(JOBS) --target visnav
	@$(VISNAV) run

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) $(CTEST_FLAGS)

# `make unit`: the unit tests only (ctest label `unit`), for the edit-compile-test loop; the
# closed-loop (`scenario`) and `integration` tests run in `make test`.
unit: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -L unit $(CTEST_FLAGS)

bench: build
	@$(VISNAV) bench
	@for b in $(BUILD)/*_bench; do echo "== $$b"; $$b --benchmark_min_time=0.2; done

# `make sweeps`: every system's success rate over its start domain, clean and with the standard
# fault profile, judged on the truth (README's table): SWEEPS/table.md. Hours on two cores;
# `make sweeps SWEEP_FLAGS="--starts 10"` for a quick look, `--shard I/K` across machines (then
# `visnav sweep merge --all DIR... --out DIR`).
SWEEPS ?= sweeps
SWEEP_FLAGS ?=
sweeps: configure
	@cmake --build $(BUILD) -j $(JOBS) --target visnav
	@$(VISNAV) sweep --all --out $(SWEEPS) $(SWEEP_FLAGS)
	@cat $(SWEEPS)/table.md

fuzz: deps
	@command -v clang++-14 >/dev/null || { echo "make fuzz needs clang-14 and libclang-rt-14-dev" \
	  "(sudo apt-get install clang-14 libclang-rt-14-dev)"; exit 1; }
	@cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" \
	  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DVISNAV_FUZZ=ON \
	  -DVISNAV_BUILD_TESTS=OFF -DVISNAV_BUILD_BENCH=OFF -DVISNAV_BUILD_PYTHON=OFF $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZERS))
	@for f in $(FUZZERS); do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$f $(FUZZ_BUILD)/crashes/$$f; \
	  echo "== fuzz_$$f: $(FUZZ_RUNS) runs"; \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=0 OPENCV_LOG_LEVEL=SILENT \
	    $(FUZZ_BUILD)/fuzz_$$f -runs=$(FUZZ_RUNS) -max_len=8192 -rss_limit_mb=2048 -timeout=10 \
	    -artifact_prefix=$(FUZZ_BUILD)/crashes/$$f/ -print_final_stats=1 \
	    $(FUZZ_BUILD)/corpus/$$f fuzz/corpus/$$f 2>&1 | grep -E "^stat::(number_of_executed_units|average_exec_per_sec)|^Done|==ERROR|SUMMARY|Test unit" \
	    || true; \
	  test -z "$$(ls $(FUZZ_BUILD)/crashes/$$f)" || { echo "fuzz_$$f: crashes in $(FUZZ_BUILD)/crashes/$$f"; exit 1; }; \
	done

clean:
	rm -rf $(BUILD)
