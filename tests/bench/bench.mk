# tests/bench/bench.mk: the work-precision benchmark, included by the top
# Makefile after its variables (B, CC, ALL_CFLAGS, ALL_LDFLAGS, LDLIBS,
# STATIC, TEST_SUPPORT_OBJ, $(B)/.deps-build).
#   make bench     build $(B)/bench/wpbench and run it in full: the table on
#                  stdout (also $(B)/bench/table.txt), the data in
#                  $(B)/bench/*.tsv (wpbench.c says what each file holds);
#                  then the grid throughput of stickslip map, and the whole
#                  beta_v branch by stickslip continue and by AUTO-07p
#                  (tests/bench/continuation.sh; $(B)/bench/continuation.txt)
# The report's chapter analysis/workprecision.nw reads a reduced run
# (wpbench --quick) and the stiff-suite table of tests/test_stiff.c from
# $(B)/bench/report/, made once per change of the programs by the stamp
# rule below.
#
# SUNDIALS CVODE (Debian libsundials-dev) is linked into the benchmark only;
# the top Makefile may set DEBS_BENCH and BENCH_LDLIBS itself.

DEBS_BENCH   ?= libsundials-dev
BENCH_LDLIBS ?= -lsundials_cvode -lsundials_nvecserial \
                -lsundials_sunlinsoldense -lsundials_sunmatrixdense
BENCH_DIR    := $(B)/bench
BENCH_SRC    := $(sort $(wildcard tests/bench/*.c))
BENCH_OBJ    := $(BENCH_SRC:tests/bench/%.c=$(B)/obj/tests/bench/%.o)
WPBENCH      := $(BENCH_DIR)/wpbench
BENCH_REPORT := $(BENCH_DIR)/report

.PHONY: bench-build

# Objects come from the top Makefile's $(B)/obj/tests/%.o rule (-Itests);
# they need the SUNDIALS headers first.
$(B)/.deps-bench: | $(B)/.deps-build
	@mkdir -p $(B) && sh .ci/deps $(DEBS_BENCH) && touch $@
$(BENCH_OBJ): | $(B)/.deps-bench

$(WPBENCH): $(BENCH_OBJ) $(TEST_SUPPORT_OBJ) $(STATIC)
	@mkdir -p $(@D)
	$(CC) $(ALL_LDFLAGS) -o $@ $(BENCH_OBJ) $(TEST_SUPPORT_OBJ) $(STATIC) \
	    $(BENCH_LDLIBS) $(LDLIBS)

bench-build: $(WPBENCH)

# The full benchmark, always rerun (a measurement, not a build product).
bench: $(WPBENCH) $(CLI)
	@mkdir -p $(BENCH_DIR)
	$(WPBENCH) --out $(BENCH_DIR) >$(BENCH_DIR)/table.txt
	@cat $(BENCH_DIR)/table.txt
	@echo "== grid throughput of stickslip map"
	sh tests/bench/map_throughput.sh $(CLI) >$(BENCH_DIR)/map-throughput.tsv
	@cat $(BENCH_DIR)/map-throughput.tsv
	@echo "== the whole beta_v branch, stickslip continue against AUTO-07p"
	@sh tests/bench/continuation.sh $(CLI) >$(BENCH_DIR)/continuation.txt; \
	    st=$$?; cat $(BENCH_DIR)/continuation.txt; exit $$st

# Data of the report's chapter: the reduced benchmark and the stiff suite.
$(BENCH_REPORT)/bench.stamp: $(WPBENCH) $(B)/tests/test_stiff
	@mkdir -p $(@D)
	$(WPBENCH) --quick --out $(@D) >$(@D)/table.txt
	SS_STIFF_TABLE=$(abspath $(@D))/stiff.tsv $(B)/tests/test_stiff \
	    >$(@D)/stiff.log 2>&1 || { cat $(@D)/stiff.log; exit 1; }
	@touch $@
