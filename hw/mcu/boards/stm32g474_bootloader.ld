/* STM32G474 bootloader: the first 32 KiB (bank 1 pages 0-15); the application slot follows at
   0x08008000 (firmware/boot/README.md, "STM32G474"). The top 32 bytes of SRAM hold the boot flag
   (0x2001FFE0, the same address as on the F405: the G474's 128 KiB are contiguous). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 32K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K - 32
}
INCLUDE plantar_sections.ld
