# The C and C++ tests of the C API (docs/c-api.md): builds the release
# static library, compiles every program with the strict flags, runs them,
# then runs them again under AddressSanitizer + UndefinedBehaviorSanitizer
# and under Valgrind.
#
#   make            everything (what scripts/test-all runs)
#   make plain      the plain build only (heap hooks, the full CartPole and Pendulum runs)
#   make sanitize   ASan + UBSan
#   make valgrind   Valgrind (skipped with a message if not installed)
#   make examples   docs/c-api.md's examples alone, plain and with sanitizers

ROOT     := ..
BUILD    := $(ROOT)/target/ffi-tests
# The library picks its kernels from CPUID, so the same build runs under
# Valgrind, whose virtual CPU has AVX2 but not AVX-512.
LIB      := $(ROOT)/target/release/librlcore.a

CC       ?= cc
CXX      ?= c++
WARN     := -std=c99 -Wall -Wextra -Wpedantic -Werror
CFLAGS   := $(WARN) -O2 -D_POSIX_C_SOURCE=200112L -I$(ROOT)/include
SANFLAGS := $(WARN) -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined \
            -fno-sanitize-recover=all -D_POSIX_C_SOURCE=200112L -I$(ROOT)/include
LDLIBS   := -lm
# The generated sources are compiled with the same flags and no contraction
# of a*b+c into fused operations other than the explicit fmaf calls.
GENFLAGS := -ffp-contract=off

# The C guide's examples: each <!-- example:NAME:begin --> ... <!-- example:NAME:end -->
# block of docs/c-api.md becomes the program doc_NAME, which must exit with 0
# and print what the guide's <!-- example:NAME:output --> block shows. The
# README's C example is the block "readme" of README.md, tested the same way.
DOC      := $(ROOT)/docs/c-api.md
README   := $(ROOT)/README.md
EXAMPLES := $(shell sed -n 's/^<!-- example:\([a-z0-9_]*\):begin -->$$/\1/p' $(DOC)) readme
DOCSRC   := $(EXAMPLES:%=$(BUILD)/doc/%.c) $(EXAMPLES:%=$(BUILD)/doc/%.expected)

PROGRAMS := test_api test_sarsa_api test_ac_api dqn_cartpole sarsa_mountain_car ac_pendulum ppo_cartpole \
            export_gen $(EXAMPLES:%=doc_%)
HEADERS  := check.h cartpole.h mountain_car.h pendulum.h test_rng.h test_util.h heap_hooks.h \
            $(ROOT)/include/rlcore.h

.PHONY: all plain sanitize valgrind examples lib symbols
all: plain sanitize valgrind

lib:
	cd $(ROOT) && cargo build -p rlcore-capi --release --quiet

$(BUILD)/plain $(BUILD)/san $(BUILD)/vg $(BUILD)/doc:
	mkdir -p $@

# Example $(2) of the file $(1) as written ($(BUILD)/doc/NAME.block.c) and
# the program that runs it ($(BUILD)/doc/NAME.c): the block itself if it has
# a main(), else doc_fragment.c with the block as the body of its main().
define example_source
sed -n '/^<!-- example:$(2):begin -->$$/,/^<!-- example:$(2):end -->$$/p' $(1) \
  | sed '1,2d;$$d' | sed '$$d' > $(3:.c=.block.c)
test -s $(3:.c=.block.c)
if grep -q '^int main(' $(3:.c=.block.c); then cp $(3:.c=.block.c) $(3); \
else printf '#define DOC_FRAGMENT "%s"\n#include "doc_fragment.c"\n' \
  $(abspath $(3:.c=.block.c)) > $(3); fi
endef
# What the file $(1) says example $(2) prints.
define example_output
sed -n '/^<!-- example:$(2):output -->$$/,/^```$$/p' $(1) | sed '1,2d;$$d' > $(3)
@test -s $(3) || { echo "$(1): example $(2) shows no output block" >&2; exit 1; }
endef
$(BUILD)/doc/readme.c: $(README) | $(BUILD)/doc
	$(call example_source,$<,readme,$@)
$(BUILD)/doc/readme.expected: $(README) | $(BUILD)/doc
	$(call example_output,$<,readme,$@)
$(BUILD)/doc/%.c: $(DOC) | $(BUILD)/doc
	$(call example_source,$<,$*,$@)
$(BUILD)/doc/%.expected: $(DOC) | $(BUILD)/doc
	$(call example_output,$<,$*,$@)

src = $(if $(filter doc_%,$(1)),$(BUILD)/doc/$(1:doc_%=%).c,$(1).c)

# Runs the guide's example $(2) of build $(1) (under the command $(3)): it
# must exit with 0 and print what the guide shows.
run_doc = $(3) $(BUILD)/$(1)/doc_$(2) > $(BUILD)/$(1)/doc_$(2).out && \
	diff -u $(BUILD)/doc/$(2).expected $(BUILD)/$(1)/doc_$(2).out && \
	echo "example $(2) (docs/c-api.md; readme: README.md): exit status 0, printed what the text shows"

# Three builds of each program: plain with the allocator interposed, with
# sanitizers, and plain (not interposed) against the Valgrind library.
$(BUILD)/plain/%: lib $(HEADERS) doc_fragment.c $(DOCSRC) | $(BUILD)/plain
	$(CC) $(CFLAGS) -DRLC_TEST_HEAP_HOOKS -I. -o $@ $(call src,$*) $(LIB) $(LDLIBS)
$(BUILD)/san/%: lib $(HEADERS) doc_fragment.c $(DOCSRC) | $(BUILD)/san
	$(CC) $(SANFLAGS) -I. -o $@ $(call src,$*) $(LIB) $(LDLIBS)
$(BUILD)/vg/%: lib $(HEADERS) doc_fragment.c $(DOCSRC) | $(BUILD)/vg
	$(CC) $(CFLAGS) -g -I. -o $@ $(call src,$*) $(LIB) $(LDLIBS)

# export_check links the C source that the other programs exported:
# $(call export_check,DIR,FLAGS,LIBRARY).
export_check = \
	$(CC) $(2) $(GENFLAGS) -c -o $(1)/cartpole_policy.o $(1)/cartpole_policy.c && \
	$(CC) $(2) $(GENFLAGS) -c -o $(1)/mixed_policy.o $(1)/mixed_policy.c && \
	$(CC) $(2) -I. -o $(1)/export_check export_check.c $(1)/cartpole_policy.o \
	  $(1)/mixed_policy.o $(3) $(LDLIBS)

# No allocator referenced (fails), and which entry points can reach a
# panic (a report); see the script.
symbols: lib
	$(ROOT)/scripts/check-lib $(LIB)

# The plain runs also log every (entry point, status) pair the checks see
# (check.h); check-status-docs then requires the header to name each status
# in its entry point's comment.
STATUS_LOG := $(abspath $(BUILD)/plain/statuses.log)

plain: export RLC_STATUS_LOG := $(STATUS_LOG)
plain: symbols $(addprefix $(BUILD)/plain/,$(PROGRAMS)) $(BUILD)/plain/header_cpp
	@echo "== plain build (allocator interposed)"
	rm -f $(STATUS_LOG)
	$(BUILD)/plain/test_api
	$(BUILD)/plain/test_sarsa_api
	$(BUILD)/plain/test_ac_api
	$(BUILD)/plain/dqn_cartpole --out $(BUILD)/plain
	$(BUILD)/plain/dqn_cartpole --prioritized 1
	$(BUILD)/plain/sarsa_mountain_car
	$(BUILD)/plain/ac_pendulum --agent td3
	$(BUILD)/plain/ac_pendulum --agent ddpg
	$(BUILD)/plain/ac_pendulum --agent sac
	$(BUILD)/plain/ppo_cartpole
	$(BUILD)/plain/export_gen $(BUILD)/plain
	$(call export_check,$(BUILD)/plain,$(CFLAGS),$(LIB))
	$(BUILD)/plain/export_check $(BUILD)/plain
	./check-status-docs $(ROOT)/include/rlcore.h $(STATUS_LOG)
	for e in $(EXAMPLES); do $(call run_doc,plain,$$e) || exit 1; done
	$(BUILD)/plain/header_cpp

$(BUILD)/plain/header_cpp: header_cpp.cpp $(HEADERS) lib | $(BUILD)/plain
	$(CXX) -std=c++17 -Wall -Wextra -Werror -O2 -I$(ROOT)/include -o $@ header_cpp.cpp $(LIB) $(LDLIBS)
	@# The header alone, as C99 and as C++17 (and with clang if present).
	$(CC) $(WARN) -I$(ROOT)/include -x c -fsyntax-only $(ROOT)/include/rlcore.h
	$(CXX) -std=c++17 -Wall -Wextra -Wpedantic -Werror -I$(ROOT)/include -x c++ -fsyntax-only $(ROOT)/include/rlcore.h
	if command -v clang >/dev/null 2>&1; then \
	  clang $(WARN) -x c -fsyntax-only $(ROOT)/include/rlcore.h && \
	  clang++ -std=c++17 -Wall -Wextra -Wpedantic -Werror -x c++ -fsyntax-only $(ROOT)/include/rlcore.h; fi


sanitize: $(addprefix $(BUILD)/san/,$(PROGRAMS))
	@echo "== AddressSanitizer + UndefinedBehaviorSanitizer"
	$(BUILD)/san/test_api
	$(BUILD)/san/test_sarsa_api
	$(BUILD)/san/test_ac_api
	$(BUILD)/san/dqn_cartpole --out $(BUILD)/san
	$(BUILD)/san/dqn_cartpole --prioritized 1
	$(BUILD)/san/sarsa_mountain_car
	$(BUILD)/san/ac_pendulum --agent td3
	$(BUILD)/san/ac_pendulum --agent ddpg
	$(BUILD)/san/ac_pendulum --agent sac
	$(BUILD)/san/ppo_cartpole --steps 20000
	$(BUILD)/san/export_gen $(BUILD)/san
	$(call export_check,$(BUILD)/san,$(SANFLAGS),$(LIB))
	$(BUILD)/san/export_check $(BUILD)/san
	for e in $(EXAMPLES); do $(call run_doc,san,$$e) || exit 1; done

examples: $(EXAMPLES:%=$(BUILD)/plain/doc_%) $(EXAMPLES:%=$(BUILD)/san/doc_%)
	for e in $(EXAMPLES); do $(call run_doc,plain,$$e) || exit 1; done
	for e in $(EXAMPLES); do $(call run_doc,san,$$e) || exit 1; done

VALGRIND := valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite

valgrind:
	@if ! command -v valgrind >/dev/null 2>&1; then echo "== Valgrind not installed: skipped"; exit 0; fi; \
	$(MAKE) --no-print-directory $(addprefix $(BUILD)/vg/,$(PROGRAMS)) && \
	echo "== Valgrind (memcheck)" && \
	$(VALGRIND) $(BUILD)/vg/test_api && \
	$(VALGRIND) $(BUILD)/vg/test_sarsa_api && \
	$(VALGRIND) $(BUILD)/vg/test_ac_api && \
	$(VALGRIND) $(BUILD)/vg/dqn_cartpole --episodes 60 --out $(BUILD)/vg && \
	$(VALGRIND) $(BUILD)/vg/dqn_cartpole --episodes 60 --prioritized 1 && \
	$(VALGRIND) $(BUILD)/vg/sarsa_mountain_car && \
	$(VALGRIND) $(BUILD)/vg/ac_pendulum --agent td3 --steps 150 && \
	$(VALGRIND) $(BUILD)/vg/ac_pendulum --agent ddpg --steps 150 && \
	$(VALGRIND) $(BUILD)/vg/ac_pendulum --agent sac --steps 150 && \
	$(VALGRIND) $(BUILD)/vg/ppo_cartpole --steps 1024 && \
	$(VALGRIND) $(BUILD)/vg/export_gen $(BUILD)/vg && \
	for e in $(EXAMPLES); do $(call run_doc,vg,$$e,$(VALGRIND)) || exit 1; done

.SECONDARY:
.DELETE_ON_ERROR:
