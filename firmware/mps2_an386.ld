/* Memory map of the Arm MPS2 board with the AN386 image (Cortex-M4F), as
 * QEMU's `-M mps2-an386` models it: 4 MiB of ZBT SSRAM at 0x00000000, which
 * the images treat as flash (code, constants, the vector table read at
 * reset), and 4 MiB of ZBT SSRAM at 0x20000000, the data memory. */

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

INCLUDE sections.ld
