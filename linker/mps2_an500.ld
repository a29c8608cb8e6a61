/* Linker script of the mps2-an500 board (Arm MPS2 FPGA image AN500: Cortex-M7 with FPv5-D16),
 * as QEMU's machine "mps2-an500" models it. Used by every board image (coop_add_board_image in
 * platform/mps2_an500/CMakeLists.txt); startup code: platform/mps2_an500/startup.c.
 *
 * Memory: code and the vector table at 0x00000000 (4 MiB), RAM at 0x20000000 (4 MiB).
 * RAM layout, from its bottom:
 *   .stack    the main stack (COOP_STACK_SIZE, default 64 KiB), lowest in RAM: an overflow runs off
 *             the start of RAM (into the board's reserved region below it), never over .data or .bss.
 *             The reset handler paints it with a pattern; its lowest COOP_STACK_GUARD bytes are a
 *             guard band the self-test checks, and coop_platform_stack_used() reports the high-water mark.
 *   .data     initialised variables (loaded from flash by the reset handler)
 *   .buffers  static work buffers (COOP_STATIC_BUFFER, input sections .bss.coop_buffers*), zeroed
 *   .bss      zero-initialised variables, zeroed
 * There is NO heap: nothing follows .bss, no symbol marks a heap and no _sbrk exists in any image, so
 * malloc, operator new or anything in newlib that allocates fails at link time ("undefined reference
 * to `_sbrk'"). The test coop_board_heap_is_link_error shows it.
 */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M   /* ZBT SSRAM1 on the board: code, constants, vectors */
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M   /* ZBT SSRAM2/3: stack, data, buffers, bss */
}

COOP_STACK_SIZE  = DEFINED(COOP_STACK_SIZE) ? COOP_STACK_SIZE : 64K;
COOP_STACK_GUARD = 256;

SECTIONS
{
  /* The vector table must be the first thing in flash: word 0 is the initial SP, word 1 the reset handler. */
  .vectors ORIGIN(FLASH) :
  {
    __vectors_start = .;
    KEEP(*(.vectors))
    __vectors_end = .;
  } > FLASH

  .text :
  {
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    KEEP(*(.init))
    KEEP(*(.fini))
  } > FLASH

  .rodata : ALIGN(8)
  {
    *(.rodata .rodata.* .gnu.linkonce.r.*)
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  /* Constructor and destructor tables, run by __libc_init_array from the reset handler. */
  .preinit_array : ALIGN(4)
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array*))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > FLASH
  .init_array : ALIGN(4)
  {
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array*))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > FLASH
  .fini_array : ALIGN(4)
  {
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array*))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > FLASH

  __flash_end = .;

  /* ---- RAM ---- */
  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_start = .;
    __stack_guard_end = . + COOP_STACK_GUARD;
    . = . + COOP_STACK_SIZE;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .buffers (NOLOAD) : ALIGN(16)
  {
    __buffers_start = .;
    *(.bss.coop_buffers .bss.coop_buffers.*)
    . = ALIGN(16);
    __buffers_end = .;
  } > RAM

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  __ram_end_used = .;
  /* No heap section, no "end"/"_end" symbol: see the header of this file. */

  ASSERT(__vectors_start == 0, "the vector table must be at address 0")
  ASSERT(__stack_top - __stack_start >= 4096, "COOP_STACK_SIZE below 4 KiB")

  /* Debug and attribute sections (not loaded). */
  .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
  .comment 0 : { *(.comment) }
  .debug_info 0 : { *(.debug_info .gnu.linkonce.wi.*) }
  .debug_abbrev 0 : { *(.debug_abbrev) }
  .debug_line 0 : { *(.debug_line .debug_line.* .debug_line_end) }
  .debug_str 0 : { *(.debug_str) }
  .debug_aranges 0 : { *(.debug_aranges) }
  .debug_ranges 0 : { *(.debug_ranges) }
  .debug_rnglists 0 : { *(.debug_rnglists) }
  .debug_loclists 0 : { *(.debug_loclists) }
  .debug_frame 0 : { *(.debug_frame) }
  .debug_loc 0 : { *(.debug_loc) }
}
