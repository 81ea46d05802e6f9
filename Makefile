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
            libtomlplusplus-dev libomp-dev gnuplot-nox libtiff-dev zlib1g-dev \
            pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib \
            libx11-dev xvfb xauth libgl1-mesa-dri libopenmpi-dev openmpi-bin

# Only `make fuzz` needs these (clang's libFuzzer); `make test` and `make demo` do not.
FUZZ_PACKAGES := clang-14 libclang-rt-14-dev
FUZZ_BUILD   ?= build-fuzz
FUZZ_SECONDS ?= 300

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps fuzz-deps configure build test test-asan demo bench fuzz clean paraview-test

all: build

# $(call install_missing,PACKAGE LIST): apt-get install those not installed yet.
define install_missing
	@missing=""; for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "deps: all $(words $(1)) packages present"; fi
endef

deps:
	$(call install_missing,$(PACKAGES))

fuzz-deps:
	$(call install_missing,$(FUZZ_PACKAGES))

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The benches are compiled too (not run: that is `make bench`): they are outside the default
# build, and an API change once broke bench_dem unnoticed.
test: build
	bash bench/check_size.sh
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900
	cmake --build $(BUILD) -j $(JOBS) --target benchmarks
	$(MAKE) --no-print-directory test-asan

# Fast geometry unit tests under AddressSanitizer + UBSan (no heavy dependencies).
test-asan: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRAINS_SANITIZE=ON -DGRAINS_WITH_HEAVY=OFF
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ctest --output-on-failure -j $(JOBS) -LE slow --timeout 900

# docs/output.md's ParaView route (docs/paraview_shapes.py in a Programmable Filter) checked
# in Debian's ParaView 5.11; not part of `make test` (ParaView is large). python3-paraview
# conflicts with python3-vtk9, which libvtk9-dev (the build's VTK) depends on: installing it
# removes the build's VTK. So only `paraview` is installed; python3-paraview is downloaded
# (apt-get download) and unpacked into $(BUILD)/paraview, whose modules the check puts first
# on sys.path (tests/render/paraview_check.py).
PARAVIEW_PACKAGES := paraview
paraview-test: configure
	$(call install_missing,$(PARAVIEW_PACKAGES))
	cmake --build $(BUILD) -j $(JOBS) --target grains test_render
	@if [ ! -x $(BUILD)/paraview/usr/bin/pvpython ]; then \
	  rm -rf $(BUILD)/paraview-deb && mkdir -p $(BUILD)/paraview-deb && \
	  cd $(BUILD)/paraview-deb && apt-get download -qq python3-paraview && \
	  dpkg-deb -x python3-paraview_*.deb ../paraview && cd .. && rm -rf paraview-deb; fi
	$(BUILD)/bin/test_render --gtest_filter='ParaViewRoute.*'

demo: build
	@bash data/demo/run.sh $(BUILD)/bin/grains $(BUILD)/demo

bench: build
	cmake --build $(BUILD) -j $(JOBS) --target benchmarks
	@bash bench/run.sh $(BUILD)

# libFuzzer over every reader of user files (scan formats, library JSON, pairs JSONL, scene TOML), with
# the properties of tests/support/reader_fuzz.h and scene_fuzz.h, FUZZ_SECONDS per reader (default 300).
# Crashes and the inputs that cause them land in $(FUZZ_BUILD)/findings; the corpora grow in
# $(FUZZ_BUILD)/corpus and are reused by the next run.
fuzz: deps fuzz-deps
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRAINS_FUZZ=ON -DGRAINS_BUILD_TESTS=OFF
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_scan fuzz_library fuzz_pairs fuzz_scene
	@mkdir -p $(FUZZ_BUILD)/findings
	@for t in scan library pairs scene; do \
	  echo "fuzz_$$t: $(FUZZ_SECONDS) s"; \
	  GRAINS_FUZZ_SEEDS=$(FUZZ_BUILD)/corpus/$$t $(FUZZ_BUILD)/bin/fuzz_$$t $(FUZZ_BUILD)/corpus/$$t \
	    -max_total_time=$(FUZZ_SECONDS) -timeout=30 -rss_limit_mb=4096 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/findings/$$t- > $(FUZZ_BUILD)/findings/$$t.log 2>&1; rc=$$?; \
	  grep -v '^\[pcl' $(FUZZ_BUILD)/findings/$$t.log | tail -n 15; \
	  [ $$rc = 0 ] || { echo "fuzz_$$t failed: $(FUZZ_BUILD)/findings/$$t.log"; exit 1; }; \
	done

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD)
