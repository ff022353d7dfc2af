/* Memory map of the Arm MPS2 board with the AN505 image (Cortex-M33 with
 * the Security Extension and its FPU), as QEMU's `-M mps2-an505` models
 * it. The core starts in the secure state with its vector table at
 * 0x10000000 (VTOR_S), the secure alias of the 4 MiB ZBT SSRAM 1, which
 * the images treat as flash; data goes to ZBT SSRAM 2 and 3 (2 MiB each,
 * contiguous) at their secure alias 0x38000000. The memory protection
 * controllers in front of the SSRAMs come out of reset with every block
 * secure, so secure code needs no set-up to use them. */

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x10000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x38000000, LENGTH = 4M
}

INCLUDE sections.ld
