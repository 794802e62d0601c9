# Fresh-machine entry points: `make demo` and `make test` (see README). Everything builds under .build/.
# ROS 1 on Debian lives in /usr; /usr/bin must come first so that ROS tools use Debian's python3.
SHELL := /bin/bash
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
BUILD := $(ROOT)/.build
WS := $(BUILD)/ws
COLCON_WS := $(BUILD)/colcon_ws
RESULTS := $(BUILD)/test_results
JOBS ?= 2
SOURCE_WS := source $(WS)/devel/setup.bash
CATKIN_MAKE := catkin_make -C $(WS) -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -j$(JOBS)

.PHONY: all setup build test test-core test-ros test-python lint colcon-check benchmark demo evaluate fuzz clean

all: build

setup: $(BUILD)/setup.stamp
$(BUILD)/setup.stamp: tools/setup.sh tools/debian-packages.txt tools/lanelet2-version.txt
	@mkdir -p $(BUILD)
	bash tools/setup.sh
	@touch $@

# The workspaces link back to the repository: markers keep rospack, catkin and colcon out of .build itself.
$(WS)/src/dkff_localization:
	@mkdir -p $(WS)/src
	@touch $(BUILD)/rospack_nosubdirs $(BUILD)/CATKIN_IGNORE $(BUILD)/COLCON_IGNORE
	ln -sfn $(ROOT) $@

build: setup $(WS)/src/dkff_localization
	$(CATKIN_MAKE)

# Every test: linters, gtest + rostest (catkin run_tests), Python tests, and the colcon build of the package.
test: build lint
	@rm -rf $(RESULTS) && mkdir -p $(RESULTS)
	$(CATKIN_MAKE) tests
	$(SOURCE_WS) && $(CATKIN_MAKE) run_tests -j1
	$(SOURCE_WS) && cd $(ROOT) && ROS_HOME=$(BUILD)/ros_home python3 -m pytest -q test/python \
	  --junitxml=$(WS)/build/test_results/dkff_localization/pytest-python.xml
	$(MAKE) --no-print-directory colcon-check
	$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=60
	$(SOURCE_WS) && catkin_test_results --verbose $(WS)/build/test_results

lint: setup $(WS)/src/dkff_localization
	catkin_lint --strict -W1 $(WS)/src/dkff_localization
	@if [ -n "$$(git -C $(ROOT) ls-files '*.py' 2>/dev/null)" ]; then \
	  /usr/bin/python3 -m pyflakes $$(git -C $(ROOT) ls-files '*.py' 'scripts/*' 'nodes/*' | sort -u) ; fi

# The package must also build with colcon (python3-colcon-ros) in a user's workspace.
colcon-check: setup
	@mkdir -p $(COLCON_WS)/src && ln -sfn $(ROOT) $(COLCON_WS)/src/dkff_localization
	cd $(COLCON_WS) && colcon build --event-handlers console_direct- --cmake-args -DCMAKE_BUILD_TYPE=Release \
	  -DCATKIN_ENABLE_TESTING=OFF -DPYTHON_EXECUTABLE=/usr/bin/python3

# Every core benchmark once, then the fusion epochs as the figures in docs/PERFORMANCE.md are read: 15
# repetitions of 0.1 s, the minimum / median / maximum of thread CPU time (the machine's load makes single runs
# jump by 10-40 %; the minimum is the steadier reading).
CORE_BENCHMARK := $(WS)/devel/lib/dkff_localization/dkff_core_benchmark
benchmark: build
	$(CATKIN_MAKE) dkff_core_benchmark
	$(CORE_BENCHMARK) --benchmark_min_time=0.2
	/usr/bin/python3 $(ROOT)/scripts/benchmark_epochs $(CORE_BENCHMARK) --repetitions 15 --min-time 0.1

# A minute of simulated driving on the demo town, headless; summary printed, plots in .build/demo_output.
demo: build
	$(SOURCE_WS) && $(WS)/devel/lib/dkff_localization/run_demo --out $(BUILD)/demo_output $(DEMO_ARGS)

# The batch of docs/EVALUATION.md (paper tables, Fig. 13, Filter 2D/3D on hills, DKFF/EKF): results in
# .build/evaluation, figures in docs/images. EVALUATE_ARGS="--seeds 2 --only tables" for a part.
# Then the realistic drives on real roads (scripts/evaluate_real_roads, results in .build/real_roads);
# REAL_ROADS_ARGS="--quick" for a subset, "--calibration" with the online calibration states.
REAL_ROADS_ARGS ?= --routes 10 --seeds 3
evaluate: build
	$(SOURCE_WS) && cd $(ROOT) && python3 scripts/reproduce_paper --out $(BUILD)/evaluation \
	  --images $(ROOT)/docs/images $(EVALUATE_ARGS)
	$(SOURCE_WS) && cd $(ROOT) && python3 scripts/evaluate_real_roads --out $(BUILD)/real_roads $(REAL_ROADS_ARGS)

# libFuzzer target over the measurement models, the DKFF and the message conversion (test/fuzz, docs/ROBUSTNESS.md):
# clang with ASan and UBSan in its own build dir, FUZZ_SECONDS of fuzzing; the corpus grows in .build/fuzz/corpus,
# a crashing input lands in .build/fuzz/artifacts (reproduce: .build/fuzz/fuzz_measurements <file>).
FUZZ_SECONDS ?= 60
FUZZ := $(BUILD)/fuzz
fuzz: build
	cmake -S $(ROOT)/test/fuzz -B $(FUZZ) -DCMAKE_CXX_COMPILER=clang++ -DDKFF_MSG_INCLUDE_DIR=$(WS)/devel/include
	cmake --build $(FUZZ) -j$(JOBS)
	@mkdir -p $(FUZZ)/corpus $(FUZZ)/artifacts
	@python3 -c 'import random, sys; r = random.Random(1); [open("%s/seed%d" % (sys.argv[1], i), "wb").write(bytes([i]) + \
	  bytes(r.randrange(256) for _ in range(3000))) for i in range(4)]' $(FUZZ)/corpus
	$(FUZZ)/fuzz_measurements -max_total_time=$(FUZZ_SECONDS) -max_len=4096 -len_control=0 -timeout=60 \
	  -artifact_prefix=$(FUZZ)/artifacts/ -print_final_stats=1 $(FUZZ)/corpus 2>&1 | grep -v -e '^#' -e NEW_FUNC ; \
	  exit $${PIPESTATUS[0]}

clean:
	rm -rf $(BUILD)
