/* Linker script of an STM32H7-class board (STM32H743/H753: Cortex-M7 at up to 480 MHz with FPv5-D16),
 * selected with COOP_BOARD_MEMORY_MAP=stm32h7 (preset board-h7). The sections are those of every board
 * (linker/coop_sections.ld); docs/porting.md tells what else such a board needs (clock tree, the timer,
 * the transport) - the image built with this map links and is size-checked, it is not run (QEMU 7.2 has
 * no STM32H7 machine).
 *
 * Memory (RM0433):
 *   FLASH    0x08000000  2 MiB   bank 1 + 2: vector table (VTOR = 0x08000000), code, constants, load images
 *   ITCM     0x00000000  64 KiB  zero-wait instruction memory: .itcm_text (hot code), copied at reset
 *   DTCM     0x20000000  128 KiB zero-wait data memory: the main stack (lowest, painted, guard band),
 *                                .dtcm_data, .dtcm_bss (CPU only: no DMA from D2 peripherals)
 *   AXI SRAM 0x24000000  512 KiB .data, .buffers (the controller and its tables), .bss
 *   SRAM1-3  0x30000000  288 KiB D2 domain: Ethernet / FDCAN DMA buffers of a transport (unused here)
 *   SRAM4    0x38000000  64 KiB  D3 domain, backup SRAM: not used
 * Caches: code in flash runs through the 16 KiB I-cache; AXI SRAM through the 16 KiB D-cache. DMA buffers
 * of a transport belong in SRAM1-3 with an MPU region marked non-cacheable (docs/porting.md).
 */
MEMORY
{
  FLASH    (rx)  : ORIGIN = 0x08000000, LENGTH = 2M
  ITCMRAM  (rwx) : ORIGIN = 0x00000000, LENGTH = 64K
  DTCMRAM  (rw)  : ORIGIN = 0x20000000, LENGTH = 128K
  AXISRAM  (rw)  : ORIGIN = 0x24000000, LENGTH = 512K
  D2SRAM   (rw)  : ORIGIN = 0x30000000, LENGTH = 288K
}

REGION_ALIAS("CODE", FLASH);
REGION_ALIAS("ITCM", ITCMRAM);
REGION_ALIAS("DTCM", DTCMRAM);
REGION_ALIAS("SRAM", AXISRAM);
REGION_ALIAS("SIMRAM", D2SRAM);

INCLUDE coop_sections.ld
