/* Linker script of the mps2-an500 board (Arm MPS2 FPGA image AN500: Cortex-M7 with FPv5-D16), as QEMU's
 * machine "mps2-an500" models it. Used by every board image of the default memory map
 * (coop_add_board_image in platform/mps2_an500/CMakeLists.txt, COOP_BOARD_MEMORY_MAP=mps2_an500); the
 * sections are those of every board (linker/coop_sections.ld); startup: platform/mps2_an500/startup.c.
 *
 * Memory: code and the vector table at 0x00000000 (4 MiB), RAM at 0x20000000 (4 MiB). QEMU models no
 * TCM split, so ITCM is the code memory and DTCM the bottom of the RAM: hot code and data are still
 * collected in their own output sections (.itcm_text, .stack + .dtcm_*), in the order a real M7 board
 * would place them (linker/stm32h7.ld), and the reset handler's TCM copies are no-ops here.
 * RAM layout, from its bottom:
 *   .stack     the main stack (COOP_STACK_SIZE, default 64 KiB; coop-board: 32 KiB), lowest in RAM: an
 *              overflow runs off the start of RAM (into the board's reserved region below it), never over
 *              data. The reset handler paints it with a pattern; its lowest COOP_STACK_GUARD bytes are a
 *              guard band, and coop_platform_stack_used() reports the high-water mark.
 *   .dtcm_data, .dtcm_bss   hot data (COOP_DTCM_DATA, COOP_DTCM_BSS)
 *   .data      initialised variables (loaded from flash by the reset handler)
 *   .buffers   static work buffers (COOP_STATIC_BUFFER, input sections .bss.coop_buffers*), zeroed
 *   .bss       zero-initialised variables, zeroed
 * There is NO heap (linker/coop_sections.ld); the test coop_board_heap_is_link_error shows it.
 */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M   /* ZBT SSRAM1 on the board: code, constants, vectors */
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M   /* ZBT SSRAM2/3: stack, data, buffers, bss */
}

REGION_ALIAS("CODE", FLASH);
REGION_ALIAS("ITCM", FLASH);
REGION_ALIAS("DTCM", RAM);
REGION_ALIAS("SRAM", RAM);
REGION_ALIAS("SIMRAM", RAM);

INCLUDE coop_sections.ld

ASSERT(__vectors_start == 0, "the vector table must be at address 0 (the mps2-an500 boots from VTOR = 0)")
