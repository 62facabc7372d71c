/* LM3S6965 (lm3s6965evb in QEMU; Cortex-M3 without FPU, PSoC 5LP class): 256 KiB flash, 64 KiB SRAM. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
}
INCLUDE plantar_sections.ld
