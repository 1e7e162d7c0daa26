# Thin wrapper: install missing Debian packages, configure a Release build in build/, run.
# Idempotent: packages are checked with dpkg and only missing ones are installed.

PACKAGES := cmake g++ make pkg-config libeigen3-dev coinor-libipopt-dev \
            nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev libplplot-dev \
            libssl-dev liblapack-dev libopenblas0-serial libjs-dygraphs
# Independent cross-checks for tests and benchmarks (never linked): CSDP and SDPA; the
# Cortex-M4F cross-compiler that compile-tests the generated headers for the target;
# headless Chromium, in which the tests open the report pages.
CHECK_PACKAGES := coinor-csdp sdpa gcc-arm-none-eabi libnewlib-arm-none-eabi chromium-headless-shell

BUILD := build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build demo test bench fuzz sanitize clean

# make fuzz: the libFuzzer harnesses of tests/fuzz/ (clang, ASan + UBSan), each
# for FUZZ_SECONDS, from its regression corpus; a finding stops with its input
# in build-fuzz/findings/ (add it to tests/fuzz/corpus/<harness>/ once fixed).
FUZZ_SECONDS ?= 60
FUZZ_HARNESSES := spec sdpa baseline result grid ulog
FUZZ_BUILD := build-fuzz
# make sanitize: the whole test suite with ASan + UBSan, in Debug (Eigen's and the
# library's assertions on) at -O1 (ASan's advice; -O0 Eigen makes the SDPLIB and
# high-order tests 30x slower).
SANITIZE_BUILD := build-sanitize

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
	$(BUILD)/hinfdob robust out/tailsitter_xc/result.json --out out/tailsitter_xc_robust
	@# a second aircraft, written in s with a fractional delay and makeweight weights (docs/your-aircraft.md)
	$(BUILD)/hinfdob plant examples/quadrotor_vx.json
	$(BUILD)/hinfdob synth examples/quadrotor_vx.json --out out/quadrotor_vx
	$(BUILD)/hinfdob simulate examples/quadrotor_vx.json --result out/quadrotor_vx/result.json --out out/quadrotor_vx_simulation

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/tests/hinfdob_bench --benchmark_min_time=0.2
	$(BUILD)/tests/hinfdob_highorder_bench
	$(BUILD)/tests/hinfdob_identify_bench

fuzz: deps
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
	  -DCMAKE_CXX_COMPILER=clang++ -DHINFDOB_FUZZ=ON
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_HARNESSES))
	@mkdir -p $(FUZZ_BUILD)/findings
	@for h in $(FUZZ_HARNESSES); do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$h; \
	  echo "fuzz_$$h: $(FUZZ_SECONDS) s"; \
	  $(FUZZ_BUILD)/tests/fuzz_$$h -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 \
	    -max_len=65536 -print_final_stats=1 -artifact_prefix=$(FUZZ_BUILD)/findings/$$h- \
	    $(FUZZ_BUILD)/corpus/$$h tests/fuzz/corpus/$$h 2>$(FUZZ_BUILD)/fuzz_$$h.log \
	    || { tail -40 $(FUZZ_BUILD)/fuzz_$$h.log; exit 1; }; \
	  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" $(FUZZ_BUILD)/fuzz_$$h.log; \
	done

sanitize: deps
	cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" -DHINFDOB_SANITIZE=ON
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)
	cd $(SANITIZE_BUILD) && UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) $(FUZZ_BUILD) $(SANITIZE_BUILD)
