# mrsim — the two set-up commands are `make demo` and `make test`; both install
# the Debian packages they need (only when missing), build, and run.
BUILD ?= build
JOBS  ?= $(shell nproc 2>/dev/null || echo 2)
SUDO  := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

# Debian 12 packages the build, the tests, the demo and the plots need.
DEB_PACKAGES := cmake make g++ pkg-config libeigen3-dev nlohmann-json3-dev \
  libgtest-dev libbenchmark-dev libbullet-dev libfcl-dev libassimp-dev \
  libosmesa6-dev liburdfdom-dev libtinyxml-dev libtinyxml2-dev ffmpeg \
  python3-matplotlib libsdformat-dev zlib1g-dev clang libclang-rt-14-dev \
  libfuzzer-14-dev libompl-dev pybind11-dev python3-dev python3-numpy python3-pytest \
  libopenmpi-dev openmpi-bin

.PHONY: all deps configure build test test-asan fuzz demo bench clean mutation coverage

all: build

deps:
	@missing=$$(for p in $(DEB_PACKAGES); do \
	    dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; \
	  done); \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing$$(echo ' '$$missing)"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "make deps: all Debian packages present"; fi

configure: deps
	@[ -f $(BUILD)/CMakeCache.txt ] || cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# AddressSanitizer + UndefinedBehaviorSanitizer: its own build folder, the
# whole suite with leak detection on. -Werror stays out of this build only
# (GCC 12 reports a false maybe-uninitialized in std::function under <regex>
# with the sanitizers). tests/sanitizers/lsan.supp names the third-party leaks.
ASAN_BUILD ?= build-asan
SANITIZER_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
test-asan: deps
	@[ -f $(ASAN_BUILD)/CMakeCache.txt ] || cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DMRSIM_SANITIZE=ON -DMRSIM_WERROR=OFF -DMRSIM_BUILD_BENCH=OFF
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && $(SANITIZER_ENV) ctest --output-on-failure -j $(JOBS) --timeout 1800

# libFuzzer (clang): tests/fuzz/README.md. Each target runs FUZZ_SECONDS with
# its seed corpus (tests/fuzz/corpus/T); new inputs go to $(FUZZ_BUILD)/corpus/T,
# crashes to $(FUZZ_BUILD)/artifacts/.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= world urdf mesh plan cbba visibility
fuzz: deps
	@[ -f $(FUZZ_BUILD)/CMakeCache.txt ] || CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMRSIM_FUZZ=ON -DMRSIM_WERROR=OFF -DMRSIM_BUILD_TESTS=OFF -DMRSIM_BUILD_BENCH=OFF
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))
	@mkdir -p $(FUZZ_BUILD)/artifacts
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$t; \
	  echo "make fuzz: $$t for $(FUZZ_SECONDS) s"; \
	  $(SANITIZER_ENV) ./$(FUZZ_BUILD)/tests/fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -timeout=10 \
	    -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/artifacts/$$t- $(FUZZ_BUILD)/corpus/$$t tests/fuzz/corpus/$$t || exit 1; \
	done

# The main job: the thesis's rendezvous experiment (Sect. 4.4) planned with
# Dec-VMCPSO and driven in Bullet; summary, trajectory, video and snapshots.
demo: build
	./$(BUILD)/mrsim run worlds/rendezvous.world --seed 1 --out out/demo \
	  --video out/demo/rendezvous.mp4 --snapshots 0,5,10,15,19
	@echo "make demo: out/demo/summary.json, trajectory.csv, rendezvous.mp4, snapshot_t*.png"

bench: build
	./$(BUILD)/mrsim_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

# Mutation check (docs/testing.md): every mutant of tools/mutation/mutants.txt
# applied to a copy of the tree in $(MUTATION_DIR), its test target rebuilt
# and run; prints the kill rate and the survivors. MUTANTS=a,b runs only those.
MUTATION_DIR ?= /tmp/mrsim-mutation
mutation: deps
	python3 tools/mutation/mutate.py --work $(MUTATION_DIR) --jobs $(JOBS) \
	  --report $(MUTATION_DIR)/report.txt $(if $(MUTANTS),--only $(MUTANTS))

# Line and branch coverage per module (gcovr): its own instrumented build in
# $(COVERAGE_BUILD), the whole ctest suite, then coverage/summary.txt and
# coverage/index.html there. Not part of `make test`.
COVERAGE_BUILD ?= build-coverage
coverage: deps
	@dpkg-query -W -f='$${Status}' gcovr 2>/dev/null | grep -q 'install ok installed' || \
	  { $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends gcovr; }
	@[ -f $(COVERAGE_BUILD)/CMakeCache.txt ] || cmake -S . -B $(COVERAGE_BUILD) -DCMAKE_BUILD_TYPE=Coverage \
	  -DCMAKE_CXX_FLAGS="-O1 -DNDEBUG --coverage -fprofile-update=atomic" -DCMAKE_EXE_LINKER_FLAGS=--coverage -DMRSIM_BUILD_BENCH=OFF
	cmake --build $(COVERAGE_BUILD) -j $(JOBS)
	find $(COVERAGE_BUILD) -name '*.gcda' -delete
	cd $(COVERAGE_BUILD) && ctest -j $(JOBS) --timeout 3600 --output-on-failure
	mkdir -p $(COVERAGE_BUILD)/coverage
	gcovr -r . --object-directory $(COVERAGE_BUILD) -j $(JOBS) --exclude-unreachable-branches --gcov-ignore-parse-errors \
	  --filter 'planners/' --filter 'sim/' --filter 'render/' --filter 'experiments/' \
	  --json-summary $(COVERAGE_BUILD)/coverage/summary.json \
	  --html-details $(COVERAGE_BUILD)/coverage/index.html
	python3 tools/coverage/modules.py $(COVERAGE_BUILD)/coverage/summary.json | tee $(COVERAGE_BUILD)/coverage/summary.txt

clean:
	rm -rf $(BUILD)
