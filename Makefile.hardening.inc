# Hardening targets of the make front door (included by Makefile.studies; docs/HARDENING.md).
#
#   make -f Makefile.studies fuzz [FUZZ_SECONDS=600]   build the libFuzzer targets with clang in build-fuzz
#                                                      and run each for FUZZ_SECONDS on one core
#   make -f Makefile.studies fuzz-regressions          replay the committed crash inputs (fuzz/regressions)
#   make -f Makefile.studies sanitize                  configure build-asan (CMake preset `asan`: ASan +
#                                                      UBSan), build the whole suite, run ctest there
#
# Variables: FUZZ_SECONDS (per fuzzer, default 600), FUZZ_DIR (default build-fuzz), FUZZ_FLAGS (extra
# libFuzzer flags), ASAN_JOBS (build jobs, default 1), ASAN_CTEST_FLAGS (e.g. -LE mpi to exclude a label).
# Needs clang and libclang-rt-14-dev (installed when root and missing).

FUZZ_SECONDS ?= 600
FUZZ_DIR ?= build-fuzz
FUZZ_FLAGS ?=
FUZZ_TARGETS = fuzz_scene fuzz_spec
ASAN_JOBS ?= 1
ASAN_CTEST_FLAGS ?=

.PHONY: fuzz fuzz-build fuzz-regressions sanitize

fuzz-build:
	@command -v clang++ >/dev/null && dpkg-query -W -f='$${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "install ok installed" || { \
	  if [ "$$(id -u)" = "0" ]; then DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-rt-14-dev; \
	  else echo "fuzz: needs clang and libclang-rt-14-dev: sudo apt-get install -y clang libclang-rt-14-dev" >&2; exit 1; fi; }
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) -DRISER_FUZZ=ON -DRISER_BUILD_TESTS=OFF -DRISER_BUILD_BENCH=OFF
	cmake --build $(FUZZ_DIR) -j1 --target $(FUZZ_TARGETS)

# Each fuzzer in turn (one core), starting from the committed seed corpus plus what earlier runs
# found (kept in $(FUZZ_DIR)/corpus). A finding stops the run and leaves $(FUZZ_DIR)/artifacts/*.
fuzz: fuzz-build
	@mkdir -p $(FUZZ_DIR)/artifacts
	@for t in scene spec; do \
	  mkdir -p $(FUZZ_DIR)/corpus/$$t; cp -n fuzz/corpus/$$t/* fuzz/regressions/$$t-* $(FUZZ_DIR)/corpus/$$t/ 2>/dev/null; \
	  echo "fuzz: fuzz_$$t for $(FUZZ_SECONDS) s (log: $(FUZZ_DIR)/fuzz_$$t.log)"; \
	  if ! $(FUZZ_DIR)/fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -dict=fuzz/riser.dict -timeout=120 -rss_limit_mb=2048 \
	      -print_final_stats=1 -artifact_prefix=$(FUZZ_DIR)/artifacts/$$t- $(FUZZ_FLAGS) $(FUZZ_DIR)/corpus/$$t \
	      > $(FUZZ_DIR)/fuzz_$$t.log 2>&1; then \
	    tail -n 40 $(FUZZ_DIR)/fuzz_$$t.log; echo "fuzz: fuzz_$$t found something: $(FUZZ_DIR)/artifacts/$$t-*" >&2; exit 1; fi; \
	  grep -E "^(Done|stat::number_of_executed_units|stat::average_exec_per_sec)" $(FUZZ_DIR)/fuzz_$$t.log; \
	done

fuzz-regressions: fuzz-build
	$(FUZZ_DIR)/fuzz/fuzz_scene fuzz/regressions/scene-*
	$(FUZZ_DIR)/fuzz/fuzz_spec fuzz/regressions/spec-*

sanitize:
	cmake --preset asan
	cmake --build --preset asan -j$(ASAN_JOBS)
	ctest --preset asan $(ASAN_CTEST_FLAGS)
