/* STM32F407VG: 1 MiB of flash in sectors 0-11, 192 KiB of RAM (the first
   128 KiB contiguous; the 64 KiB CCM at 0x10000000 is left unused). */
MEMORY
{
  /* Sectors 0-7 (4 of 16 KiB, one of 64 KiB, 3 of 128 KiB): the firmware. */
  FLASH : ORIGIN = 0x08000000, LENGTH = 512K
  /* Sectors 8-11 (128 KiB each), the plan store: slot 0 (sector 8), slot 1
     (sector 9), the journal's two units (10, 11). Flashing a plan erases
     nothing else. */
  PLAN  : ORIGIN = 0x08080000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}

__plan_start = ORIGIN(PLAN);
__plan_end = ORIGIN(PLAN) + LENGTH(PLAN);
/* The store's erase unit: the HAL erases 128 KiB sectors. */
__plan_erase = 128K;
