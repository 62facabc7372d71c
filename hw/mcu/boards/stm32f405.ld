/* STM32F405 (netduinoplus2 in QEMU; ODrive-class MCU): 1 MiB flash, 128 KiB SRAM. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
INCLUDE plantar_sections.ld
