# A CMake toolchain file for a Cortex-M4F or Cortex-M33 with its FPU (hard
# float), arm-none-eabi-gcc and newlib-nano: what a firmware project needs
# to link rlcore's static library for thumbv7em-none-eabihf or
# thumbv8m.main-none-eabihf (docs/c-api.md, "For a microcontroller").
#
#   scripts/install --target thumbv7em-none-eabihf --prefix /opt/rlcore-m4
#   cmake -S app -B build -DCMAKE_TOOLCHAIN_FILE=/path/to/arm-none-eabi.cmake \
#         -DCMAKE_PREFIX_PATH=/opt/rlcore-m4
#
# and -DRLCORE_ARM_CPU=cortex-m33 with the thumbv8m.main-none-eabihf
# install. The project brings its own start-up code and linker script
# (ffi-tests/install/CMakeLists.txt links firmware/board_mps2.c with
# -nostartfiles and a board's linker script). The float ABI must be hard,
# as the Rust targets' "eabihf" says, or the link fails.

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)

set(RLCORE_ARM_CPU cortex-m4 CACHE STRING "cortex-m4 (thumbv7em-none-eabihf) or cortex-m33 (thumbv8m.main-none-eabihf)")
# CMake's compiler checks read this file again, in projects of their own.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES RLCORE_ARM_CPU)
if(RLCORE_ARM_CPU STREQUAL "cortex-m4")
  set(RLCORE_ARM_FPU fpv4-sp-d16)
elseif(RLCORE_ARM_CPU STREQUAL "cortex-m33")
  set(RLCORE_ARM_FPU fpv5-sp-d16)
else()
  message(FATAL_ERROR "RLCORE_ARM_CPU is cortex-m4 or cortex-m33, not ${RLCORE_ARM_CPU}")
endif()
set(RLCORE_ARM_FLAGS "-mcpu=${RLCORE_ARM_CPU} -mthumb -mfpu=${RLCORE_ARM_FPU} -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${RLCORE_ARM_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${RLCORE_ARM_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${RLCORE_ARM_FLAGS}")
# newlib-nano supplies memcpy, memset and bcmp, all the library needs
# from a C library besides abort (which the firmware defines).
set(CMAKE_EXE_LINKER_FLAGS_INIT "${RLCORE_ARM_FLAGS} --specs=nano.specs -Wl,--gc-sections")

# No executable links without the project's linker script, so CMake tests
# the compiler by building a static library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Programs (code generators, tests) run on the host. Packages come from
# CMAKE_PREFIX_PATH as usual: an rlcore installed for the host that CMake
# meets there or in /usr/local is refused by its rlcoreConfigVersion.cmake
# (64-bit pointers), and the search goes on to the Cortex-M one.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
