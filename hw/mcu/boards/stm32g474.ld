/* STM32G474 (RM0440 §2.2: 512 KiB flash in two 256 KiB banks; SRAM1 80 KiB + SRAM2 16 KiB +
   CCM SRAM 32 KiB aliased at 0x20018000: 128 KiB contiguous from 0x20000000). The last 4 KiB of
   flash (bank 2 pages 126-127) hold the parameters (FlashPageStorage), so the image ends below. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 512K - 4K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
INCLUDE plantar_sections.ld
