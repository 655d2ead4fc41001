# stickslip: top-level GNU Makefile.  Plain source, not tangled.
#   make            library (static and shared) and the CLI under build/
#   make check      build and run every test (cmocka)
#   make figures    the paper's figures and ours, build/figures/*.pdf
#   make report     build/report.pdf
#   make install PREFIX=/usr/local
# Missing Debian packages are installed when run as root (see .ci/deps).

PREFIX  ?= /usr/local
CC      ?= cc
CFLAGS  ?= -O3 -g
WERROR  ?=
SAN     ?=
B       ?= build

VERSION := 0.1.0
SOVER   := 0

DEBS_BUILD  := pkg-config libgsl-dev liblapacke-dev libcmocka-dev libyajl-dev \
               libreadline-dev auto-07p gfortran parallel python3-jsonschema
DEBS_BENCH  := libsundials-dev
# Linked into test programs only: MPFR, the high-precision reference of
# tests/test_tangent.c (the library does not use it).
DEBS_TEST   := libmpfr-dev
TEST_LDLIBS_test_tangent := -lmpfr -lgmp
BENCH_LDLIBS := -lsundials_cvode -lsundials_nvecserial \
                -lsundials_sunlinsoldense -lsundials_sunmatrixdense
DEBS_REPORT := gnuplot-nox noweb texlive-latex-base texlive-latex-recommended \
               texlive-fonts-recommended latexmk

# -fno-math-errno: nothing reads errno after a math function, and with it
# every sqrt is one instruction, without a branch to libm's for a negative
# argument (the event chain takes a dozen per event: 0.988 of its time).
ALL_CFLAGS := -std=c11 -D_POSIX_C_SOURCE=200809L -Wall -Wextra -Wpedantic \
              $(WERROR) $(SAN) $(CFLAGS) -fno-math-errno -fopenmp -fPIC \
              -Iinclude -Isrc -MMD -MP
# glibc's vector math (src/mode_exp.c) exists on x86-64 only.  The slip
# and stick phases use it only with MODE_EXP=mvec (faster, but its last
# bits depend on the CPU); the default is src/portable_math.c, the same
# bits on every host.
MVEC       := $(if $(filter x86_64,$(shell uname -m)),-lmvec)
MODE_EXP   ?=
ALL_CFLAGS += $(if $(filter mvec,$(MODE_EXP)),-DSS_MODE_EXP_MVEC)
LDLIBS     := -lyajl -lgsl -lgslcblas -llapacke -llapack -lblas $(MVEC) -lm
ALL_LDFLAGS := $(SAN) $(LDFLAGS) -fopenmp

LIB_SRC  := $(sort $(wildcard src/*.c))
CLI_SRC  := $(sort $(wildcard src/cli/*.c))
LIB_OBJ  := $(LIB_SRC:src/%.c=$(B)/obj/%.o)
CLI_OBJ  := $(CLI_SRC:src/cli/%.c=$(B)/obj/cli/%.o)
TEST_SRC := $(sort $(wildcard tests/test_*.c))
TEST_SUPPORT_SRC := $(sort $(wildcard tests/support/*.c))
TEST_SUPPORT_OBJ := $(TEST_SUPPORT_SRC:tests/support/%.c=$(B)/obj/tests/support/%.o)
TEST_BIN := $(TEST_SRC:tests/%.c=$(B)/tests/%)

STATIC := $(B)/libstickslip.a
SHARED := $(B)/libstickslip.so.$(VERSION)
CLI    := $(B)/stickslip

.PHONY: all check check-cli figures report install clean bench fuzz
.DELETE_ON_ERROR:

all: $(STATIC) $(SHARED) $(CLI)

# Package check, once per build tree (order-only: never forces a rebuild).
$(B)/.deps-build:
	@mkdir -p $(B) && sh .ci/deps $(DEBS_BUILD) $(DEBS_TEST) && touch $@
$(B)/.deps-report:
	@mkdir -p $(B) && sh .ci/deps $(DEBS_REPORT) && touch $@

# The compiler and its flags, in a stamp rewritten only when they change
# (make CFLAGS=...): a changed flag rebuilds every object, nothing else does.
FLAGS_STAMP := $(B)/.cflags
$(shell mkdir -p $(B) && echo '$(CC) $(ALL_CFLAGS)' | cmp -s - $(FLAGS_STAMP) \
    || echo '$(CC) $(ALL_CFLAGS)' > $(FLAGS_STAMP))

$(B)/obj/%.o: src/%.c $(FLAGS_STAMP) | $(B)/.deps-build
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@
$(B)/obj/cli/%.o: src/cli/%.c $(FLAGS_STAMP) | $(B)/.deps-build
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@
$(B)/obj/tests/%.o: tests/%.c $(FLAGS_STAMP) | $(B)/.deps-build
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -Itests -c $< -o $@

# No fused multiply-add contraction: the bits must not depend on -march.
$(B)/obj/portable_math.o: ALL_CFLAGS += -ffp-contract=off

$(STATIC): $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^
$(SHARED): $(LIB_OBJ)
	$(CC) -shared -Wl,-soname,libstickslip.so.$(SOVER) $(ALL_LDFLAGS) -o $@ $^ $(LDLIBS)
	ln -sf libstickslip.so.$(VERSION) $(B)/libstickslip.so.$(SOVER)
	ln -sf libstickslip.so.$(VERSION) $(B)/libstickslip.so
$(CLI): $(CLI_OBJ) $(STATIC)
	$(CC) $(ALL_LDFLAGS) -o $@ $(CLI_OBJ) $(STATIC) -lreadline $(LDLIBS)

$(B)/tests/%: $(B)/obj/tests/%.o $(TEST_SUPPORT_OBJ) $(STATIC)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_LDFLAGS) -o $@ $< $(TEST_SUPPORT_OBJ) $(STATIC) -lcmocka \
	    $(TEST_LDLIBS_$(notdir $@)) $(LDLIBS)

# Every test program, then the CLI contract tests (shell, against build/).
check: $(TEST_BIN) $(CLI)
	@fail=0; for t in $(TEST_BIN); do \
	    echo "== $$t"; $$t || fail=1; done; \
	echo "== tests/cli.sh"; sh tests/cli.sh $(CLI) || fail=1; \
	echo "== tests/shell.sh"; sh tests/shell.sh $(CLI) || fail=1; \
	echo "== tests/bad_inputs.sh"; sh tests/bad_inputs.sh $(CLI) || fail=1; \
	echo "== tests/integrity.sh"; sh tests/integrity.sh $(CLI) || fail=1; \
	echo "== tests/install.sh"; SAN="$(SAN)" sh tests/install.sh $(B) || fail=1; \
	echo "== tests/auto.sh"; $(if $(SAN),echo "auto.sh: run by the native make check (AUTO-07p's reference branches take minutes; the sanitizers' pass is test_bvp's)",sh tests/auto.sh $(CLI) || fail=1); \
	echo "== tests/map.sh"; sh tests/map.sh $(CLI) || fail=1; \
	echo "== tests/readme.sh"; sh tests/readme.sh $(CLI) README.md || fail=1; \
	echo "== tests/json_schema.sh"; sh tests/json_schema.sh $(CLI) || fail=1; \
	exit $$fail

bench: all

# Fuzz targets (tests/fuzz/fuzz.mk) and benchmarks (bench rules) live beside
# their sources.
-include tests/fuzz/fuzz.mk
-include tests/bench/bench.mk

# Figures and report: rules live beside the analyses and the report.
ifneq ($(wildcard doc/doc.mk),)
include analysis/analysis.mk
include doc/doc.mk
else
figures report: all
	@echo "$@: the report machinery is not in this tree yet"
endif

install: all
	install -d $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include/stickslip \
	    $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/pkgconfig \
	    $(DESTDIR)$(PREFIX)/share/man/man1
	install -m 644 $(STATIC) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(SHARED) $(DESTDIR)$(PREFIX)/lib/
	ln -sf libstickslip.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libstickslip.so.$(SOVER)
	ln -sf libstickslip.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/libstickslip.so
	install -m 644 include/stickslip/*.h $(DESTDIR)$(PREFIX)/include/stickslip/
	install -m 755 $(CLI) $(DESTDIR)$(PREFIX)/bin/
	install -m 644 doc/stickslip.1 $(DESTDIR)$(PREFIX)/share/man/man1/
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' -e 's|@MVEC@|$(MVEC)|g' \
	    doc/stickslip.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/stickslip.pc

clean:
	rm -rf $(B)

-include $(shell find $(B)/obj -name '*.d' 2>/dev/null)
