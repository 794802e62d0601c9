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
CATKIN_MAKE := catkin_make -C $(WS) -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 \
  -DDKFF_PYDEPS_DIR=$(BUILD)/pydeps -j$(JOBS)

.PHONY: all setup link-ws build test side-builds colcon-build fuzz-build fuzz-run test-quick test-multihost test-soak test-core test-ros test-python lint colcon-check install-check benchmark demo evaluate fuzz clean

all: build

setup: $(BUILD)/setup.stamp
$(BUILD)/setup.stamp: tools/setup.sh tools/debian-packages.txt tools/lanelet2-version.txt
	@mkdir -p $(BUILD)
	bash tools/setup.sh
	@touch $@

# A workspace's src/dkff_localization is a directory of links to the repository's top-level entries (all but
# .build, .git and stray in-source build folders), never a link to the repository itself: a link back to a tree
# that contains the workspace makes `find -L` (rosrun) loop and see every executable several times. Refreshed on
# every build (new entries linked, links to removed ones dropped). The markers keep the crawlers out of .build.
define link_package
	@if [ -L $(1) ]; then rm $(1); fi
	@mkdir -p $(1)
	@touch $(BUILD)/rospack_nosubdirs $(BUILD)/CATKIN_IGNORE $(BUILD)/COLCON_IGNORE
	@find $(1) -maxdepth 1 -type l ! -exec test -e {} \; -delete
	@for e in $$(ls -A $(ROOT) | grep -vxE '\.build|\.git|build|devel|install|log'); do \
	  ln -sfn $(ROOT)/$$e $(1)/$$e; done
endef

# docs/NODE.md's input-type and parameter tables from the parameter schema (src/ros/param_tables.cpp,
# src/ros/input_registry.cpp); test/python/test_param_schema.py fails when they disagree.
.PHONY: param-docs
param-docs: build
	$(SOURCE_WS) && rosrun dkff_localization dkff_param_schema --update $(ROOT)/docs/NODE.md

link-ws:
	$(call link_package,$(WS)/src/dkff_localization)

build: setup link-ws
	$(CATKIN_MAKE)

# Every test: linters, gtest + rostest (catkin run_tests), Python tests, the 2 min soak, the colcon build of the
# package, the install check and the fuzzer. The rostests, the Python tests and the soak mostly wait on the clock
# (simulators and bags at real time or 4x, each with a master of its own on a free port): they run side by side
# (TEST_PARALLEL=0: one after the other), and the CPU-bound colcon and fuzzer builds run at nice 19 beside them.
# Logs of the background parts: $(RESULTS)/side-builds.log, pytest.log, soak.log (printed when they end). Then
# the colcon and install checks, and the fuzzer at nice 19 beside them (it needs one core; they mostly wait for
# a demo at real time).
TEST_PARALLEL ?= 1
PYTEST := cd $(ROOT) && ROS_HOME=$(BUILD)/ros_home python3 -m pytest -q test/python \
  --junitxml=$(WS)/build/test_results/dkff_localization/pytest-python.xml
# The 2 min soak (test/soak) runs beside the rostests too, its result outside the package's results folder
# (run_tests cleans that one when it starts).
SOAK := ROS_HOME=$(BUILD)/ros_home rostest --results-base-dir $(WS)/build/test_results/soak dkff_localization \
  robustness_soak.test
test: build lint
	@rm -rf $(RESULTS) && mkdir -p $(RESULTS) && rm -rf $(WS)/build/test_results/soak
	$(CATKIN_MAKE) tests
	@echo "make test: colcon and fuzzer builds at nice 19 in the background ($(RESULTS)/side-builds.log)"; \
	nice -n 19 $(MAKE) --no-print-directory side-builds > $(RESULTS)/side-builds.log 2>&1 & side=$$!; \
	status=0; $(SOURCE_WS) || exit 1; \
	if [ "$(TEST_PARALLEL)" = 1 ]; then echo "make test: Python tests and the soak beside the rostests" \
	  "($(RESULTS)/pytest.log, $(RESULTS)/soak.log)"; \
	  ( $(PYTEST) ) > $(RESULTS)/pytest.log 2>&1 & py=$$!; ( $(SOAK) ) > $(RESULTS)/soak.log 2>&1 & sk=$$!; fi; \
	$(CATKIN_MAKE) run_tests -j1 || status=1; \
	if [ "$(TEST_PARALLEL)" = 1 ]; then wait $$py || status=1; cat $(RESULTS)/pytest.log; \
	  wait $$sk || status=1; cat $(RESULTS)/soak.log; \
	elif [ $$status = 0 ]; then ( $(PYTEST) ) || status=1; ( $(SOAK) ) || status=1; fi; \
	wait $$side || { echo "make test: the background builds failed:"; tail -n 40 $(RESULTS)/side-builds.log; \
	  status=1; }; \
	exit $$status
	@echo "make test: 60 s of fuzzing at nice 19 beside the colcon and install checks ($(RESULTS)/fuzz.log)"; \
	nice -n 19 $(MAKE) --no-print-directory fuzz-run FUZZ_SECONDS=60 > $(RESULTS)/fuzz.log 2>&1 & fz=$$!; \
	status=0; { $(MAKE) --no-print-directory colcon-check && $(MAKE) --no-print-directory install-check; } || status=1; \
	wait $$fz || status=1; cat $(RESULTS)/fuzz.log; exit $$status
	$(SOURCE_WS) && catkin_test_results --verbose $(WS)/build/test_results

# The builds that `make test` overlaps with its rostests (each is up to date afterwards, so colcon-check and
# fuzz only check).
side-builds: colcon-build fuzz-build

# For iterating: the same linters, gtests, rostests and Python tests without the 2 min robustness_soak, the colcon
# build, the install check and the fuzzer (CI runs `make test`).
QUICK_ROSTESTS := $(patsubst $(ROOT)/test/ros/%,run_tests_dkff_localization_rostest_test_ros_%,\
  $(sort $(wildcard $(ROOT)/test/ros/*.test)))
test-quick: build lint
	@rm -rf $(RESULTS) && mkdir -p $(RESULTS) && rm -rf $(WS)/build/test_results
	$(CATKIN_MAKE) tests
	$(SOURCE_WS) && $(CATKIN_MAKE) -j1 run_tests_dkff_localization_gtest $(QUICK_ROSTESTS)
	$(SOURCE_WS) && cd $(ROOT) && ROS_HOME=$(BUILD)/ros_home python3 -m pytest -q test/python \
	  --junitxml=$(WS)/build/test_results/dkff_localization/pytest-python.xml
	$(SOURCE_WS) && catkin_test_results --verbose $(WS)/build/test_results

# The multi-host tests that are not yet reliable enough for CI (docs/ROBUSTNESS.md, guarantees 21 and 22):
# the link cut (2 of 5 live runs passed at load 17-19: rate kept and never confidently wrong, but fusion back
# after 2.0-3.0 s, waiting for the GPS connection's TCP retransmission; docs/ROBUSTNESS.md guarantee 21) and delay/loss
# (1.14-1.26x of the nominal RMSE against the 1.2x bound, depending on the machine's load). As root.
test-multihost: build
	$(SOURCE_WS) && rostest dkff_localization multihost_link_cut.test && \
	  rostest dkff_localization multihost_delay_loss.test

# The 2 min soak alone (make test runs it beside the rostests; docs/ROBUSTNESS.md, Soak).
test-soak: build
	$(SOURCE_WS) && rostest dkff_localization robustness_soak.test

lint: setup link-ws
	catkin_lint --strict -W1 $(WS)/src/dkff_localization
	@if [ -n "$$(git -C $(ROOT) ls-files '*.py' 2>/dev/null)" ]; then \
	  /usr/bin/python3 -m pyflakes $$(git -C $(ROOT) ls-files '*.py' 'scripts/*' 'nodes/*' | sort -u) ; fi

# The install space without the source tree: catkin_make install into .build/ws/install, then
# tools/check_install.sh runs it from a copy in /tmp (demo, evaluate, a rostest; README "Installation").
install-check: build
	$(CATKIN_MAKE) install
	bash $(ROOT)/tools/check_install.sh $(WS)/install $(BUILD)/pydeps

# The package must also build with colcon (python3-colcon-ros) in a user's workspace; its install space then
# answers --help for every executable from a copy in /tmp (tools/check_install.sh, help mode).
colcon-check: colcon-build
	bash $(ROOT)/tools/check_install.sh $(COLCON_WS)/install $(BUILD)/pydeps help

colcon-build: setup
	$(call link_package,$(COLCON_WS)/src/dkff_localization)
	cd $(COLCON_WS) && colcon build --event-handlers console_direct- --cmake-args -DCMAKE_BUILD_TYPE=Release \
	  -DCATKIN_ENABLE_TESTING=OFF -DPYTHON_EXECUTABLE=/usr/bin/python3 -DDKFF_PYDEPS_DIR=$(BUILD)/pydeps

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
	$(MAKE) --no-print-directory fuzz-build
	$(MAKE) --no-print-directory fuzz-run

fuzz-run:
	@mkdir -p $(FUZZ)/corpus $(FUZZ)/artifacts
	@python3 -c 'import random, sys; r = random.Random(1); [open("%s/seed%d" % (sys.argv[1], i), "wb").write(bytes([i]) + \
	  bytes(r.randrange(256) for _ in range(3000))) for i in range(4)]' $(FUZZ)/corpus
	$(FUZZ)/fuzz_measurements -max_total_time=$(FUZZ_SECONDS) -max_len=4096 -len_control=0 -timeout=60 \
	  -artifact_prefix=$(FUZZ)/artifacts/ -print_final_stats=1 $(FUZZ)/corpus 2>&1 | grep -v -e '^#' -e NEW_FUNC ; \
	  exit $${PIPESTATUS[0]}

# Needs the message headers of `make build` (not a prerequisite: `make test` runs it beside catkin run_tests).
fuzz-build:
	cmake -S $(ROOT)/test/fuzz -B $(FUZZ) -DCMAKE_CXX_COMPILER=clang++ -DDKFF_MSG_INCLUDE_DIR=$(WS)/devel/include
	cmake --build $(FUZZ) -j$(JOBS)

clean:
	rm -rf $(BUILD)
