# tests/fuzz/fuzz.mk: libFuzzer targets, included by the top Makefile.
#   make fuzz                    build every target and run each for
#                                FUZZ_SECONDS seconds (default 30)
#   make fuzz FUZZ_SECONDS=600   longer
#   make fuzz-build              build only
# Targets (tests/fuzz/fuzz_NAME.c, seeds in tests/fuzz/corpus/NAME/):
#   params_file    parameter files (ss_params_read_file, through a file)
#   params_assign  -s NAME=VALUE (ss_params_assign)
#   ic_list        --ic lists (cli_parse_list) and the shared options
#   json           the CLI's JSON writers (cli_json_*) read back by yajl
#   shell_line     the shell's line parser (sh_run_line in src/cli/shell.c,
#                  linked alone: stand-in commands), while that file exists
# Everything goes under $(B)/fuzz/: objects built with clang and
# -fsanitize=fuzzer-no-link,address,undefined, the programs fuzz_NAME, the
# corpora each run grows ($(B)/fuzz/corpus/NAME; the seeds are only read)
# and crash reproducers ($(B)/fuzz/artifacts/NAME-crash-*).  Reproduce one
# with `$(B)/fuzz/fuzz_NAME FILE`.

FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 30
FUZZ_TARGETS := params_file params_assign ic_list json \
                $(if $(wildcard src/cli/shell.c),shell_line)
FUZZ_DIR     := $(B)/fuzz
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_CFLAGS  := -std=c11 -D_POSIX_C_SOURCE=200809L -Wall -Wextra -Wpedantic \
                $(WERROR) -g -O1 -fno-omit-frame-pointer $(FUZZ_SAN) \
                -fsanitize=fuzzer-no-link -Iinclude -Isrc -Isrc/cli -MMD -MP
FUZZ_LIB_OBJ := $(LIB_SRC:src/%.c=$(FUZZ_DIR)/obj/%.o)
FUZZ_CLI_OBJ := $(FUZZ_DIR)/obj/cli/common.o $(FUZZ_DIR)/obj/cli/output.o \
                $(FUZZ_DIR)/obj/cli/interrupt.o
FUZZ_BIN     := $(FUZZ_TARGETS:%=$(FUZZ_DIR)/fuzz_%)

.PHONY: fuzz-build

$(FUZZ_DIR)/obj/%.o: src/%.c | $(B)/.deps-build
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@
$(FUZZ_DIR)/obj/tests/fuzz/%.o: tests/fuzz/%.c | $(B)/.deps-build
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@

# The parameter targets need the library; the CLI ones its two objects too.
$(FUZZ_DIR)/fuzz_params_file $(FUZZ_DIR)/fuzz_params_assign: \
    $(FUZZ_DIR)/fuzz_%: $(FUZZ_DIR)/obj/tests/fuzz/fuzz_%.o $(FUZZ_LIB_OBJ)
	$(FUZZ_CC) $(FUZZ_SAN) -fsanitize=fuzzer -o $@ $^ $(LDLIBS)
$(FUZZ_DIR)/fuzz_ic_list $(FUZZ_DIR)/fuzz_json: \
    $(FUZZ_DIR)/fuzz_%: $(FUZZ_DIR)/obj/tests/fuzz/fuzz_%.o $(FUZZ_CLI_OBJ) \
    $(FUZZ_LIB_OBJ)
	$(FUZZ_CC) $(FUZZ_SAN) -fsanitize=fuzzer -o $@ $^ $(LDLIBS)

$(FUZZ_DIR)/fuzz_shell_line: $(FUZZ_DIR)/obj/tests/fuzz/fuzz_shell_line.o \
    $(FUZZ_DIR)/obj/cli/shell.o $(FUZZ_CLI_OBJ) $(FUZZ_LIB_OBJ)
	$(FUZZ_CC) $(FUZZ_SAN) -fsanitize=fuzzer -o $@ $^ -lreadline $(LDLIBS)

fuzz-build: $(FUZZ_BIN)

# Each target for FUZZ_SECONDS; the first failure stops the recipe.
fuzz: $(FUZZ_BIN)
	@for t in $(FUZZ_TARGETS); do \
	    mkdir -p $(FUZZ_DIR)/corpus/$$t $(FUZZ_DIR)/artifacts || exit 1; \
	    dict=; \
	    case $$t in params_*) dict=-dict=tests/fuzz/params.dict;; \
	                ic_list) dict=-dict=tests/fuzz/list.dict;; esac; \
	    echo "== fuzz_$$t: $(FUZZ_SECONDS) s"; \
	    $(FUZZ_DIR)/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) \
	        -print_final_stats=1 $$dict \
	        -artifact_prefix=$(FUZZ_DIR)/artifacts/$$t- \
	        $(FUZZ_DIR)/corpus/$$t tests/fuzz/corpus/$$t \
	        2>$(FUZZ_DIR)/$$t.log; rc=$$?; \
	    grep -E '^(stat::number_of_executed_units|stat::new_units_added)' \
	        $(FUZZ_DIR)/$$t.log; \
	    if [ $$rc != 0 ]; then tail -40 $(FUZZ_DIR)/$$t.log; \
	        echo "fuzz_$$t failed (log $(FUZZ_DIR)/$$t.log)"; exit 1; fi; \
	done

-include $(shell find $(FUZZ_DIR)/obj -name '*.d' 2>/dev/null)
