# Thin wrapper: the real build is CMake. Two commands matter on a fresh Debian 12 machine:
#   make demo   install what is missing, build (Release), run the whole chain on bundled data
#   make test   install what is missing, build, run the test suite
BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=

# Debian 12 packages the project builds, tests, plots and benchmarks with.
PACKAGES := build-essential cmake pkg-config libeigen3-dev libceres-dev coinor-libipopt-dev \
            libpcl-dev libcgal-dev libcli11-dev libgtest-dev nlohmann-json3-dev \
            libtomlplusplus-dev libomp-dev gnuplot-nox libtiff-dev zlib1g-dev

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps configure build test test-asan demo bench clean

all: build

deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "deps: all $(words $(PACKAGES)) packages present"; fi

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The benches are compiled too (not run: that is `make bench`): they are outside the default
# build, and an API change once broke bench_dem unnoticed.
test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900
	cmake --build $(BUILD) -j $(JOBS) --target benchmarks
	$(MAKE) --no-print-directory test-asan

# Fast geometry unit tests under AddressSanitizer + UBSan (no heavy dependencies).
test-asan: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRAINS_SANITIZE=ON -DGRAINS_WITH_HEAVY=OFF
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ctest --output-on-failure -j $(JOBS) -LE slow --timeout 900

demo: build
	@bash data/demo/run.sh $(BUILD)/bin/grains $(BUILD)/demo

bench: build
	cmake --build $(BUILD) -j $(JOBS) --target benchmarks
	@bash bench/run.sh $(BUILD)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
