# A CMake project that uses an installed rlcore (scripts/install) as a
# user's would; scripts/check-install configures, builds and runs it.
#
#   cmake -S ffi-tests/install -B build -DCMAKE_PREFIX_PATH=PREFIX
#       consumer (rlcore::rlcore, the static library) and consumer_shared
#       (rlcore::rlcore_shared)
#   cmake -S ffi-tests/install -B build-m4 -DCMAKE_PREFIX_PATH=PREFIX-M4
#         -DCMAKE_TOOLCHAIN_FILE=firmware/cmake/arm-none-eabi.cmake
#         -DRLCORE_BOARD_DIR=firmware
#       consumer.elf for QEMU's mps2-an386 (Cortex-M4F), with the
#       firmware's start-up code, semihosting output and linker script;
#       with -DRLCORE_ARM_CPU=cortex-m33 -DRLCORE_BOARD_LD=mps2_an505.ld,
#       for the mps2-an505 (Cortex-M33)
cmake_minimum_required(VERSION 3.13)
project(rlcore_consumer C)

find_package(rlcore 0.1 REQUIRED)

add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE rlcore::rlcore)
set(warnings -Wall -Wextra -Wpedantic -Werror)

if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(RLCORE_BOARD_DIR "" CACHE PATH "firmware/ of the rlcore repository (board_mps2.c, linker scripts)")
  if(NOT EXISTS "${RLCORE_BOARD_DIR}/board_mps2.c")
    message(FATAL_ERROR "set RLCORE_BOARD_DIR to rlcore's firmware/ directory")
  endif()
  target_sources(consumer PRIVATE "${RLCORE_BOARD_DIR}/board_mps2.c" "${RLCORE_BOARD_DIR}/print.c")
  target_include_directories(consumer PRIVATE "${RLCORE_BOARD_DIR}")
  target_compile_definitions(consumer PRIVATE RLCORE_CONSUMER_BOARD)
  # The board's own start-up code and memory map (firmware/Makefile links
  # its images the same way); each board's script includes sections.ld.
  set(RLCORE_BOARD_LD mps2_an386.ld CACHE STRING "the board's linker script in RLCORE_BOARD_DIR")
  target_link_options(consumer PRIVATE -nostartfiles "-L${RLCORE_BOARD_DIR}"
    "-T${RLCORE_BOARD_DIR}/${RLCORE_BOARD_LD}" -Wl,-z,noexecstack)
  set_target_properties(consumer PROPERTIES SUFFIX .elf C_STANDARD 99 C_EXTENSIONS OFF)
  target_compile_options(consumer PRIVATE ${warnings})
else()
  add_executable(consumer_shared consumer.c)
  target_link_libraries(consumer_shared PRIVATE rlcore::rlcore_shared)
  foreach(program consumer consumer_shared)
    set_target_properties(${program} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
    target_compile_options(${program} PRIVATE ${warnings})
  endforeach()
endif()
