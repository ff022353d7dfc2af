# The firmware for two boards, the Cortex-M4F (QEMU's mps2-an386, the
# library built for thumbv7em-none-eabihf) and the Cortex-M33 (mps2-an505,
# thumbv8m.main-none-eabihf), and its host-side references. Both libraries
# are plain `cargo build --target ...` builds: no flags.
#
#   make             every firmware image and host program (what run-tests needs)
#   make footprint   flash and RAM of the inference-only and training images
#   make clean
#
# Outputs go to ../target/firmware/: m4/*.elf and m33/*.elf (firmware) and
# their *.map, gen/ (the data gen_data makes on the host: policies, 10,000
# observations and outputs, closed-loop episodes, exported C sources),
# host/ (host builds).

ROOT     := ..
OUT      := $(ROOT)/target/firmware
GEN      := $(OUT)/gen
HOST     := $(OUT)/host
LIB_m4   := $(ROOT)/target/thumbv7em-none-eabihf/release/librlcore.a
LIB_m33  := $(ROOT)/target/thumbv8m.main-none-eabihf/release/librlcore.a
LIB_HOST := $(ROOT)/target/release/librlcore.a

# -ffp-contract=off everywhere: no a*b+c becomes a fused multiply-add
# unless the source says fmaf, so that host and microcontroller round alike.
WARN     := -std=c99 -Wall -Wextra -Werror
COMMON   := $(WARN) -O2 -ffp-contract=off -I$(ROOT)/include -I. -I$(ROOT)/ffi-tests -I$(GEN)

MCUCC    := arm-none-eabi-gcc
# Per board: the core, its linker script (memory map) and SysTick's
# instructions per tick (board.h).
ARCH_m4  := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
ARCH_m33 := -mcpu=cortex-m33 -mthumb -mfpu=fpv5-sp-d16 -mfloat-abi=hard -DBOARD_CLOCK_RESOLUTION=50u
LD_m4    := mps2_an386.ld
LD_m33   := mps2_an505.ld
# The board of an image is the name of its folder.
board    = $(notdir $(patsubst %/,%,$(dir $@)))
MCUCFLAGS = $(ARCH_$(board)) $(COMMON) -ffunction-sections -fdata-sections $(RUN_$(basename $(notdir $@)))
# No start files and no system-call stubs: there is no _sbrk, so nothing
# that needs a heap (malloc, stdio) can link.
MCULDFLAGS = $(ARCH_$(board)) -nostartfiles -T $(LD_$(board)) -Wl,--gc-sections -Wl,-z,noexecstack \
             --specs=nano.specs -Wl,-Map=$(basename $@).map
BOARD    := board_mps2.c print.c util.c

HOSTCC   := cc
HOSTCFLAGS := $(COMMON) -D_POSIX_C_SOURCE=200112L

GENERATED := $(GEN)/policy_data.c $(GEN)/vectors.c $(GEN)/episodes.c $(GEN)/exported_policy.c \
             $(GEN)/exported_shapes.c
HEADERS  := board.h util.h env.h episode.h gen_data.h portable_math.h $(ROOT)/ffi-tests/cartpole.h \
            $(ROOT)/include/rlcore.h mps2_an386.ld

IMAGES   := test_kernels test_infer test_loop train train_per train_sarsa train_td3 train_ppo bench infer_only \
            infer_only_export
BOARDS   := m4 m33

.PHONY: all footprint clean FORCE
all: $(foreach b,$(BOARDS),$(addprefix $(OUT)/$(b)/,$(addsuffix .elf,$(IMAGES)))) \
     $(HOST)/train $(HOST)/train_per $(HOST)/train_sarsa $(HOST)/train_td3 $(HOST)/train_ppo

# Cargo decides whether the libraries are stale; make then rebuilds what
# depends on them only if cargo changed them.
$(LIB_HOST): FORCE
	cd $(ROOT) && cargo build -p rlcore-capi --release --quiet
# The firmware's libraries leave out the agents' checkpoints
# (--no-default-features: no c-checkpoints), which no image uses: a
# program links every verb of the agent kinds it initialises, and
# checkpoints are the one large verb.
$(LIB_m4): FORCE
	cd $(ROOT) && cargo rustc -p rlcore-capi --release --quiet --target thumbv7em-none-eabihf --crate-type staticlib --no-default-features
$(LIB_m33): FORCE
	cd $(ROOT) && cargo rustc -p rlcore-capi --release --quiet --target thumbv8m.main-none-eabihf --crate-type staticlib --no-default-features

$(OUT) $(GEN) $(HOST) $(OUT)/m4 $(OUT)/m33:
	mkdir -p $@

# The host's half: data for the inference and closed-loop tests.
$(HOST)/gen_data: gen_data.c board_host.c print.c util.c $(HEADERS) $(LIB_HOST) | $(HOST)
	$(HOSTCC) $(HOSTCFLAGS) -o $@ gen_data.c board_host.c print.c util.c $(LIB_HOST) -lm

$(GENERATED) &: $(HOST)/gen_data | $(GEN)
	$(HOST)/gen_data $(GEN)

# The host builds of the training programs: the reference digests. The DQN
# run is a determinism check over 300 episodes (its criterion is reported,
# not required); SARSA(λ) must also meet the criterion. train_per is the
# same DQN with prioritised replay.
DQN_RUN := -DBUDGET_EPISODES=300 -DREQUIRE_CRITERION=0
PER_RUN := $(DQN_RUN) -DPRIORITIZED=1u
$(HOST)/train: train.c train_config.h board_host.c print.c util.c $(HEADERS) $(LIB_HOST) | $(HOST)
	$(HOSTCC) $(HOSTCFLAGS) $(DQN_RUN) -o $@ train.c board_host.c print.c util.c $(LIB_HOST) -lm
$(HOST)/train_per: train.c train_config.h board_host.c print.c util.c $(HEADERS) $(LIB_HOST) | $(HOST)
	$(HOSTCC) $(HOSTCFLAGS) $(PER_RUN) -o $@ train.c board_host.c print.c util.c $(LIB_HOST) -lm
$(HOST)/train_sarsa: train_sarsa.c board_host.c print.c util.c $(HEADERS) $(LIB_HOST) | $(HOST)
	$(HOSTCC) $(HOSTCFLAGS) -o $@ train_sarsa.c board_host.c print.c util.c $(LIB_HOST) -lm
$(HOST)/train_td3: train_td3.c board_host.c print.c util.c $(HEADERS) $(LIB_HOST) | $(HOST)
	$(HOSTCC) $(HOSTCFLAGS) -o $@ train_td3.c board_host.c print.c util.c $(LIB_HOST) -lm
$(HOST)/train_ppo: train_ppo.c board_host.c print.c util.c $(HEADERS) $(LIB_HOST) | $(HOST)
	$(HOSTCC) $(HOSTCFLAGS) -o $@ train_ppo.c board_host.c print.c util.c $(LIB_HOST) -lm

# Each image's own sources (besides the board's), and the extra flags of
# the training runs.
SRC_test_kernels := test_kernels.c
SRC_test_infer := test_infer.c $(GEN)/policy_data.c $(GEN)/vectors.c $(GEN)/exported_policy.c \
                  $(GEN)/exported_shapes.c
SRC_test_loop := test_loop.c $(GEN)/policy_data.c $(GEN)/episodes.c $(GEN)/exported_policy.c \
                 $(GEN)/exported_shapes.c
SRC_train := train.c train_config.h
SRC_train_per := train.c train_config.h
SRC_train_sarsa := train_sarsa.c
SRC_train_td3 := train_td3.c
SRC_train_ppo := train_ppo.c
SRC_bench := bench.c train_config.h $(GEN)/exported_policy.c
SRC_infer_only := infer_only.c $(GEN)/policy_data.c
SRC_infer_only_export := infer_only_export.c $(GEN)/exported_policy.c
RUN_train := $(DQN_RUN)
RUN_train_per := $(PER_RUN)

# Stack reserved per image (bytes): a little over twice the high-water mark
# each test prints (and checks).
STACK_test_kernels := 4096
STACK_test_infer := 4096
STACK_test_loop := 4096
STACK_train := 8192
STACK_train_per := 8192
STACK_train_sarsa := 4096
STACK_train_td3 := 26624
STACK_train_ppo := 16384
STACK_bench := 8192
STACK_infer_only := 6144
STACK_infer_only_export := 1536
stack = -Wl,--defsym=STACK_SIZE=$(STACK_$(basename $(notdir $@)))

# Every image's RAM must fit in the issue's 192 KiB (sections.ld checks).
.SECONDEXPANSION:
$(OUT)/%.elf: $$(SRC_$$(notdir $$*)) $(BOARD) $(HEADERS) sections.ld mps2_an505.ld \
              $$(LIB_$$(*D)) Makefile | $(OUT)/$$(*D)
	$(MCUCC) $(MCUCFLAGS) $(MCULDFLAGS) $(stack) -o $@ $(filter %.c,$^) $(LIB_$(board))

# The inference-only images carry no training code: the exported one does
# not even link the library.
$(OUT)/%/infer_only_export.elf: infer_only_export.c $(GEN)/exported_policy.c board_mps2.c print.c \
                                $(HEADERS) sections.ld mps2_an505.ld Makefile | $(OUT)/%
	$(MCUCC) $(MCUCFLAGS) $(MCULDFLAGS) $(stack) -o $@ $(filter %.c,$^)

footprint: all
	./footprint

clean:
	rm -rf $(OUT)

.SECONDARY:
