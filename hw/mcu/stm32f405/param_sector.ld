/* Added to the link of a motor-driver image (implicit linker script): the image must end below
   flash sector 11 (0x080E0000, RM0090 §3.3 Table 5), which FlashSectorStorage erases. */
ASSERT(__data_load + (__data_end - __data_start) <= 0x080E0000,
       "image reaches flash sector 11 (parameter storage)")
