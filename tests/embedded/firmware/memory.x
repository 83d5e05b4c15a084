/* Memory of QEMU's mps2-an386 (Cortex-M4F), which QEMU models with the
 * AN385 map (hw/arm/mps2.c in QEMU's source, shared case for AN385/AN386):
 *   0x00000000..0x003fffff  ZBT SSRAM1, 4 MiB: code; the vector table sits
 *                           at its base, where VTOR points after reset
 *   0x20000000..0x203fffff  ZBT SSRAM2&3, 4 MiB: data, bss, stack
 * QEMU always maps the low 16 KiB to SSRAM1 (zbt_boot_ctrl = 0). The ELF
 * is loaded by QEMU's -kernel straight into these RAMs. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
