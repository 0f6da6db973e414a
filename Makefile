# The two commands of the README: `make demo` and `make test`. Both set up first (idempotent);
# the demo builds only the binary it runs, the tests and benchmarks build everything.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)

PREFIX ?= /usr/local

.PHONY: setup demo test bench install package clean

setup:
	BUILD_DIR=$(BUILD_DIR) scripts/setup

demo:
	BUILD_DIR=$(BUILD_DIR) scripts/setup mvfusion
	$(BUILD_DIR)/mvfusion demo --out demo_out

test: setup
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

bench: setup
	$(BUILD_DIR)/benchmarks/synth_benchmark --json $(BUILD_DIR)/synth_benchmark.json
	$(BUILD_DIR)/benchmarks/pose_benchmark --json $(BUILD_DIR)/pose_benchmark.json
	$(BUILD_DIR)/benchmarks/dense_benchmark --seeds 2 --json $(BUILD_DIR)/dense_benchmark.json
	$(BUILD_DIR)/benchmarks/primitive_benchmark --seeds 5 --json $(BUILD_DIR)/primitive_benchmark.json
	$(BUILD_DIR)/benchmarks/object_benchmark --seeds 5 --json $(BUILD_DIR)/object_benchmark.json
	$(BUILD_DIR)/benchmarks/e2e_benchmark --frames 60,120,500,1000 --room-frames 100 --sizes 640x480,1280x720 --json $(BUILD_DIR)/e2e_benchmark.json
	$(BUILD_DIR)/benchmarks/import_benchmark --json $(BUILD_DIR)/import_benchmark.json
	$(BUILD_DIR)/benchmarks/render_benchmark

# docs/install.md: the binary, the Python module, the libraries and the CMake package under PREFIX;
# the two Debian packages (mvfusion, libmvfusion-dev) in BUILD_DIR.
install: setup
	cmake --install $(BUILD_DIR) --prefix $(PREFIX)

package: setup
	cd $(BUILD_DIR) && cpack

clean:
	rm -rf $(BUILD_DIR) demo_out
