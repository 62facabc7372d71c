/* STM32G474 application behind the bootloader: slot 0x08008000..0x0807F000 (476 KiB, across
   both banks), 512-byte image header region first, the vector table at 0x08008200 (VTOR: 118
   vectors need 512-byte alignment); the parameter pages follow. RAM as the bootloader's. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08008200, LENGTH = 0x0807F000 - 0x08008200
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K - 32
}
INCLUDE plantar_sections.ld
