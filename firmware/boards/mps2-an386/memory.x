/* mps2-an386 as QEMU emulates it: 4 MiB of SSRAM at 0 stands in for flash. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 192K
  /* The plan store: two slots and the journal (gwn_firmware::store),
     loaded on its own; the firmware writes it as flash (erase, then write). */
  PLAN  : ORIGIN = 0x00030000, LENGTH = 64K
  /* The benchmark firmware's run count (one u32), loaded on its own. */
  BENCH : ORIGIN = 0x00040000, LENGTH = 4K
  /* The public keys the controller trusts (gwn_firmware::keyring), written
     once; blank: it runs unsigned plans. */
  KEYS  : ORIGIN = 0x00041000, LENGTH = 4K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}

__plan_start = ORIGIN(PLAN);
/* The store's erase unit: that of its flash model (store::ram). */
__plan_erase = 4K;
__plan_end = ORIGIN(PLAN) + LENGTH(PLAN);
__bench_config = ORIGIN(BENCH);
__keys_start = ORIGIN(KEYS);
__keys_end = ORIGIN(KEYS) + LENGTH(KEYS);
