/* STM32F407VG: 1 MiB of flash in sectors 0-11, 192 KiB of RAM (the first
   128 KiB contiguous; the 64 KiB CCM at 0x10000000 is left unused). */
MEMORY
{
  /* Sectors 0-10: the firmware. */
  FLASH : ORIGIN = 0x08000000, LENGTH = 896K
  /* Sector 11 (128 KiB), on its own: flashing a plan erases nothing else. */
  PLAN  : ORIGIN = 0x080E0000, LENGTH = 128K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}

__plan_start = ORIGIN(PLAN);
__plan_end = ORIGIN(PLAN) + LENGTH(PLAN);
