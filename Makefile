# Springbok: the user's entry point. See README.md.
#   make demo   install deps, build, run the main job (outputs under out/)
#   make test   install deps, build, run the whole test suite (ctest)
#   make bench  install deps, build, run the speed comparisons and the cyclic runs (outputs
#               under out/bench/), then write docs/figures.md from them (`make figures`: only that)
#   make fuzz   the fuzz targets under libFuzzer (clang, ASan + UBSan), FUZZ_SECONDS each
#               (default 60), new inputs under build/fuzz/corpus/ (docs/testing.md)
#   make firmware-arm64 / test-arm64 / package / package-arm64: the leg computer
#               (README "Run on the leg computer", docs/deploy.md)
PRESET ?= release
BUILD_DIR := build/$(PRESET)
OUT_DIR ?= out
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# No "Entering directory" lines from the build's own make (cmake --build) or from ours.
MAKEFLAGS += --no-print-directory

.PHONY: all deps configure build test demo bench figures tables clean fuzz
.PHONY: deps-arm64 firmware-native firmware-arm64 test-arm64 package package-arm64 check-package

all: build

deps:
	sh scripts/install-deps.sh

configure: deps
	cmake --preset $(PRESET)

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

test: build
	ctest --preset $(PRESET)

demo: build
	@mkdir -p $(OUT_DIR)
	$(BUILD_DIR)/offline_opt/offline_opt impact-map --config config/awesome_leg.yaml \
	  --out $(OUT_DIR)/impact_map.csv --plot $(OUT_DIR)/impact_map.png
	@mkdir -p $(OUT_DIR)/drop_sweep
	$(BUILD_DIR)/sim/leg_sim drop-sweep --config config/awesome_leg.yaml --out-dir $(OUT_DIR)/drop_sweep
	$(BUILD_DIR)/sim/leg_sim drop --config config/awesome_leg.yaml --height 0.3716 --landing optimized \
	  --json $(OUT_DIR)/drop_optimized.json --plot $(OUT_DIR)/drop_optimized.png > /dev/null
	$(BUILD_DIR)/sim/leg_sim drop --config config/awesome_leg.yaml --height 0.3716 --landing baseline \
	  --json $(OUT_DIR)/drop_baseline.json --plot $(OUT_DIR)/drop_baseline.png > /dev/null
	@python3 scripts/landing_summary.py $(OUT_DIR)/drop_optimized.json $(OUT_DIR)/drop_baseline.json
	@echo "demo: wrote $(OUT_DIR)/impact_map.{csv,png} (paper Fig. 5), $(OUT_DIR)/drop_sweep/ (paper Figs. 6-7),"
	@echo "      $(OUT_DIR)/drop_{optimized,baseline}.{json,png} (landing at 2.7 m/s: optimised vs baseline)"
	@mkdir -p $(OUT_DIR)/takeoff
	$(BUILD_DIR)/offline_opt/offline_opt takeoff --config config/awesome_leg.yaml --problem config/takeoff.yaml \
	  --out $(OUT_DIR)/takeoff --json $(OUT_DIR)/takeoff/takeoff.json
	$(BUILD_DIR)/sim/leg_sim replay --config config/awesome_leg.yaml --table max_height --check \
	  --json $(OUT_DIR)/takeoff/replay.json > /dev/null
	@python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); print("replay max_height: apex tip %.4f m, planned %.4f m (%+.2f %%), stance slips %d" % \
	  (r["apex_tip_height_m"], r["planned_apex_tip_height_m"], 100 * r["apex_error_fraction"], r["stance_slips"]))' $(OUT_DIR)/takeoff/replay.json
	@echo "demo: wrote $(OUT_DIR)/takeoff/ (the highest take-off by our SQP, coarse and refined: takeoff.png is paper"
	@echo "      Fig. 9; replay.json: the shipped max_height table played on the simulated leg, apex against the plan)"
	@mkdir -p $(OUT_DIR)/cyclic
	$(BUILD_DIR)/sim/leg_sim cyclic --config config/awesome_leg.yaml --jumps 15 --compare \
	  --json $(OUT_DIR)/cyclic/cyclic.json --csv $(OUT_DIR)/cyclic/jumps.csv --plot $(OUT_DIR)/cyclic/fig11_regen.png \
	  --log-dir $(OUT_DIR)/cyclic
	@echo "demo: wrote $(OUT_DIR)/cyclic/ (15 cyclic jumps, executive in the loop: cyclic.json, jumps.csv, paper Fig. 11"
	@echo "      as fig11_regen.png, and each run's simulator and executive logs cyclic_*_{sim,executive}.csv)"

# The figures of docs/figures.md: each benchmark's JSON and printed report (.txt) under
# out/bench/, the 15-jump cyclic comparison and the 200-run campaign (BENCH_CAMPAIGN_RUNS;
# the campaign takes a few minutes of one core).
BENCH_CAMPAIGN_RUNS ?= 200
bench: build
	@mkdir -p $(OUT_DIR)/bench
	$(BUILD_DIR)/bench/model_bench --benchmark_out=$(OUT_DIR)/bench/model_bench.json --benchmark_out_format=json \
	  --benchmark_color=false > $(OUT_DIR)/bench/model_bench.txt && cat $(OUT_DIR)/bench/model_bench.txt
	@if [ -x $(BUILD_DIR)/bench/sqp_bench ]; then \
	  echo "$(BUILD_DIR)/bench/sqp_bench --json $(OUT_DIR)/bench/sqp_bench.json"; \
	  $(BUILD_DIR)/bench/sqp_bench --json $(OUT_DIR)/bench/sqp_bench.json > $(OUT_DIR)/bench/sqp_bench.txt && \
	  cat $(OUT_DIR)/bench/sqp_bench.txt; fi
	@if [ -x $(BUILD_DIR)/bench/sim_bench ]; then \
	  echo "$(BUILD_DIR)/bench/sim_bench config"; $(BUILD_DIR)/bench/sim_bench config --json $(OUT_DIR)/bench/sim_bench.json > $(OUT_DIR)/bench/sim_bench.txt && \
	  cat $(OUT_DIR)/bench/sim_bench.txt; fi
	@if [ -x $(BUILD_DIR)/bench/executive_bench ]; then \
	  echo "$(BUILD_DIR)/bench/executive_bench"; $(BUILD_DIR)/bench/executive_bench \
	    --benchmark_out=$(OUT_DIR)/bench/executive_bench.json --benchmark_out_format=json; fi
	$(BUILD_DIR)/sim/leg_sim cyclic --config config/awesome_leg.yaml --jumps 15 --compare --quiet \
	  --json $(OUT_DIR)/bench/cyclic.json
	$(BUILD_DIR)/sim/leg_sim campaign --config config/awesome_leg.yaml --runs $(BENCH_CAMPAIGN_RUNS) --jumps 5 \
	  --seed 1 --quiet --timing --json $(OUT_DIR)/bench/campaign.json
	@$(MAKE) figures

# docs/figures.md from the outputs under out/bench/ and the compiled tables (no runs).
figures:
	python3 scripts/bench_figures.py --bench-dir $(OUT_DIR)/bench --tables trajectories/generated --out docs/figures.md

# Regenerates the compiled tables under trajectories/generated/ (committed; the
# firmware builds without running this).
tables: build
	$(MAKE) landing-table
	$(MAKE) thrust-tables

# The landing table (docs/landing.md) by our SQP, ~2 min on one core (`--solver ipopt`
# for comparison: ~15 min). Its provenance records HEAD, with "-dirty" when model/,
# offline_opt/, cli/ or the two config files have uncommitted changes.
.PHONY: landing-table
landing-table:
	@mkdir -p $(OUT_DIR)
	$(BUILD_DIR)/offline_opt/offline_opt landing-table --config config/awesome_leg.yaml --problem config/landing.yaml \
	  --out-dir $(TABLE_DIR) --plot $(OUT_DIR)/landing_table.png --json $(OUT_DIR)/landing_table.json \
	  --solver sqp

# The thrust tables (docs/takeoff.md): the highest jump, then the family of jumps from
# 0.10 m up to it in 0.05 m steps (least battery energy for each), $(JOBS) at a time,
# then the index of every table. Deterministic: the same commit, the same bytes
# (docs/takeoff.md).
# The highest jump: coarse problem and the refined 1 kHz re-solve (stance step 1 ms,
# flight step free within 10 %, the flight re-sampled at 1 kHz by the table writer) by
# our SQP (Riccati backend); the family: both by Ipopt (our SQP fails on most heights),
# up to 1 cm below the highest jump (scripts/plot_takeoff_family.py). A solution violating a row by more than 1e-6 is
# refused, no table written. docs/takeoff.md; each table's provenance names the
# solvers. The generating commit is read once, so that every table of a run names it.
# TABLE_DIR: where they (and the landing table) are written (a scratch directory to check them before they
# replace the committed ones). "-dirty" is appended when the sources or inputs that make
# the tables have uncommitted changes (as the landing table's provenance does).
TABLES_DIRTY := $(shell test -z "$$(git status --porcelain --untracked-files=normal -- model offline_opt cli \
	  config/awesome_leg.yaml config/takeoff.yaml scripts/plot_takeoff_family.py Makefile 2>/dev/null)" || echo -dirty)
TABLES_COMMIT := $(shell git rev-parse HEAD)$(TABLES_DIRTY)
TABLE_DIR ?= trajectories/generated
TAKEOFF = $(BUILD_DIR)/offline_opt/offline_opt takeoff --config config/awesome_leg.yaml --problem config/takeoff.yaml \
	  --quiet --commit $(TABLES_COMMIT) --table-dir $(TABLE_DIR)
.PHONY: thrust-tables
thrust-tables:
	@mkdir -p $(OUT_DIR)/takeoff/max_height
	$(TAKEOFF) --solver sqp --out $(OUT_DIR)/takeoff/max_height \
	  --json $(OUT_DIR)/takeoff/max_height/summary.json --table max_height
	@# The family is made anew: a member of an older, higher maximum must not stay indexed.
	rm -f $(TABLE_DIR)/thrust_apex_*.cpp
	python3 scripts/plot_takeoff_family.py heights $(OUT_DIR)/takeoff/max_height/summary.json 0.10 0.05 | \
	  xargs -P $(JOBS) -I{} sh -c 'mkdir -p $(OUT_DIR)/takeoff/apex_{} && $(TAKEOFF) --solver ipopt --apex-tip-height $$(echo {} | tr p .) \
	    --out $(OUT_DIR)/takeoff/apex_{} --json $(OUT_DIR)/takeoff/apex_{}/summary.json --table apex_{}'
	$(BUILD_DIR)/offline_opt/offline_opt thrust-index --table-dir $(TABLE_DIR)

# The leg computer: firmware-only trees (SPRINGBOK_FIRMWARE_ONLY: model, trajectories,
# estimation, fsm, firmware_app and their tests; no optimiser, simulator, MuJoCo, Ipopt),
# amd64 in build/deploy-native, arm64 cross-built in build/arm64 (its tests run under
# qemu-aarch64-static and compare their results with the amd64 tree's byte for byte).
# Not part of `make test`: see docs/deploy.md for why and for the measured times.
DEPLOY_NATIVE_DIR := build/deploy-native
ARM64_DIR := build/arm64
FIRMWARE_CMAKE_ARGS := -DCMAKE_BUILD_TYPE=Release -DSPRINGBOK_FIRMWARE_ONLY=ON -DSPRINGBOK_BUILD_BENCH=OFF \
  $(if $(shell command -v ccache),-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

deps-arm64:
	sh scripts/install-deps.sh arm64

firmware-native: deps-arm64
	cmake -S . -B $(DEPLOY_NATIVE_DIR) $(FIRMWARE_CMAKE_ARGS)
	cmake --build $(DEPLOY_NATIVE_DIR) -j $(JOBS)

firmware-arm64: deps-arm64
	cmake -S . -B $(ARM64_DIR) --toolchain cmake/toolchains/aarch64-linux-gnu.cmake $(FIRMWARE_CMAKE_ARGS) \
	  -DSPRINGBOK_NATIVE_BUILD_DIR=$(CURDIR)/$(DEPLOY_NATIVE_DIR)
	cmake --build $(ARM64_DIR) -j $(JOBS) --target firmware_app
	file $(ARM64_DIR)/firmware_app/firmware_app

# The replay check records its run against the full amd64 tree's leg_sim (build/$(PRESET),
# from `make build`); without it the check is not registered.
test-arm64: firmware-native firmware-arm64
	cmake $(ARM64_DIR) -DSPRINGBOK_AMD64_SIM_BUILD_DIR=$(if $(wildcard $(BUILD_DIR)/sim/leg_sim),$(CURDIR)/$(BUILD_DIR))
	cmake --build $(ARM64_DIR) -j $(JOBS)
	ctest --test-dir $(ARM64_DIR) --output-on-failure -j $(JOBS) --timeout 900

# springbok-firmware_VERSION_ARCH.deb in <tree>/packages/ (CPack's DEB generator), its
# contents listed, and lintian's verdict where lintian is installed.
package: firmware-native
	cd $(DEPLOY_NATIVE_DIR) && cpack -G DEB
	@$(MAKE) --no-print-directory check-package DEB=$(DEPLOY_NATIVE_DIR)/packages/springbok-firmware_*_amd64.deb

package-arm64: firmware-arm64
	cd $(ARM64_DIR) && DEB_HOST_ARCH=arm64 cpack -G DEB
	@$(MAKE) --no-print-directory check-package DEB=$(ARM64_DIR)/packages/springbok-firmware_*_arm64.deb

check-package:
	dpkg-deb --info $(DEB)
	dpkg-deb --contents $(DEB)
	@if command -v lintian >/dev/null; then echo "lintian $(DEB)"; lintian --fail-on error,warning $(DEB); \
	else echo "lintian not installed: package not checked (sh scripts/install-deps.sh arm64)"; fi

# libFuzzer needs clang: a firmware-only tree of its own (the fuzzed code is the leg
# computer's), instrumented for coverage; each target starts from the committed corpus
# (read-only) and writes what it finds into its working corpus.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := config mit_codec socketcand_framer candump log_replay
fuzz: deps
	cmake -S . -B build/fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DSPRINGBOK_FIRMWARE_ONLY=ON -DSPRINGBOK_BUILD_BENCH=OFF -DSPRINGBOK_LIBFUZZER=ON \
	  "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" \
	  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined"
	cmake --build build/fuzz -j $(JOBS) --target $(addsuffix _fuzz,$(FUZZ_TARGETS))
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p build/fuzz/corpus/$$t; \
	  extra=; [ $$t = config ] && extra=config; \
	  echo "fuzz $$t: $(FUZZ_SECONDS) s"; \
	  build/fuzz/tests/fuzz/$${t}_fuzz -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 \
	    build/fuzz/corpus/$$t tests/fuzz/corpus/$$t $$extra || exit 1; \
	done

clean:
	rm -rf build $(OUT_DIR)
