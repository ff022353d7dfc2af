/* The sections every image shares, after a board's MEMORY (mps2_an386.ld,
 * mps2_an505.ld): FLASH holds the vector table (read at reset), code and
 * constants; RAM the stack, .data and .bss.
 *
 * RAM is limited to RAM_LIMIT bytes (192 KiB by default; the Makefile may
 * pass --defsym=RAM_LIMIT=...): the stack, .data and .bss must all fit in
 * it or the link fails, so the issue's RAM budget is checked by the linker.
 * The stack comes first, at the bottom of RAM, and grows down towards the
 * start of the region; board_mps2.c paints it so that the firmware can
 * report (and check) its high-water mark. */

RAM_LIMIT = DEFINED(RAM_LIMIT) ? RAM_LIMIT : 192K;
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 16K;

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
