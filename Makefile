# Thin wrapper over CMake presets. `make demo` and `make test` work on a fresh Debian machine.
JOBS ?= $(shell nproc)
PREFIX ?= /usr/local
BURROW := build/release/bin/burrow

.PHONY: all deps build debug asan test test-asan build-arm64 test-arm64 fuzz demo bench docs format clean install

all: build

deps:
	@scripts/bootstrap

build: deps
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS)

debug: deps
	@cmake --preset debug >/dev/null
	@cmake --build --preset debug -j $(JOBS)

asan: deps
	@cmake --preset asan >/dev/null
	@cmake --build --preset asan -j $(JOBS)

test: build
	@ctest --preset release -j $(JOBS)

test-asan: asan
	@ctest --preset asan -j $(JOBS)

# The arm64 (aarch64) cross build, its tests under qemu-user, then the same jobs through the
# x86-64 and the arm64 CLI, whose results must be the same bits (docs/arm64.md). Installs the
# cross compiler, qemu and the arm64 libraries when missing (scripts/bootstrap --arm64).
build-arm64: deps
	@scripts/bootstrap --arm64
	@cmake --preset arm64 >/dev/null
	@cmake --build --preset arm64 -j $(JOBS)

test-arm64: build build-arm64
	@ctest --preset arm64 -j $(JOBS)
	@scripts/compare-arm64

# libFuzzer targets (clang): each runs FUZZ_SECONDS seconds (see scripts/fuzz, docs/reliability.md).
FUZZ_SECONDS ?= 60
fuzz: deps
	@cmake --preset fuzz >/dev/null
	@cmake --build --preset fuzz -j $(JOBS)
	@FUZZ_SECONDS=$(FUZZ_SECONDS) scripts/fuzz $(FUZZ_TARGETS)

# The library's API reference from the headers' /// comments (Debian's doxygen, docs/Doxyfile):
# build/docs/html/index.html. A doxygen warning fails it.
docs: deps
	@doxygen docs/Doxyfile
	@echo "docs: build/docs/html/index.html"

demo: build
	@$(BURROW) explore --out out/demo

bench: build
	@mkdir -p out
	$(BURROW) bench access --json --markdown out/bench-access.md > out/bench-access.json
	$(BURROW) bench terrain --repeats 5 --json --markdown out/bench-terrain.md > out/bench-terrain.json
	build/release/bin/burrow_microbench --benchmark_out=out/microbench.json

install: build
	@cmake --install build/release --prefix $(PREFIX)

format:
	@find src apps tests bench -name '*.h' -o -name '*.cc' | xargs clang-format -i

clean:
	@rm -rf build out
