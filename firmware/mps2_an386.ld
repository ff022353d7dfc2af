/* Memory map of the Arm MPS2 board with the AN386 image (Cortex-M4F), as
 * QEMU's `-M mps2-an386` models it: 4 MiB of ZBT SSRAM at 0x00000000, which
 * this script treats as flash (code, constants, the vector table read at
 * reset), and 4 MiB of ZBT SSRAM at 0x20000000, the data memory.
 *
 * RAM is limited to RAM_LIMIT bytes (192 KiB by default; the Makefile may
 * pass --defsym=RAM_LIMIT=...): the stack, .data and .bss must all fit in
 * it or the link fails, so the issue's RAM budget is checked by the linker.
 * The stack comes first, at the bottom of RAM, and grows down towards the
 * start of the region; startup.c paints it so that the firmware can report
 * (and check) its high-water mark. */

RAM_LIMIT = DEFINED(RAM_LIMIT) ? RAM_LIMIT : 192K;
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 16K;

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(reset_handler)

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
  } > FLASH

  .rodata :
  {
    . = ALIGN(4);
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx :
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_bottom = .;
    . += STACK_SIZE;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  .data :
  {
    . = ALIGN(8);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(8);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  __ram_used = __bss_end - ORIGIN(RAM);
  ASSERT(__ram_used <= RAM_LIMIT, "RAM (.stack + .data + .bss) exceeds RAM_LIMIT")

  /DISCARD/ : { *(.ARM.attributes.discard) }
}
