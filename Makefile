# Springbok: the user's entry point. See README.md.
#   make demo   install deps, build, run the main job (outputs under out/)
#   make test   install deps, build, run the whole test suite (ctest)
#   make bench  install deps, build, run the speed comparisons (outputs under out/bench/)
PRESET ?= release
BUILD_DIR := build/$(PRESET)
OUT_DIR ?= out
JOBS ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: all deps configure build test demo bench tables clean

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

bench: build
	@mkdir -p $(OUT_DIR)/bench
	$(BUILD_DIR)/bench/model_bench --benchmark_out=$(OUT_DIR)/bench/model_bench.json --benchmark_out_format=json
	@if [ -x $(BUILD_DIR)/bench/sqp_bench ]; then \
	  echo "$(BUILD_DIR)/bench/sqp_bench --json $(OUT_DIR)/bench/sqp_bench.json"; \
	  $(BUILD_DIR)/bench/sqp_bench --json $(OUT_DIR)/bench/sqp_bench.json; fi
	@if [ -x $(BUILD_DIR)/bench/sim_bench ]; then \
	  echo "$(BUILD_DIR)/bench/sim_bench"; $(BUILD_DIR)/bench/sim_bench; fi

# Regenerates the compiled tables under trajectories/generated/ (committed; the
# firmware builds without running this). The landing table takes ~20 min on one core.
tables: build
	@mkdir -p $(OUT_DIR)
	$(BUILD_DIR)/offline_opt/offline_opt landing-table --config config/awesome_leg.yaml --problem config/landing.yaml \
	  --out-dir trajectories/generated --plot $(OUT_DIR)/landing_table.png --json $(OUT_DIR)/landing_table.json \
	  --solver ipopt --commit $$(git rev-parse HEAD)

clean:
	rm -rf build $(OUT_DIR)
