# The Cortex-M4F firmware (QEMU's mps2-an386) and its host-side references.
#
#   make             every firmware image and host program (what run-tests needs)
#   make footprint   flash and RAM of the inference-only and training images
#   make clean
#
# Outputs go to ../target/firmware/: *.elf (firmware), *.map, gen/ (the data
# gen_data makes on the host: policies, 10,000 observations and outputs,
# closed-loop episodes, exported C sources), host/ (host builds).

ROOT     := ..
OUT      := $(ROOT)/target/firmware
GEN      := $(OUT)/gen
HOST     := $(OUT)/host
LIB_M4   := $(ROOT)/target/thumbv7em-none-eabihf/release/librlcore.a
LIB_HOST := $(ROOT)/target/release/librlcore.a

# -ffp-contract=off everywhere: no a*b+c becomes a fused multiply-add
# unless the source says fmaf, so that host and M4F round alike.
WARN     := -std=c99 -Wall -Wextra -Werror
COMMON   := $(WARN) -O2 -ffp-contract=off -I$(ROOT)/include -I. -I$(ROOT)/ffi-tests -I$(GEN)

M4CC     := arm-none-eabi-gcc
M4SIZE   := arm-none-eabi-size
ARCH     := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
M4CFLAGS := $(ARCH) $(COMMON) -ffunction-sections -fdata-sections
# No start files and no system-call stubs: there is no _sbrk, so nothing
# that needs a heap (malloc, stdio) can link.
M4LDFLAGS = $(ARCH) -nostartfiles -T mps2_an386.ld -Wl,--gc-sections -Wl,-z,noexecstack \
            --specs=nano.specs -Wl,-Map=$(basename $@).map
BOARD    := board_mps2.c print.c util.c

HOSTCC   := cc
HOSTCFLAGS := $(COMMON) -D_POSIX_C_SOURCE=200112L

GENERATED := $(GEN)/policy_data.c $(GEN)/vectors.c $(GEN)/episodes.c $(GEN)/exported_policy.c \
             $(GEN)/exported_shapes.c
HEADERS  := board.h util.h env.h episode.h gen_data.h portable_math.h $(ROOT)/ffi-tests/cartpole.h \
            $(ROOT)/include/rlcore.h mps2_an386.ld

IMAGES   := test_kernels test_infer test_loop train train_per train_sarsa train_td3 bench infer_only \
            infer_only_export

.PHONY: all footprint clean FORCE
all: $(addprefix $(OUT)/,$(addsuffix .elf,$(IMAGES))) $(HOST)/train $(HOST)/train_per $(HOST)/train_sarsa \
     $(HOST)/train_td3

# Cargo decides whether the libraries are stale; make then rebuilds what
# depends on them only if cargo changed them.
$(LIB_HOST): FORCE
	cd $(ROOT) && cargo build -p rlcore --release --quiet
$(LIB_M4): FORCE
	cd $(ROOT) && cargo build -p rlcore --release --quiet --target thumbv7em-none-eabihf

$(OUT) $(GEN) $(HOST):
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

$(OUT)/test_kernels.elf: test_kernels.c
$(OUT)/test_infer.elf: test_infer.c $(GEN)/policy_data.c $(GEN)/vectors.c $(GEN)/exported_policy.c \
                       $(GEN)/exported_shapes.c
$(OUT)/test_loop.elf: test_loop.c $(GEN)/policy_data.c $(GEN)/episodes.c $(GEN)/exported_policy.c \
             $(GEN)/exported_shapes.c
$(OUT)/train.elf: train.c train_config.h
$(OUT)/train.elf: M4CFLAGS += $(DQN_RUN)
$(OUT)/train_per.elf: train.c train_config.h
$(OUT)/train_per.elf: M4CFLAGS += $(PER_RUN)
$(OUT)/train_sarsa.elf: train_sarsa.c
$(OUT)/train_td3.elf: train_td3.c
$(OUT)/bench.elf: bench.c train_config.h $(GEN)/exported_policy.c
$(OUT)/infer_only.elf: infer_only.c $(GEN)/policy_data.c
$(OUT)/infer_only_export.elf: infer_only_export.c $(GEN)/exported_policy.c

# Stack reserved per image (bytes): a little over twice the high-water mark
# each test prints (and checks).
STACK_test_kernels := 4096
STACK_test_infer := 4096
STACK_test_loop := 4096
STACK_train := 8192
STACK_train_per := 8192
STACK_train_sarsa := 4096
STACK_train_td3 := 26624
STACK_bench := 8192
STACK_infer_only := 6144
STACK_infer_only_export := 1536
stack = -Wl,--defsym=STACK_SIZE=$(STACK_$(basename $(notdir $@)))

# Every image's RAM must fit in the issue's 192 KiB (mps2_an386.ld checks).
$(OUT)/%.elf: $(BOARD) $(HEADERS) $(LIB_M4) Makefile | $(OUT)
	$(M4CC) $(M4CFLAGS) $(M4LDFLAGS) $(stack) -o $@ $(filter %.c,$^) $(LIB_M4)

# The inference-only images carry no training code: the exported one does
# not even link the library.
$(OUT)/infer_only_export.elf: infer_only_export.c $(GEN)/exported_policy.c board_mps2.c print.c $(HEADERS) Makefile | $(OUT)
	$(M4CC) $(M4CFLAGS) $(M4LDFLAGS) $(stack) -o $@ $(filter %.c,$^)

footprint: all
	./footprint

clean:
	rm -rf $(OUT)

.SECONDARY:
