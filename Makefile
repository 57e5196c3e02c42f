# Quick start (fresh Debian 12):  make demo   |   make test
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all setup configure build demo test lint format bench eval clean san-configure test-sanitize fuzz

all: build

setup:
	bash scripts/setup.sh

configure: setup
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job on its built-in default: render a flight, detect, compare with the truth. Only
# the CLI is built; `make test` and `make bench` build the tests and the benchmarks.
demo: configure
	cmake --build $(BUILD) --target horizon_cli -j $(JOBS)
	./$(BUILD)/horizon demo

# Layout (.clang-format) and function size / cognitive complexity (.clang-tidy) of the sources.
SOURCES = $(shell git ls-files '*.cpp' '*.hpp')
lint: build
	@clang-format --dry-run --Werror $(SOURCES) && echo "lint: clang-format clean ($(words $(SOURCES)) files)"
	@run-clang-tidy -p $(BUILD) -j $(JOBS) -quiet '$(CURDIR)/(src|apps)/.*\.cpp' > $(BUILD)/clang-tidy.log 2>&1 || \
	  { grep -E 'warning:|error:' $(BUILD)/clang-tidy.log | sort -u; exit 1; }
	@echo "lint: clang-format and clang-tidy clean"

format:
	clang-format -i $(SOURCES)

bench: build
	./$(BUILD)/bench/bench_ghld --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# The sanitizer build (build-san/): Clang with AddressSanitizer and UndefinedBehaviorSanitizer,
# any report fatal, and the libFuzzer targets in fuzz/. The Python module is left out (the
# interpreter is not instrumented).
SAN_BUILD ?= build-san
FUZZ_SECONDS ?= 1800
FUZZ_RUNS ?= 1000000
SAN_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 LSAN_OPTIONS=suppressions=$(CURDIR)/fuzz/lsan.supp
san-configure: setup
	cmake -S . -B $(SAN_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHORIZON_FUZZ=ON \
	  -DHORIZON_BUILD_PYTHON=OFF -DHORIZON_BUILD_BENCH=OFF

# The whole test suite under the sanitizers.
test-sanitize: san-configure
	cmake --build $(SAN_BUILD) -j $(JOBS)
	$(SAN_ENV) ctest --test-dir $(SAN_BUILD) --output-on-failure -j $(JOBS)

# Every fuzz target from its seed corpus, to FUZZ_RUNS executions or FUZZ_SECONDS seconds each.
fuzz: san-configure
	cmake --build $(SAN_BUILD) --target fuzz_targets -j $(JOBS)
	$(SAN_ENV) bash scripts/fuzz.sh $(SAN_BUILD) $(FUZZ_SECONDS) $(FUZZ_RUNS)

# The README's accuracy table (needs ../shared/data/horizon-uav-dev).
eval: build
	./$(BUILD)/horizon eval ../shared/data/horizon-uav-dev --out out/eval-default
	./$(BUILD)/horizon eval ../shared/data/horizon-uav-dev --preset paper --out out/eval-paper

clean:
	rm -rf $(BUILD) out
