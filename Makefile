# Cone-crusher soft sensor - top-level build.
#
#   make            library build/libcrusher.a and CLI build/crusher
#   make run        the main job (see README)
#   make test       build and run the CMocka suite (installs CMocka if root)
#   make check      cppcheck, clang-tidy, no-heap symbol check, sanitizer tests
#   make figures    SVG figures into docs/figures/
#   make bench      benchmarks (not tests)
#   make firmware   Cortex-M7 (double) and Cortex-M4F (float) cross builds
#   make qemu       instructions per tick on those cores under QEMU
#   make frontier   the tick's time-dependent error-cost frontier (an hour)
#   make install    headers, libraries, pkg-config and CMake files (PREFIX,
#                   DESTDIR; docs/integration.md); make uninstall
#   make install-test  clients built against a staged install (tests/install)
#   make fuzz       libFuzzer harnesses, FUZZ_TIME seconds each (clang)
#   make stress     10^4 random scenes in parallel processes (a benchmark)
#   make soak       10^6 ticks of the reference scene (a benchmark, ~45 min)
#   make memcheck   valgrind memcheck over the test suite (slow)
#
# Variables: CC (gcc or clang), FLOAT=1 (real_t = float), FW=1 (the
# firmware capacities, CM_FIRMWARE), BUILD (build dir).

CC      ?= cc
FLOAT   ?= 0
BUILD   ?= build
OPT     ?= -O2 -g
SAN     ?=

WARN     := -std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wvla -Werror
CPPFLAGS := -Ifirmware_model -Ihal -Itools -D_POSIX_C_SOURCE=200809L
ifeq ($(FLOAT),1)
CPPFLAGS += -DCM_USE_FLOAT
endif
ifeq ($(FW),1)
CPPFLAGS += -DCM_FIRMWARE
endif
CFLAGS   := $(OPT) $(WARN) $(SAN) $(EXTRA_CFLAGS)
LDFLAGS  := $(SAN)
LDLIBS   := -lm

LIB_SRC  := $(wildcard firmware_model/*.c)
HAL_SRC  := $(wildcard hal/host/*.c)
TOOL_SRC := $(filter-out tools/main.c,$(wildcard tools/*.c))
TEST_SRC := $(wildcard tests/test_*.c)
MOCK_SRC := $(wildcard tests/mocks/*.c)

OBJ      := $(BUILD)/obj
LIB_OBJ  := $(LIB_SRC:%.c=$(OBJ)/%.o)
HAL_OBJ  := $(HAL_SRC:%.c=$(OBJ)/%.o)
TOOL_OBJ := $(TOOL_SRC:%.c=$(OBJ)/%.o)
LIB      := $(BUILD)/libcrusher.a
TOOLLIB  := $(BUILD)/libcrushertools.a
CLI      := $(BUILD)/crusher
TESTS    := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)

STAMP    := $(BUILD)/.flags
FLAGLINE := $(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS)

.PHONY: all run test check romcheck figures bench frontier clean cmocka run-tests \
        lint tidy cppcheck heapcheck sanitize firmware arm-tools \
        qemu qemu-images qemu-tools fuzz fuzz-build fuzz-runtime stress \
        soak memcheck fwlib pkgfiles install uninstall install-test \
        accuracy-ref accuracy-ref-extrap FORCE

all: $(LIB) $(CLI)

# Rebuild everything when compiler or flags change (e.g. CC=clang, FLOAT=1).
$(STAMP): FORCE
	@mkdir -p $(BUILD)
	@echo '$(FLAGLINE)' | cmp -s - $@ || echo '$(FLAGLINE)' > $@

$(OBJ)/%.o: %.c $(STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -MMD -MP -c $< -o $@

$(LIB): $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(TOOLLIB): $(TOOL_OBJ) $(HAL_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(CLI): $(OBJ)/tools/main.o $(TOOLLIB) $(LIB)
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)

# ---- tests -------------------------------------------------------------
CMOCKA_CFLAGS = $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS   = $(shell pkg-config --libs cmocka 2>/dev/null)

cmocka:
	@if ! pkg-config --exists cmocka 2>/dev/null; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "CMocka not found: installing libcmocka-dev with apt-get"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
	      apt-get install -y -qq libcmocka-dev pkg-config >/dev/null || exit 1; \
	  else \
	    echo "CMocka not found. Install it with: sudo apt-get install -y libcmocka-dev pkg-config"; \
	    exit 1; \
	  fi; \
	fi

$(BUILD)/tests/%: tests/%.c $(wildcard tests/*.h) $(TOOLLIB) $(LIB) $(STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Itests $(CMOCKA_CFLAGS) $(CFLAGS) -o $@ $< \
	  $(TOOLLIB) $(LIB) $(CMOCKA_LIBS) $(LDFLAGS) $(LDLIBS)

# The loaded-model library (config.h CM_FULL_ORDER 0) at the firmware
# capacity, with this build's precision and flags: test_rom_only links
# against it alone, and romcheck checks its symbols.  The test's fixture
# comes from the full build's CLI: an 8 x 4 model and the per-tick outputs
# of `run --rom-init` with it, which the loaded-model build must repeat.
ROMONLY     := $(BUILD)/romonly
ROMONLY_OBJ := $(LIB_SRC:firmware_model/%.c=$(ROMONLY)/%.o)
ROMONLY_LIB := $(ROMONLY)/libcrusher-romonly.a
ROMONLY_DEF := -DCM_FIRMWARE -DCM_FULL_ORDER=0
ROM_FIX     := --set nx=8 --set ny=4 --set t_end=2
$(ROMONLY)/%.o: firmware_model/%.c $(STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ROMONLY_DEF) $(CFLAGS) -MMD -MP -c $< -o $@
$(ROMONLY_LIB): $(ROMONLY_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^
$(BUILD)/rom/rom_only.rom $(BUILD)/rom/rom_only.csv &: $(CLI)
	@mkdir -p $(BUILD)/rom
	$(CLI) rom build $(ROM_FIX) --strokes 3 --fine 16x8 -o $(BUILD)/rom/rom_only.rom > /dev/null
	$(CLI) run $(ROM_FIX) --rom $(BUILD)/rom/rom_only.rom --rom-init \
	  --csv $(BUILD)/rom/rom_only.csv > /dev/null
$(BUILD)/tests/test_rom_only: tests/test_rom_only.c tests/test_util.h $(ROMONLY_LIB) \
                              $(BUILD)/rom/rom_only.rom $(BUILD)/rom/rom_only.csv
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ROMONLY_DEF) -Itests $(CMOCKA_CFLAGS) $(CFLAGS) -o $@ $< \
	  $(ROMONLY_LIB) $(CMOCKA_LIBS) $(LDFLAGS) $(LDLIBS)

# The tick loop is tested against a mocked HAL, substituted at link time
# for the port (no tools library, so the host port is never pulled in).
$(BUILD)/tests/test_tick_loop: tests/test_tick_loop.c $(MOCK_SRC) $(LIB) $(STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) -Itests $(CMOCKA_CFLAGS) $(CFLAGS) -o $@ $< $(MOCK_SRC) \
	  $(LIB) $(CMOCKA_LIBS) $(LDFLAGS) $(LDLIBS)

run-tests: $(TESTS) $(CLI)
	@fail=0; for t in $(TESTS); do \
	  echo "== $$t"; \
	  ( cd $(BUILD) && CM_BUILD=. $(CURDIR)/$$t ) || fail=1; \
	done; \
	if [ $$fail -ne 0 ]; then echo "TESTS FAILED"; exit 1; fi; \
	echo "ALL TEST PROGRAMS PASSED ($(words $(TESTS)) programs)"

test: cmocka
	@$(MAKE) --no-print-directory run-tests

# ---- static analysis and sanitizers -------------------------------------
ANALYSED := $(LIB_SRC) $(HAL_SRC) $(TOOL_SRC) tools/main.c

check: cmocka
	@$(MAKE) --no-print-directory cppcheck tidy heapcheck romcheck sanitize
	@echo "CHECK PASSED"

# $(call need_tool,COMMAND,PACKAGES[,APT-GET OPTIONS])
define need_tool
	@command -v $(1) >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(3) $(2) >/dev/null; \
	  else echo "$(1) not found: sudo apt-get install -y $(3) $(2)"; exit 1; fi; }
endef

cppcheck:
	$(call need_tool,cppcheck,cppcheck)
	cppcheck --quiet --error-exitcode=1 --std=c11 --inline-suppr \
	  --enable=warning,performance,portability \
	  --suppress=missingIncludeSystem -Ifirmware_model -Ihal -Itools \
	  $(ANALYSED)

tidy:
	$(call need_tool,clang-tidy,clang-tidy)
	clang-tidy --quiet $(ANALYSED) -- $(CPPFLAGS) -std=c11

# The loaded-model library (config.h CM_FULL_ORDER 0) builds without a
# warning at the firmware capacity, and no object of it calls the flow's
# band LU (cm_gbtrf_tau; the 1D solver keeps its tridiagonal one) or the
# full-order assembly: the full-order solver is really left out.
romcheck: $(ROMONLY_OBJ)
	@bad=$$(nm -u $(ROMONLY_OBJ) | grep -E 'cm_gbtrf_tau|cm__assemble|cm__solve_step' || true); \
	if [ -n "$$bad" ]; then echo "the loaded-model build calls the full solver:"; echo "$$bad"; exit 1; fi; \
	echo "romcheck: the loaded-model library ($(words $(LIB_SRC)) objects) calls no full-order solver"

# No heap in the firmware: no allocator symbol in its objects, no alloca.
heapcheck: $(LIB_OBJ)
	@bad=$$(nm -u $(LIB_OBJ) | grep -wE 'malloc|calloc|realloc|free|alloca' || true); \
	if [ -n "$$bad" ]; then echo "heap symbols referenced:"; echo "$$bad"; exit 1; fi; \
	if grep -nE '\balloca[[:space:]]*\(|__builtin_alloca' firmware_model/*.[ch] hal/*.h; then \
	  echo "alloca in firmware source"; exit 1; fi; \
	echo "heapcheck: no allocator referenced by $(words $(LIB_OBJ)) firmware objects"

sanitize:
	@$(MAKE) --no-print-directory BUILD=build/asan OPT="-O1 -g -fno-omit-frame-pointer" \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all" run-tests

# ---- fuzzing (docs/reliability.md) ---------------------------------------
# libFuzzer harnesses in tests/fuzz/, one per entry point: the scene parser
# and key registry, the trace reader, the init-and-step API (firmware
# capacity, -DCM_FIRMWARE).  Each runs FUZZ_TIME seconds from the seeds in
# tests/fuzz/corpus/<name>/ plus what earlier runs kept in
# build/fuzz/corpus/<name>/; a finding is written to build/fuzz/ and fails
# the target.  Needs clang with libFuzzer's runtime (libclang-rt-N-dev on
# Debian, installed with apt-get when root).
FUZZ_TIME ?= 60
FUZZ_CC   ?= clang
FUZZ      := build/fuzz
FUZZ_NAMES := scene trace step rom
FUZZ_SAN  := -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
FUZZ_LINK := -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
# The step harness leaves out UBSan's pointer-overflow, alignment and null
# checks: they triple the cost of the element kernels, and ASan already
# catches any access outside an object (docs/reliability.md).
FUZZ_FAST := -fno-sanitize=pointer-overflow,alignment,null
FUZZ_SUB   = $(MAKE) --no-print-directory CC=$(FUZZ_CC) OPT="-O2 -g"

fuzz: fuzz-build
	@fail=0; for h in $(FUZZ_NAMES); do \
	  mkdir -p $(FUZZ)/corpus/$$h; \
	  echo "== fuzz_$$h: $(FUZZ_TIME) s"; \
	  ml=4096; [ $$h = rom ] && ml=16384; \
	  ( cd $(FUZZ) && ./fuzz_$$h -max_total_time=$(FUZZ_TIME) -timeout=10 \
	      -rss_limit_mb=2048 -max_len=$$ml -print_final_stats=1 \
	      -artifact_prefix=$$h- corpus/$$h $(CURDIR)/tests/fuzz/corpus/$$h \
	      > fuzz_$$h.log 2>&1 ) || fail=1; \
	  grep -E '^(Done|stat::number_of_executed_units|stat::average_exec_per_sec)' \
	    $(FUZZ)/fuzz_$$h.log | tr '\n' ' '; \
	  echo "corpus $$(ls $(FUZZ)/corpus/$$h | wc -l) files"; \
	  grep -E 'ERROR|fuzz_[a-z]+: |SUMMARY|Test unit written' $(FUZZ)/fuzz_$$h.log || true; \
	done; \
	if [ $$fail -ne 0 ]; then echo "FUZZ FOUND A FAILURE (logs in $(FUZZ)/)"; exit 1; fi; \
	echo "FUZZ PASSED ($(words $(FUZZ_NAMES)) harnesses, $(FUZZ_TIME) s each)"

fuzz-runtime:
	$(call need_tool,$(FUZZ_CC),clang)
	@mkdir -p $(FUZZ)
	@printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n);\nint LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' > $(FUZZ)/probe.c
	@$(FUZZ_CC) $(FUZZ_LINK) $(FUZZ)/probe.c -o $(FUZZ)/probe 2>/dev/null || { \
	  v=$$($(FUZZ_CC) -dumpversion | cut -d. -f1); \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "libFuzzer runtime not found: installing libclang-rt-$$v-dev with apt-get"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
	      libclang-rt-$$v-dev >/dev/null || DEBIAN_FRONTEND=noninteractive \
	      apt-get install -y -qq libclang-rt-dev >/dev/null || exit 1; \
	    $(FUZZ_CC) $(FUZZ_LINK) $(FUZZ)/probe.c -o $(FUZZ)/probe || exit 1; \
	  else echo "libFuzzer runtime not found: sudo apt-get install -y libclang-rt-$$v-dev"; exit 1; fi; }

fuzz-build: fuzz-runtime
	@$(FUZZ_SUB) SAN="$(FUZZ_SAN)" BUILD=$(FUZZ)/host \
	  $(FUZZ)/host/libcrusher.a $(FUZZ)/host/libcrushertools.a
	@$(FUZZ_SUB) SAN="$(FUZZ_SAN) $(FUZZ_FAST)" BUILD=$(FUZZ)/fw \
	  EXTRA_CFLAGS=-DCM_FIRMWARE $(FUZZ)/fw/libcrusher.a
	$(FUZZ_CC) $(CPPFLAGS) $(OPT) $(WARN) $(FUZZ_LINK) -o $(FUZZ)/fuzz_scene \
	  tests/fuzz/fuzz_scene.c $(FUZZ)/host/libcrushertools.a $(FUZZ)/host/libcrusher.a $(LDLIBS)
	$(FUZZ_CC) $(CPPFLAGS) $(OPT) $(WARN) $(FUZZ_LINK) -o $(FUZZ)/fuzz_trace \
	  tests/fuzz/fuzz_trace.c $(FUZZ)/host/libcrushertools.a $(FUZZ)/host/libcrusher.a $(LDLIBS)
	$(FUZZ_CC) $(CPPFLAGS) -DCM_FIRMWARE $(OPT) $(WARN) $(FUZZ_LINK) $(FUZZ_FAST) -o $(FUZZ)/fuzz_step \
	  tests/fuzz/fuzz_step.c $(FUZZ)/fw/libcrusher.a $(LDLIBS)
	$(FUZZ_CC) $(CPPFLAGS) -DCM_FIRMWARE $(OPT) $(WARN) $(FUZZ_LINK) -o $(FUZZ)/fuzz_rom \
	  tests/fuzz/fuzz_rom.c $(FUZZ)/fw/libcrusher.a $(LDLIBS)

# valgrind memcheck over the test suite (docs/reliability.md): the tests
# built without sanitizers into build/memcheck, each program run under
# memcheck; any error or leak fails.  Slow (tens of minutes).
VALGRIND := valgrind --tool=memcheck --error-exitcode=99 --leak-check=full \
            --errors-for-leak-kinds=definite,indirect --quiet
memcheck: cmocka
	$(call need_tool,valgrind,valgrind)
	@$(MAKE) --no-print-directory BUILD=build/memcheck OPT="-O1 -g" \
	  build/memcheck/crusher $(TESTS:$(BUILD)/%=build/memcheck/%)
	@fail=0; for t in $(TESTS:$(BUILD)/%=build/memcheck/%); do \
	  echo "== memcheck $$t"; \
	  ( cd build/memcheck && CM_BUILD=. $(VALGRIND) $(CURDIR)/$$t > /dev/null ) || fail=1; \
	done; \
	if [ $$fail -ne 0 ]; then echo "MEMCHECK FAILED"; exit 1; fi; \
	echo "MEMCHECK PASSED ($(words $(TESTS)) programs)"

# ---- products ------------------------------------------------------------
# The grading run goes on the second core while the first prints; its line
# follows.  Each runs the reduced tick (docs/rom.md "The reduced tick by
# default"): the first `make run` after a build trains both scenes' models
# at the host's 48 x 32 (about 40 s each, side by side) into the cache
# build/rom-cache; a later one reads them back.
ROM_CACHE := $(BUILD)/rom-cache
run: $(CLI)
	@mkdir -p $(BUILD)
	@CRUSHER_ROM_CACHE=$(ROM_CACHE) $(CLI) run docs/scenes/reference.ini \
	  --set feed=rosin_rammler 2>/dev/null | grep '^M_2 product grading' \
	  > $(BUILD)/run_grading.txt & \
	CRUSHER_ROM_CACHE=$(ROM_CACHE) $(CLI) run docs/scenes/reference.ini; \
	rc=$$?; wait; cat $(BUILD)/run_grading.txt; exit $$rc

# 1D figures, the reference run's figures 17-22, the sweeps of figures 23
# and 24, a steady field plot (docs/cli.md) and the 2D solver's Pareto plot
# of error against cost (docs/performance.md).  A minute or two.
# The firmware's mesh (docs/results.md's sweep tables), and the issue's
# sloped scene of docs/reference.md (its pinned top corners).
FW_MESH := --set nx=12 --set ny=8
SLOPED  := --set theta_deg=60.8 --set h_out=0.285 --set alpha_deg=3.8 \
  --set beta_deg=5.6 --set eps=0.36 --set ph=0.564
figures: $(CLI)
	@mkdir -p docs/figures
	$(CLI) figures docs/figures
	$(CLI) run docs/scenes/reference.ini --set rom=off --svg docs/figures
	$(CLI) sweep R 0.25,0.5,1,2,4 docs/scenes/reference.ini $(FW_MESH) \
	  --svg docs/figures/fig23_sweep_R.svg --json
	$(CLI) sweep ph_high 1.0,1.1,1.2,1.3,1.4 docs/scenes/reference.ini $(FW_MESH) \
	  --svg docs/figures/fig24_sweep_ph_high.svg --json
	$(CLI) steady --svg docs/figures/steady_field.svg
	$(CLI) steady $(SLOPED) --svg docs/figures/steady_field_sloped.svg
	@mkdir -p $(BUILD)/rom
	$(CLI) rom build docs/scenes/reference.ini -o $(BUILD)/rom/figures.rom > /dev/null
	$(CLI) rom compare docs/scenes/reference.ini --set t_end=20 \
	  --rom $(BUILD)/rom/figures.rom --svg docs/figures/rom_q_out.svg
	$(CLI) bench flow2d --meshes 8x2,12x3,16x4,24x6,32x8,48x12,64x16 \
	  --repeats 3 --svg docs/figures/pareto_flow2d.svg > /dev/null

# Benchmarks, not tests (docs/performance.md): tick cost, 1D solvers, the
# stress test and the 2D error-against-cost table (several minutes).
bench: $(CLI)
	$(CLI) bench
	$(CLI) stress
	$(CLI) bench flow2d

# The tick's time-dependent error-cost frontier (issue 7, docs/performance.md):
# every candidate of docs/frontier_candidates.txt through five scenes, the
# reference run included (about an hour on 2 cores), instructions per tick
# under QEMU, the table on stdout and the Pareto plot.  Resumes where it
# stopped (build/frontier/json).
frontier: $(CLI)
	@$(MAKE) --no-print-directory BUILD=build/f32 FLOAT=1 build/f32/crusher
	tools/frontier.sh -j 2 docs/frontier_candidates.txt build/frontier
	cp build/frontier/pareto_tick.svg docs/figures/pareto_tick.svg
# Accuracy over the typical ranges against the Taylor-Hood reference run
# (issue 21, docs/reference.md "The time-dependent reference"): the first
# REF_N typical scenes (even seeds), the shipped run against `crusher
# refrun` on TH REF_MESH with REF_SUB size sub-steps, REF_J scenes at a
# time; the references are kept in REF_DIR and reused, so REF_CAND (e.g.
# "nx=48 ny=16") compares a candidate at the cost of its own runs.
# About 30 s per scene at 30x6 on one core.
REF_N    ?= 100
REF_J    ?= 2
REF_MESH ?= 30x6
REF_SUB  ?= 2
REF_DIR  ?= build/accuracy_ref
REF_CAND ?=
accuracy-ref: $(CLI)
	@mkdir -p $(REF_DIR)/json
	seq 0 2 $$((2 * $(REF_N) - 2)) | xargs -P $(REF_J) -n 1 \
	  tools/accuracy_ref.sh -m $(REF_MESH) -k $(REF_SUB) -d $(REF_DIR)/json \
	  -s "$(REF_CAND)" $(CLI) | sort -n > $(REF_DIR)/lines.txt
	tools/accuracy_ref_summary.sh $(REF_DIR)/lines.txt

# The same scenes against the converged estimate: TH 60 x 12 references
# too (about 1 min a scene on one core, kept in REF_DIR/json60), then the
# extrapolation TH60 + (TH60 - TH30)/(2^REF_ORDER - 1) of
# tools/accuracy_ref_extrap.py (REF_ORDER 1: 2 TH60 - TH30; the steady
# solves measured 0.82 at the median, docs/reference.md).
REF_ORDER ?= 1
accuracy-ref-extrap: accuracy-ref
	@mkdir -p $(REF_DIR)/json60
	seq 0 2 $$((2 * $(REF_N) - 2)) | xargs -P $(REF_J) -n 1 \
	  tools/accuracy_ref.sh -m 60x12 -k $(REF_SUB) -d $(REF_DIR)/json60 \
	  -s "nx=12 ny=8" $(CLI) > /dev/null
	python3 tools/accuracy_ref_extrap.py $(REF_DIR)/lines.txt $(REF_DIR)/json \
	  $(REF_DIR)/json60 --order $(REF_ORDER)

# Scene-level stress (docs/reliability.md): STRESS_N random scenes (even
# seeds over issue 8's typical ranges, odd seeds over their edges), each
# `crusher stress --scene-seed K` in its own process, STRESS_J at a time
# (xargs -P); a process that dies is recorded as class "crashed".  Then
# the outcome tables and figure.  STRESS_SET="nx=12 ny=8" runs every scene
# on the firmware's mesh (~0.2 s a scene; the host's 48 x 32 ~6 s).
STRESS_N   ?= 10000
STRESS_J   ?= 2
STRESS_DIR ?= build/stress
STRESS_SET ?=
stress: $(CLI)
	@mkdir -p $(STRESS_DIR)
	@echo "stress: $(STRESS_N) scenes, $(STRESS_J) at a time -> $(STRESS_DIR)/scenes.jsonl"
	@start=$$(date +%s); \
	seq 0 $$(($(STRESS_N) - 1)) | STRESS_SET="$(STRESS_SET)" xargs -P $(STRESS_J) -n 10 \
	  sh tools/stress_scene.sh $(CLI) \
	  | cat > $(STRESS_DIR)/scenes.jsonl; \
	echo "stress: $$(wc -l < $(STRESS_DIR)/scenes.jsonl) lines in $$(( $$(date +%s) - start )) s wall"
	$(CLI) stress --summary $(STRESS_DIR)/scenes.jsonl \
	  --svg $(STRESS_DIR)/stress_outcomes.svg | tee $(STRESS_DIR)/summary.md

# Soak (docs/reliability.md): SOAK_TICKS ticks of the reference scene,
# checked every tick and every stroke, on the firmware's 12 x 8 (the soak
# is the firmware's long run; the host's 48 x 32 would take 10x longer);
# 10^6 ticks took about 45 min of CPU (2.7 ms per checked tick).
SOAK_TICKS ?= 1000000
SOAK_DIR   ?= build/soak
soak: $(CLI)
	@mkdir -p $(SOAK_DIR)
	$(CLI) soak docs/scenes/reference.ini $(FW_MESH) --ticks $(SOAK_TICKS) \
	  --svg $(SOAK_DIR)/soak_drift.svg --json > $(SOAK_DIR)/soak.json
	@cat $(SOAK_DIR)/soak.json

# ---- Cortex-M cross build ----------------------------------------------
# The library and the example firmware (firmware_model/example/) for a
# Cortex-M7 with the double-precision FPU and a Cortex-M4F in float; sizes
# from arm-none-eabi-size, the worst stack of the tick path from GCC's
# call-graph info (tools/stack_depth.awk).  See docs/firmware.md.
ARM_CC    ?= arm-none-eabi-gcc
ARM_FLAGS := -std=c11 -O2 -ffunction-sections -fdata-sections \
             -fstack-usage -fcallgraph-info=su \
             -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wvla -Werror \
             -DCM_FIRMWARE -Ifirmware_model -Ihal
FW_SRC    := $(LIB_SRC) hal/cortex_m/hal_cortex_m.c firmware_model/example/firmware_main.c
M7_CPU    := -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard
M4_CPU    := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
M7_FLAGS  := $(M7_CPU)
M4_FLAGS  := $(M4_CPU) -DCM_USE_FLOAT -Wdouble-promotion

# The cross compiler and newlib, installed when missing (root + apt-get).
arm-tools:
	$(call need_tool,$(ARM_CC),gcc-arm-none-eabi libnewlib-arm-none-eabi)
	@$(ARM_CC) -print-file-name=nosys.specs | grep -q / || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libnewlib-arm-none-eabi >/dev/null; \
	  else echo "newlib for arm-none-eabi not found: sudo apt-get install -y libnewlib-arm-none-eabi"; exit 1; fi; }

# The reduced model of the reference scene (docs/rom.md), trained once per
# build by the host CLI: the model file and the same model as C source of
# const tables, which the QEMU image and the loaded-model example firmware
# keep in flash.
ROM_DIR  := $(BUILD)/rom
ROM_FILE := $(ROM_DIR)/reference.rom
ROM_C    := $(ROM_DIR)/reference_rom.c

# The loaded-model example (firmware_rom_main.c): the library with
# CM_FULL_ORDER 0 and the trained reference model's C tables ($(ROM_C)).
FW_ROM_SRC := $(LIB_SRC) hal/cortex_m/hal_cortex_m.c \
              firmware_model/example/firmware_rom_main.c
firmware: arm-tools $(ROM_C)
	@for t in m7 m4f; do \
	  d=build/firmware/$$t-rom; rm -rf $$d; mkdir -p $$d; \
	  if [ $$t = m7 ]; then f="$(M7_FLAGS)"; else f="$(M4_FLAGS)"; fi; \
	  for s in $(FW_ROM_SRC); do \
	    $(ARM_CC) $(ARM_FLAGS) $$f -DCM_FULL_ORDER=0 -c $$s \
	      -o $$d/$$(basename $$s .c).o || exit 1; \
	  done; \
	  $(ARM_CC) $(filter-out -fstack-usage -fcallgraph-info=su,$(ARM_FLAGS)) $$f \
	    -DCM_FULL_ORDER=0 -c $(ROM_C) -o $$d/rom_trained.o || exit 1; \
	  $(ARM_CC) $$f -specs=nosys.specs -Wl,--gc-sections -o $$d/crusher_fw_rom.elf \
	    $$d/*.o -lm || exit 1; \
	  if arm-none-eabi-nm $$d/crusher_fw_rom.elf | grep -qwE 'malloc|_malloc_r|calloc|realloc|free'; then \
	    echo "$$t: allocator linked into the loaded-model firmware"; exit 1; fi; \
	  echo "== $$t loaded-model example firmware (CM_FULL_ORDER 0, model tables in flash):"; \
	  arm-none-eabi-size $$d/crusher_fw_rom.elf; \
	  awk -v root=main -f tools/stack_depth.awk $$d/*.ci; \
	done
	@for t in m7 m4f; do \
	  d=build/firmware/$$t; rm -rf $$d; mkdir -p $$d; \
	  if [ $$t = m7 ]; then f="$(M7_FLAGS)"; else f="$(M4_FLAGS)"; fi; \
	  for s in $(FW_SRC); do \
	    o=$$d/$$(basename $$s .c).o; \
	    $(ARM_CC) $(ARM_FLAGS) $$f -c $$s -o $$o || exit 1; \
	  done; \
	  arm-none-eabi-ar rcs $$d/libcrusher.a $$(ls $$d/*.o | grep -v firmware_main); \
	  $(ARM_CC) $$f -specs=nosys.specs -Wl,--gc-sections -o $$d/crusher_fw.elf \
	    $$d/firmware_main.o $$d/libcrusher.a -lm || exit 1; \
	  if arm-none-eabi-nm $$d/crusher_fw.elf | grep -qwE 'malloc|_malloc_r|calloc|realloc|free'; then \
	    echo "$$t: allocator linked into the firmware"; exit 1; fi; \
	  echo "== $$t: $$f"; \
	  echo "library objects:"; arm-none-eabi-size -t $$d/libcrusher.a | tail -n 1; \
	  echo "example firmware (library + newlib/libm, static cm_model in .bss):"; \
	  arm-none-eabi-size $$d/crusher_fw.elf; \
	  awk -v root=cm_model_step -f tools/stack_depth.awk $$d/*.ci | head -n 1; \
	  awk -v root=main -f tools/stack_depth.awk $$d/*.ci; \
	done

# ---- Cortex-M instruction counts under QEMU -----------------------------
# The tick measured on the target's instruction set rather than estimated:
# tools/qemu/ is a bare-metal image (own start-up, semihosting I/O, the
# CMSDK timer as counter) that drives the public API with the reference
# stroke; QEMU runs it with -icount shift=0 (one instruction per ns) on
# mps2-an500 (Cortex-M7, double) and mps2-an386 (Cortex-M4F, float).
# Counts are instructions, not cycles (docs/firmware.md).  Installs
# qemu-system-arm when missing (root + apt-get).
#   make qemu QEMU_ARGS="nx=24 ny=6 newton_iters=3" QEMU_NX=24 QEMU_NY=6
#   tools/qemu/count.sh m7 nx=24 ny=6 newton_iters=3   (JSON line only)
# The default image capacity is the firmware's (config.h with CM_FIRMWARE),
# read with the host preprocessor so the number lives in one place.
CM_FW_CAP    := $(shell printf 'CM_MAX_NX CM_MAX_NY\n' | \
                  $(CC) -E -P -DCM_FIRMWARE -imacros firmware_model/config.h - 2>/dev/null)
QEMU_NX      ?= $(word 1,$(CM_FW_CAP))
QEMU_NY      ?= $(word 2,$(CM_FW_CAP))
QEMU_ARGS    ?=
QEMU_TARGETS ?= m7 m4f
QEMU_TIMEOUT ?= 300
# QEMU_PROBE=1: the WCET probe image (config.h CM_FLOW_WCET_PROBE), every
# tick on its longest path; tools/qemu/count.sh -W builds and runs it.
QEMU_PROBE   ?= 0
# QEMU_ROMONLY=1: the loaded-model image (config.h CM_FULL_ORDER 0: the
# reduced tick only, started by cm_model_init_rom from the trained model in
# flash), linked into QEMU_RAM of RAM with a QEMU_STACK stack reserve;
# tools/qemu/count.sh -R builds and runs it.
QEMU_ROMONLY ?= 0
comma        := ,
QEMU_RAM     ?= 128K
QEMU_STACK   ?= 8K
QEMU_DIR     := build/qemu/$(QEMU_NX)x$(QEMU_NY)$(if $(filter 1,$(QEMU_PROBE)),-wcet)$(if $(filter 1,$(QEMU_ROMONLY)),-rom)
QEMU_SRC     := $(wildcard tools/qemu/*.c)
QEMU_CFLAGS  := $(filter-out -fstack-usage -fcallgraph-info=su,$(ARM_FLAGS)) \
                -DCM_MAX_NX=$(QEMU_NX) -DCM_MAX_NY=$(QEMU_NY) \
                -DCM_FLOW_WCET_PROBE=$(QEMU_PROBE) \
                -DCM_FULL_ORDER=$(if $(filter 1,$(QEMU_ROMONLY)),0,1)
QEMU_LDFLAGS := -nostartfiles --specs=nano.specs --specs=nosys.specs \
                -T tools/qemu/qemu.ld -Wl,--gc-sections -u _printf_float \
                $(if $(filter 1,$(QEMU_ROMONLY)),-Wl$(comma)--defsym=__ram_budget=$(QEMU_RAM) \
                -Wl$(comma)--defsym=__stack_size=$(QEMU_STACK))

# The reduced model of the reference scene (its variables above `firmware`).
# A ROM_C given on the command line is the caller's model (e.g. a 48 x 32
# one, docs/rom.md): it is used as it is, never retrained over.
# The firmware's model carries the correction to the host's mesh (config.h
# CM_HOST_DEFAULT_NX x NY) extrapolated with its half mesh (docs/rom.md
# "The fine trainer's correction", "Richardson"), its table run on to the
# periodic state ("The periodic state").
CM_HOST_MESH := $(shell printf 'CM_HOST_DEFAULT_NX x CM_HOST_DEFAULT_NY\n' | \
                  $(CC) -E -P -imacros firmware_model/config.h - 2>/dev/null | tr -d ' \t\n')
ifneq ($(origin ROM_C),command line)
$(ROM_FILE) $(ROM_C) &: $(CLI) docs/scenes/reference.ini
	@mkdir -p $(ROM_DIR)
	$(CLI) rom build docs/scenes/reference.ini --fine $(CM_HOST_MESH) \
	  --fine-richardson --fine-max-ticks 3000 -o $(ROM_FILE) --c $(ROM_C)
endif

# $(call qemu_image,TARGET,CPU FLAGS): library and image objects of one
# target, the library archive and the ELF.
define qemu_image
$(QEMU_DIR)/$(1)/lib/%.o: firmware_model/%.c Makefile | arm-tools
	@mkdir -p $$(@D)
	$(ARM_CC) $(QEMU_CFLAGS) $(2) -MMD -MP -c $$< -o $$@
$(QEMU_DIR)/$(1)/img/%.o: tools/qemu/%.c Makefile | arm-tools
	@mkdir -p $$(@D)
	$(ARM_CC) $(QEMU_CFLAGS) $(2) -DQM_TARGET=$(1) -MMD -MP -c $$< -o $$@
$(QEMU_DIR)/$(1)/libcrusher.a: $(LIB_SRC:firmware_model/%.c=$(QEMU_DIR)/$(1)/lib/%.o)
	@rm -f $$@
	arm-none-eabi-ar rcs $$@ $$^
$(QEMU_DIR)/$(1)/img/rom_trained.o: $(ROM_C) Makefile | arm-tools
	@mkdir -p $$(@D)
	$(ARM_CC) $(QEMU_CFLAGS) $(2) -c $$< -o $$@
$(QEMU_DIR)/$(1)/crusher_qemu.elf: $(QEMU_SRC:tools/qemu/%.c=$(QEMU_DIR)/$(1)/img/%.o) \
                                   $(QEMU_DIR)/$(1)/img/rom_trained.o \
                                   $(QEMU_DIR)/$(1)/libcrusher.a tools/qemu/qemu.ld
	$(ARM_CC) $(2) $(QEMU_LDFLAGS) -o $$@ $$(filter %.o %.a,$$^) -lm
endef
$(eval $(call qemu_image,m7,$(M7_FLAGS)))
$(eval $(call qemu_image,m4f,$(M4_FLAGS)))

qemu-images: $(foreach t,$(QEMU_TARGETS),$(QEMU_DIR)/$(t)/crusher_qemu.elf)

# QEMU without the recommended GUI and firmware packages: not needed for
# -nographic runs, and the install stays quick.
qemu-tools:
	$(call need_tool,qemu-system-arm,qemu-system-arm,--no-install-recommends)

qemu: qemu-images qemu-tools
	@for t in $(QEMU_TARGETS); do \
	  echo "== $$t: $(QEMU_DIR)/$$t/crusher_qemu.elf (capacity $(QEMU_NX) x $(QEMU_NY))"; \
	  arm-none-eabi-size $(QEMU_DIR)/$$t/crusher_qemu.elf; \
	  tools/qemu/count.sh -v -B -c $(QEMU_NX)x$(QEMU_NY) -t $(QEMU_TIMEOUT) \
	    $$t $(QEMU_ARGS) || exit 1; \
	  echo "== $$t: the bound, every tick rescued (tick_tol=1e-16: none is within)"; \
	  tools/qemu/count.sh -B -c $(QEMU_NX)x$(QEMU_NY) -t $(QEMU_TIMEOUT) \
	    $$t $(QEMU_ARGS) tick_tol=1e-16 || exit 1; \
	  echo "== $$t: the worst case, every tick on its longest path (WCET probe image)"; \
	  tools/qemu/count.sh -W -c $(QEMU_NX)x$(QEMU_NY) -t $(QEMU_TIMEOUT) \
	    $$t $(QEMU_ARGS) || exit 1; \
	  echo "== $$t: the reduced tick of the trained reference model ($(ROM_C))"; \
	  tools/qemu/count.sh -B -c $(QEMU_NX)x$(QEMU_NY) -t $(QEMU_TIMEOUT) \
	    $$t $(QEMU_ARGS) rom=1 || exit 1; \
	  echo "== $$t: the reduced tick without fallback, the sample jumping between the stroke's ends"; \
	  tools/qemu/count.sh -B -c $(QEMU_NX)x$(QEMU_NY) -t $(QEMU_TIMEOUT) \
	    $$t $(QEMU_ARGS) rom=1 rom_fallback=0 jump=1 || exit 1; \
	  echo "== $$t: the loaded-model image (no full-order solver, init from the model, $(QEMU_RAM) of RAM)"; \
	  tools/qemu/count.sh -R -c $(QEMU_NX)x$(QEMU_NY) -t $(QEMU_TIMEOUT) \
	    $$t $(QEMU_ARGS) || exit 1; \
	  tools/qemu/count.sh -B -R -c $(QEMU_NX)x$(QEMU_NY) -t $(QEMU_TIMEOUT) \
	    $$t $(QEMU_ARGS) jump=1 || exit 1; \
	done

# ---- install (GNU conventions: PREFIX or prefix, DESTDIR) ------------------
# Headers in one folder, $(includedir)/crusher (crusher.h, config.h, hal.h:
# one -I); libcrusher.a (this build's precision and capacities) and
# libcrusher-fw.a (the same with CM_FIRMWARE, for controllers on Linux);
# the Cortex-M archives of `make firmware` if they were built, under
# $(libdir)/crusher/cortex-m7 and cortex-m4f; one .pc per library whose
# Cflags carry its defines; the CMake package (crusher::crusher, ...).
VERSION      := 0.1.0
PREFIX       ?= /usr/local
prefix       ?= $(PREFIX)
exec_prefix  ?= $(prefix)
includedir   ?= $(prefix)/include
libdir       ?= $(exec_prefix)/lib
pkgconfigdir ?= $(libdir)/pkgconfig
cmakedir     ?= $(libdir)/cmake/crusher
INSTALL      ?= install
INSTALL_DATA ?= $(INSTALL) -m 644

FW_BUILD := $(BUILD)/fw
FW_LIB   := $(FW_BUILD)/libcrusher.a
PKG_OUT  := $(BUILD)/pkg
HEADERS  := firmware_model/crusher.h firmware_model/config.h hal/hal.h
ARM_TARGETS := cortex-m7:m7 cortex-m4f:m4f
PKG_ENV  = prefix='$(prefix)' libdir='$(libdir)' includedir='$(includedir)' \
           cmakedir='$(cmakedir)' version='$(VERSION)'
DEFINES  = sh tools/pkg/defines.sh $(CC) $(CPPFLAGS) $(CFLAGS)

# The firmware-capacity host library (its own build directory).
fwlib:
	@$(MAKE) --no-print-directory BUILD=$(FW_BUILD) FW=1 $(FW_LIB)

# The .pc files and the CMake package for this prefix, into $(PKG_OUT).
pkgfiles: $(LIB) fwlib
	@rm -rf $(PKG_OUT) && mkdir -p $(PKG_OUT)
	@$(PKG_ENV) sh tools/pkg/gen.sh config $(PKG_OUT)
	@$(PKG_ENV) sh tools/pkg/gen.sh variant $(PKG_OUT) crusher '' crusher \
	  'cone-crusher soft sensor, host library' '' "$$($(DEFINES))"
	@$(PKG_ENV) sh tools/pkg/gen.sh variant $(PKG_OUT) crusher-fw '' crusher-fw \
	  'cone-crusher soft sensor, host library with the firmware capacities' \
	  '' "$$($(DEFINES) -DCM_FIRMWARE)"
	@for v in $(ARM_TARGETS); do \
	  t=$${v%%:*}; d=build/firmware/$${v#*:}; \
	  [ -f $$d/libcrusher.a ] || continue; \
	  case $$t in *m7) cpu='$(M7_CPU)'; f='-DCM_FIRMWARE';; \
	              *) cpu='$(M4_CPU)'; f='-DCM_FIRMWARE -DCM_USE_FLOAT';; esac; \
	  $(PKG_ENV) sh tools/pkg/gen.sh variant $(PKG_OUT) crusher-$$t /crusher/$$t \
	    crusher "cone-crusher soft sensor, $$t archive" "$$cpu" \
	    "$$(sh tools/pkg/defines.sh $(CC) $$f)" || exit 1; \
	done

install: pkgfiles
	$(INSTALL) -d $(DESTDIR)$(includedir)/crusher $(DESTDIR)$(libdir) \
	  $(DESTDIR)$(pkgconfigdir) $(DESTDIR)$(cmakedir)
	$(INSTALL_DATA) $(HEADERS) $(DESTDIR)$(includedir)/crusher/
	$(INSTALL_DATA) $(LIB) $(DESTDIR)$(libdir)/libcrusher.a
	$(INSTALL_DATA) $(FW_LIB) $(DESTDIR)$(libdir)/libcrusher-fw.a
	$(INSTALL_DATA) $(PKG_OUT)/crusher.pc $(PKG_OUT)/crusher-fw.pc \
	  $(DESTDIR)$(pkgconfigdir)/
	@for v in $(ARM_TARGETS); do \
	  t=$${v%%:*}; d=build/firmware/$${v#*:}; \
	  [ -f $$d/libcrusher.a ] || continue; \
	  echo "$(INSTALL_DATA) $$d/libcrusher.a $(DESTDIR)$(libdir)/crusher/$$t/"; \
	  $(INSTALL) -d $(DESTDIR)$(libdir)/crusher/$$t && \
	  $(INSTALL_DATA) $$d/libcrusher.a $(DESTDIR)$(libdir)/crusher/$$t/ && \
	  $(INSTALL_DATA) $(PKG_OUT)/crusher-$$t.pc $(DESTDIR)$(pkgconfigdir)/ || exit 1; \
	done
	$(INSTALL_DATA) $(PKG_OUT)/crusherConfig.cmake \
	  $(PKG_OUT)/crusherConfigVersion.cmake $(PKG_OUT)/crusherTargets.cmake \
	  $(DESTDIR)$(cmakedir)/

# Removes every file install can put, then the folders if they are empty.
uninstall:
	rm -f $(addprefix $(DESTDIR)$(includedir)/crusher/,$(notdir $(HEADERS)))
	rm -f $(DESTDIR)$(libdir)/libcrusher.a $(DESTDIR)$(libdir)/libcrusher-fw.a
	rm -f $(foreach v,$(ARM_TARGETS),$(DESTDIR)$(libdir)/crusher/$(firstword $(subst :, ,$(v)))/libcrusher.a)
	rm -f $(addprefix $(DESTDIR)$(pkgconfigdir)/,crusher.pc crusher-fw.pc \
	  $(foreach v,$(ARM_TARGETS),crusher-$(firstword $(subst :, ,$(v))).pc))
	rm -f $(addprefix $(DESTDIR)$(cmakedir)/,crusherConfig.cmake \
	  crusherConfigVersion.cmake crusherTargets.cmake)
	@for d in $(DESTDIR)$(includedir)/crusher $(DESTDIR)$(cmakedir) \
	  $(foreach v,$(ARM_TARGETS),$(DESTDIR)$(libdir)/crusher/$(firstword $(subst :, ,$(v)))) \
	  $(DESTDIR)$(libdir)/crusher; do \
	  [ -d $$d ] && rmdir $$d 2>/dev/null; true; done

# Install into a staged tree, build the C client (pkg-config), the C++ and
# C clients (CMake) and the ABI mismatch cases against it only, compare
# their per-tick CSVs with `crusher run`, then uninstall and check that
# nothing is left (tests/install/run.sh).
IT_DIR    := $(BUILD)/install-test
IT_PREFIX := /opt/crusher
CXX       ?= c++
install-test: $(CLI)
	$(call need_tool,pkg-config,pkg-config)
	$(call need_tool,cmake,cmake)
	$(call need_tool,$(CXX),g++)
	@rm -rf $(IT_DIR)
	@$(MAKE) --no-print-directory install DESTDIR=$(CURDIR)/$(IT_DIR)/root \
	  PREFIX=$(IT_PREFIX) > $(IT_DIR).log || { cat $(IT_DIR).log; exit 1; }
	CC='$(CC)' CXX='$(CXX)' CLI='$(CLI)' ARM_CC='$(ARM_CC)' \
	  sh tests/install/run.sh $(IT_DIR)/work $(CURDIR)/$(IT_DIR)/root $(IT_PREFIX)
	@$(MAKE) --no-print-directory uninstall DESTDIR=$(CURDIR)/$(IT_DIR)/root \
	  PREFIX=$(IT_PREFIX) > /dev/null
	@left=$$(find $(IT_DIR)/root -type f); if [ -n "$$left" ]; then \
	  echo "uninstall left files:"; echo "$$left"; exit 1; fi; \
	echo "install-test: uninstall removed every installed file"

clean:
	rm -rf build

FORCE:

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
-include $(wildcard $(QEMU_DIR)/*/*/*.d)
-include $(wildcard $(BUILD)/romonly/*.d)
