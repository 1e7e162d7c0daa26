# Thin wrapper: install missing Debian packages, configure a Release build in build/, run.
# Idempotent: packages are checked with dpkg and only missing ones are installed.

PACKAGES := cmake g++ make pkg-config libeigen3-dev coinor-libipopt-dev libsuitesparse-dev \
            nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev libplplot-dev \
            libssl-dev libopenblas0-serial
# Independent cross-checks for tests and benchmarks (never linked): CSDP and SDPA; the
# Cortex-M4F cross-compiler that compile-tests the generated headers for the target.
CHECK_PACKAGES := coinor-csdp sdpa gcc-arm-none-eabi libnewlib-arm-none-eabi

BUILD := build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build demo test bench clean

all: build

deps:
	@missing=""; for p in $(PACKAGES) $(CHECK_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(BUILD)/CMakeCache.txt: CMakeLists.txt | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/hinfdob plant examples/tailsitter_xc.json
	$(BUILD)/hinfdob synth examples/tailsitter_xc.json --out out/tailsitter_xc
	$(BUILD)/hinfdob check out/tailsitter_xc/result.json --write-baseline out/tailsitter_xc_baseline.json
	$(BUILD)/hinfdob check out/tailsitter_xc/result.json --baseline out/tailsitter_xc_baseline.json
	$(BUILD)/hinfdob simulate examples/tailsitter_xc.json --result out/tailsitter_xc/result.json --out out/tailsitter_xc_simulation

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/tests/hinfdob_bench --benchmark_min_time=0.2
	$(BUILD)/tests/hinfdob_highorder_bench

clean:
	rm -rf $(BUILD)
