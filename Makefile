# Quick start (fresh Debian 12):  make demo   |   make test
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all setup configure build demo test lint format bench eval clean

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

# The README's accuracy table (needs ../shared/data/horizon-uav-dev).
eval: build
	./$(BUILD)/horizon eval ../shared/data/horizon-uav-dev --out out/eval-default
	./$(BUILD)/horizon eval ../shared/data/horizon-uav-dev --preset paper --out out/eval-paper

clean:
	rm -rf $(BUILD) out
