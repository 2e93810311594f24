# neurodyn: the two commands of the README, and the steps they are made of.
#   make demo   installs what is missing, builds, runs the closed-loop demo (out/demo/)
#   make test   installs what is missing, builds, runs every test and prints CTest's summary
#   make build  builds only (then: source build/devel/setup.bash; rosrun neurodyn ...)

SHELL := /bin/bash
BUILD ?= build
# The devel space lives beside the build folder, not in it: rosrun skips every file under
# <package>/build/, so executables in build/devel would not be found. build/devel/setup.bash is a
# one-line forwarder to it, so the README's `source build/devel/setup.bash` works.
DEVEL ?= $(CURDIR)/devel
JOBS ?= $(shell nproc)
COIL ?= $(abspath ../shared/data/coil-100-31to100)
OUT ?= out
# The ROS tools need Debian's python3 (a pyenv python3 on PATH lacks the ROS modules).
export PATH := /usr/bin:$(PATH)

.PHONY: all deps configure build test demo eval-coil bench bench-core bench-node clean

all: build

deps:
	@bash scripts/install_deps.sh

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release \
	  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
	  -DCATKIN_ENABLE_TESTING=ON -DNEURODYN_COIL_DIR=$(COIL) -DCATKIN_DEVEL_PREFIX=$(DEVEL)

build: configure
	$(MAKE) -C $(BUILD) -j$(JOBS) all
	@mkdir -p $(BUILD)/devel
	@for f in setup.bash setup.sh; do \
	  printf '# forwards to the devel space (see Makefile)\n. "$(DEVEL)/%s"\n' $$f > $(BUILD)/devel/$$f; done

test: build
	$(MAKE) -C $(BUILD) -j$(JOBS) tests
	cd $(BUILD) && ctest --output-on-failure

# The closed-loop demo on the synthetic camera: scripts/demo.sh runs launch/demo.launch on a
# master of its own and drives it with scripts/demo.py (config/demo.yaml); writes $(OUT)/demo/.
# DEMO_ARGS="--no-rviz" leaves out rviz and its captures.
demo: build
	@bash scripts/demo.sh $(DEVEL) $(OUT)/demo $(DEMO_ARGS)

# All five COIL protocols, the figures of the closing note.
eval-coil: build
	@bash scripts/eval_coil.sh $(DEVEL) $(COIL) $(OUT) clean2 clean4 placed clutter pairs
	@MODES=find bash scripts/eval_coil.sh $(DEVEL) $(COIL) $(OUT) placed clutter pairs

# The benchmark report: the core's benchmarks, the node's latency at 3 and 1 iterations per frame,
# both modes on the five COIL protocols and the rendered robot9 and pairs sets, then tables and plots
# in $(OUT)/report/report.md. Figures only, never asserted. About 45 minutes on 2 cores.
bench: bench-core eval-coil eval-sim
	$(MAKE) bench-node BENCH_ARGS="iterations_per_frame:=3" | tee $(OUT)/bench_node_3.txt
	$(MAKE) bench-node BENCH_ARGS="iterations_per_frame:=1" | tee $(OUT)/bench_node_1.txt
	/usr/bin/python3 scripts/bench_report.py $(OUT)

# The core's benchmarks alone: features, iterations against learned views, learning (one core).
bench-core: build
	@mkdir -p $(OUT)
	taskset -c 0 $(DEVEL)/lib/neurodyn/bench_recognizer --benchmark_out=$(OUT)/bench.json \
	  --benchmark_out_format=json

# The nodelet's latency, image message to recognition message, 640 x 480, 30 learned views, 1000
# frames (printed, never asserted). roslaunch gets a master of its own on a port that is free now.
# BENCH_ARGS="iterations_per_frame:=1 frames:=200" changes the launch file's arguments.
bench-node: build
	source $(DEVEL)/setup.bash && port=$$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])') && \
	  ROS_MASTER_URI=http://localhost:$$port roslaunch -p $$port bench/node_latency.launch coil:=$(COIL) $(BENCH_ARGS)

# --- The simulation: rendered datasets and the synthetic camera's frame rate -----------------------
.PHONY: eval-sim bench-sim
# Renders robot9 and pairs into $(OUT)/sim/ and evaluates both (the closing note's figures).
eval-sim: build
	@source $(DEVEL)/setup.bash && set -o pipefail; for p in robot9 pairs; do \
	  $(DEVEL)/lib/neurodyn/render_dataset --protocol $$p --out $(OUT)/sim/$$p || exit 1; \
	  for m in dynamic feedforward; do echo "$$p $$m:"; \
	    $(DEVEL)/lib/neurodyn/evaluate --manifest $(OUT)/sim/$$p/manifest.csv --mode $$m \
	      --out $(OUT)/sim/$$p/results_$$m.csv | tail -1 | tee $(OUT)/sim/$$p/summary_$$m.json || exit 1; done; done

# The synthetic camera's frame rate at 640 x 480 with 5 objects on one core, printed.
bench-sim: build
	taskset -c 1 $(DEVEL)/lib/neurodyn/bench_sim
	taskset -c 1 $(DEVEL)/lib/neurodyn/bench_sim --ids
# ---------------------------------------------------------------------------------------------------

# --- Reliability: fuzzing, sanitizers, soak ---------------------------------------------------------
.PHONY: fuzz fuzz-build
# The fuzz and sanitizer builds live under build/, which rosrun does not search (it skips every file
# under <package>/build/; roslaunch and the tests find their executables through the devel space's
# environment): `rosrun neurodyn evaluate` finds the one of devel/ only (test/cli/test_rosrun_one.sh).
# build/ holds catkin's CATKIN_IGNORE, so package crawlers (catkin_pkg, rospack) skip them too.
FUZZ_BUILD ?= build/fuzz
FUZZ_DEVEL ?= $(CURDIR)/$(FUZZ_BUILD)/devel
FUZZ_TIME ?= 60
FUZZ_TARGETS ?= memory manifest params scenario image
FUZZ_FLAGS := -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all \
  -DEIGEN_MALLOC_ALREADY_ALIGNED=1
# The fuzz targets only, built with clang in their own folders (build and devel apart from BUILD's).
fuzz-build: deps
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=None -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
	  "-DCMAKE_C_FLAGS=$(FUZZ_FLAGS)" "-DCMAKE_CXX_FLAGS=$(FUZZ_FLAGS)" \
	  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
	  -DCATKIN_ENABLE_TESTING=OFF -DNEURODYN_FUZZ=ON -DCATKIN_DEVEL_PREFIX=$(FUZZ_DEVEL)
	$(MAKE) -C $(FUZZ_BUILD) -j$(JOBS) fuzz_targets
# Each target runs FUZZ_TIME seconds from its committed seeds (test/fuzz/<target>/, read only; what
# the fuzzer finds goes to $(FUZZ_BUILD)/corpus/<target>/); the last lines carry cov: and exec counts,
# kept in $(FUZZ_BUILD)/<target>.log. A crash fails the run and leaves crash-* in $(FUZZ_BUILD)/.
fuzz: fuzz-build
	@set -e; for t in $(FUZZ_TARGETS); do mkdir -p $(FUZZ_BUILD)/corpus/$$t; \
	  echo "== fuzz_$$t for $(FUZZ_TIME) s"; \
	  ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  $(FUZZ_DEVEL)/lib/neurodyn/fuzz_$$t -max_total_time=$(FUZZ_TIME) -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/ $(FUZZ_BUILD)/corpus/$$t test/fuzz/$$t \
	    > $(FUZZ_BUILD)/$$t.log 2>&1 || { tail -40 $(FUZZ_BUILD)/$$t.log; exit 1; }; \
	  grep -E '^#[0-9]+.*(DONE|cov:)' $(FUZZ_BUILD)/$$t.log | tail -1; \
	  grep -E 'stat::number_of_executed_units' $(FUZZ_BUILD)/$$t.log; done
# The whole suite (gtests, rostests, command-line tests) under AddressSanitizer and UBSan, in its own
# build and devel folders, through CTest (environment per test: see CMakeLists.txt, NEURODYN_SANITIZE).
.PHONY: test-sanitize
ASAN_BUILD ?= build/sanitize
ASAN_DEVEL ?= $(CURDIR)/$(ASAN_BUILD)/devel
# EIGEN_MALLOC_ALREADY_ALIGNED=1: under AddressSanitizer Eigen switches to its own aligned allocator
# (it stores an offset before each block), while Debian's KDL and ViSP, built without it, export an
# out-of-line Eigen::internal::aligned_malloc that is plain malloc. The dynamic linker binds every
# library's call to one of them, so a block from KDL's malloc was freed by our handmade free (a
# heap-buffer-overflow in Recognizer::step, recognizer_standalone.test). glibc's and ASan's malloc
# both return 16-byte aligned blocks, which is all Eigen needs here (no AVX).
EIGEN_SAN := -DEIGEN_MALLOC_ALREADY_ALIGNED=1
ASAN_FLAGS := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined $(EIGEN_SAN)
test-sanitize: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=$(ASAN_FLAGS)" \
	  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined" \
	  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
	  -DCATKIN_ENABLE_TESTING=ON -DNEURODYN_SANITIZE=ON -DNEURODYN_COIL_DIR=$(COIL) -DCATKIN_DEVEL_PREFIX=$(ASAN_DEVEL)
	$(MAKE) -C $(ASAN_BUILD) -j$(JOBS) all
	$(MAKE) -C $(ASAN_BUILD) -j$(JOBS) tests
	cd $(ASAN_BUILD) && ctest --output-on-failure -E "$(ASAN_EXCLUDE)"
# Left out under the sanitizers: the gaze loop's real-time bound (settled within 8 s of the simulation,
# which runs on the wall clock) cannot hold at ASan's speed (18.8 s measured); make test runs it.
ASAN_EXCLUDE ?= servo_gaze
# The soak run: synthetic camera at 30 fps, recogniser, learn and forget at intervals, for DURATION s;
# one line per WINDOW s (frames, dropped, latency percentiles, RSS) and a summary in $(OUT)/soak.json.
# SOAK_ARGS go to scripts/soak.py (e.g. "--max_labels 4 --warmup 120 --learn_every 20").
.PHONY: soak
DURATION ?= 600
WINDOW ?= 60
SOAK_ARGS ?=
soak: build
	@mkdir -p $(OUT)
	@rm -f $(OUT)/soak.json  # soak.py --check below judges this run's summary only
	source $(DEVEL)/setup.bash && port=$$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])') && \
	  ROS_MASTER_URI=http://localhost:$$port roslaunch -p $$port test/soak/soak.launch \
	    duration:=$(DURATION) window:=$(WINDOW) out:=$(abspath $(OUT))/soak.json soak_args:="$(SOAK_ARGS)"
	source $(DEVEL)/setup.bash && /usr/bin/python3 scripts/soak.py --check $(abspath $(OUT))/soak.json  # roslaunch exits 0 whatever soak.py found
# ---------------------------------------------------------------------------------------------------

clean:
	rm -rf $(BUILD) $(DEVEL)

# --- Evaluation protocols: size (COIL scaled) and the rendered cluttered table (clutter9) ----------
# make eval-coil also measures scaled (dynamic, feed-forward, find); make eval-sim also renders
# clutter9 into $(OUT)/sim/clutter9/ and evaluates it in the three modes.
.PHONY: eval-coil-scaled eval-sim-clutter9
eval-coil: eval-coil-scaled
eval-coil-scaled: build
	@bash scripts/eval_coil.sh $(DEVEL) $(COIL) $(OUT) scaled
	@MODES=find bash scripts/eval_coil.sh $(DEVEL) $(COIL) $(OUT) scaled
eval-sim: eval-sim-clutter9
eval-sim-clutter9: build
	@source $(DEVEL)/setup.bash && set -o pipefail; p=clutter9; \
	  $(DEVEL)/lib/neurodyn/render_dataset --protocol $$p --out $(OUT)/sim/$$p || exit 1; \
	  for m in dynamic feedforward find; do echo "$$p $$m:"; \
	    $(DEVEL)/lib/neurodyn/evaluate --manifest $(OUT)/sim/$$p/manifest.csv --mode $$m \
	      --out $(OUT)/sim/$$p/results_$$m.csv | tail -1 | tee $(OUT)/sim/$$p/summary_$$m.json || exit 1; done
# --- End of the evaluation protocols ---------------------------------------------------------------
# --- Speed: the core's rows on two cores, the node on two cores -------------------------------------
.PHONY: bench-core-cores bench-node-cores
# The rows with a threads argument (features, grid histograms) with both cores allowed.
bench-core-cores: build
	@mkdir -p $(OUT)
	taskset -c 0,1 $(DEVEL)/lib/neurodyn/bench_recognizer --benchmark_filter=threads \
	  --benchmark_out=$(OUT)/bench_cores.json --benchmark_out_format=json
# The nodelet's latency with its manager on cores 0 and 1 and two OpenCV threads.
bench-node-cores: build
	$(MAKE) bench-node BENCH_ARGS="cpus:=0,1 threads:=2 $(BENCH_ARGS)"
# --- End of speed -----------------------------------------------------------------------------------
# --- The table-rectified view and depth -------------------------------------------------------------
.PHONY: eval-table bench-table
# robot9, pairs and clutter9 (TABLE_PROTOCOLS) rendered in both views (camera, table), evaluated, and
# their recognised poses put on the table without height, with the learned height and with depth
# (table_pose_eval); in $(OUT)/table/.
TABLE_PROTOCOLS ?= robot9 pairs clutter9
eval-table: build
	@source $(DEVEL)/setup.bash && set -o pipefail; for v in camera table; do for p in $(TABLE_PROTOCOLS); do d=$(OUT)/table/$$v/$$p; \
	  $(DEVEL)/lib/neurodyn/render_dataset --protocol $$p --view $$v --out $$d > /dev/null || exit 1; \
	  seen=""; [ $$v = table ] && seen="--seen $$d/seen.png"; \
	  echo "$$v $$p evaluate:"; $(DEVEL)/lib/neurodyn/evaluate --manifest $$d/manifest.csv --mode dynamic $$seen \
	    --out $$d/results.csv 2> /dev/null | tail -1 | tee $$d/summary.json || exit 1; \
	  echo "$$v $$p on the table:"; $(DEVEL)/lib/neurodyn/table_pose_eval --dataset $$d --results $$d/results.csv \
	    --out $$d/table_rows.csv | tee $$d/table_summary.json || exit 1; done; done

# The rectification's cost per 640 x 480 frame against a copy and a resize (printed, one core).
bench-table: build
	taskset -c 0 $(DEVEL)/lib/neurodyn/bench_table_view
# --- End of the table-rectified view ----------------------------------------------------------------
# --- The install space -------------------------------------------------------------------------------
.PHONY: install
# make install PREFIX=DIR: libraries, nodelets, tools, launch, config, rviz and urdf into DIR (catkin's
# install space); then `source DIR/setup.bash` is all a robot's computer needs (doc/install.md).
install: build
	@[ -n "$(PREFIX)" ] || { echo "usage: make install PREFIX=DIR (the folder to install into)"; exit 2; }
	cmake -S . -B $(BUILD) -DCMAKE_INSTALL_PREFIX=$(abspath $(PREFIX))
	$(MAKE) -C $(BUILD) -j$(JOBS) install
# --- End of the install space ------------------------------------------------------------------------
