/* The sections of every coop board image, shared by the board linker scripts (mps2_an500.ld, stm32h7.ld).
 * A board script defines MEMORY and four region aliases, then INCLUDEs this file:
 *   CODE  non-volatile code memory: vector table, code, constants, load images of initialised sections
 *   ITCM  tightly coupled instruction memory: hot code (.itcm_text), copied from CODE at reset
 *   DTCM  tightly coupled data memory: the main stack (lowest, with a painted guard band) and hot data
 *         (.dtcm_data initialised from CODE, .dtcm_bss zeroed)
 *   SRAM  general RAM: .data, the large static work buffers (.buffers) and .bss
 *   SIMRAM where a test image's simulated world goes (.sim)
 * A board without TCMs aliases ITCM to CODE and DTCM to SRAM (mps2_an500.ld): the layout stays the same and
 * the reset handler's copies become no-ops (load address = run address).
 *
 * What goes where (the code marks it, coop/platform/board.h):
 *   COOP_ITCM_CODE  -> .itcm_text.*   the timer interrupt, the cycle clock (plus the control-path objects of
 *                                     the core listed below: impedance law, task space, rigid-body algorithms)
 *   COOP_DTCM_BSS   -> .dtcm_bss.*    small hot state (timer counters, tick statistics)
 *   COOP_DTCM_DATA  -> .dtcm_data.*
 *   COOP_STATIC_BUFFER(name) -> .bss.coop_buffers.* -> .buffers in SRAM (the controller, demonstration
 *                                     buffers, phase grid: far larger than any DTCM)
 * There is NO heap: nothing follows .bss, no symbol marks a heap, no _sbrk exists in any image, so malloc,
 * operator new or anything in newlib that allocates fails at link time ("undefined reference to `_sbrk'").
 *
 * Symbols for the reset handler (platform/mps2_an500/startup.c): __vectors_start, __itcm_{start,end,load},
 * __stack_{start,guard_end,top}, __dtcm_data_{start,end,load}, __dtcm_bss_{start,end},
 * __data_{start,end,load}, __buffers_{start,end}, __sim_{start,end}, __bss_{start,end}.
 */
ENTRY(Reset_Handler)

COOP_STACK_SIZE  = DEFINED(COOP_STACK_SIZE) ? COOP_STACK_SIZE : 64K;
COOP_STACK_GUARD = 256;

SECTIONS
{
  /* The vector table first in code memory (VTOR needs 128-byte alignment for 48 entries; 256 here). */
  .vectors ORIGIN(CODE) : ALIGN(256)
  {
    __vectors_start = .;
    KEEP(*(.vectors))
    __vectors_end = .;
  } > CODE

  .text :
  {
    /* everything but the hot code below (.itcm_text: ld gives an input section to the first rule matching it) */
    EXCLUDE_FILE(*libcoop_core.a:impedance.cpp.o* *libcoop_core.a:bimanual_task_space.cpp.o*
                 *libcoop_core.a:algorithms.cpp.o*) *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    KEEP(*(.init))
    KEEP(*(.fini))
  } > CODE

  .rodata : ALIGN(8)
  {
    *(.rodata .rodata.* .gnu.linkonce.r.*)
  } > CODE

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > CODE

  /* Constructor and destructor tables, run by __libc_init_array from the reset handler. */
  .preinit_array : ALIGN(4)
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array*))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > CODE
  .init_array : ALIGN(4)
  {
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array*))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > CODE
  .fini_array : ALIGN(4)
  {
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array*))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > CODE

  /* ---- hot code: ITCM (run address), loaded from CODE by the reset handler ---- */
  .itcm_text : ALIGN(8)
  {
    __itcm_start = .;
    *(.itcm_text .itcm_text.*)
    /* The control path of the core, by object file (the linker sees no attribute in library code):
     * the impedance law, the bimanual task space, the rigid-body algorithms (CRBA, RNEA, Jacobians). */
    *libcoop_core.a:impedance.cpp.o*(.text .text.*)
    *libcoop_core.a:bimanual_task_space.cpp.o*(.text .text.*)
    *libcoop_core.a:algorithms.cpp.o*(.text .text.*)
    . = ALIGN(8);
    __itcm_end = .;
  } > ITCM AT > CODE
  __itcm_load = LOADADDR(.itcm_text);

  /* ---- DTCM: the stack lowest (an overflow leaves the memory instead of overwriting data), hot data ---- */
  .stack (NOLOAD) : ALIGN(256)  /* the MPU guard region over the lowest COOP_STACK_GUARD bytes: aligned to its size */
  {
    __stack_start = .;
    __stack_guard_end = . + COOP_STACK_GUARD;
    . = . + COOP_STACK_SIZE;
    . = ALIGN(8);
    __stack_top = .;
  } > DTCM

  .dtcm_data : ALIGN(8)
  {
    __dtcm_data_start = .;
    *(.dtcm_data .dtcm_data.*)
    . = ALIGN(8);
    __dtcm_data_end = .;
  } > DTCM AT > CODE
  __dtcm_data_load = LOADADDR(.dtcm_data);

  .dtcm_bss (NOLOAD) : ALIGN(8)
  {
    __dtcm_bss_start = .;
    *(.dtcm_bss .dtcm_bss.*)
    . = ALIGN(8);
    __dtcm_bss_end = .;
  } > DTCM

  /* ---- general RAM ---- */
  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(8);
    __data_end = .;
  } > SRAM AT > CODE
  __data_load = LOADADDR(.data);
  __flash_end = __data_load + SIZEOF(.data);

  .buffers (NOLOAD) : ALIGN(16)
  {
    __buffers_start = .;
    *(.bss.coop_buffers .bss.coop_buffers.*)
    . = ALIGN(16);
    __buffers_end = .;
  } > SRAM

  /* The simulated world of a test image (model plant, co-worker: COOP_SIM_OBJECT in tests/board), kept
   * apart so the memory report can tell the firmware's RAM from the stand-in for the robot and person;
   * region SIMRAM (mps2-an500: the RAM; STM32H7: the D2 SRAM). Zeroed at reset. */
  .sim (NOLOAD) : ALIGN(16)
  {
    __sim_start = .;
    *(.bss.coop_sim .bss.coop_sim.*)
    . = ALIGN(16);
    __sim_end = .;
  } > SIMRAM

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > SRAM

  __ram_end_used = .;
  /* No heap section, no "end"/"_end" symbol: see the header of this file. */

  ASSERT(__stack_top - __stack_start >= 4096, "COOP_STACK_SIZE below 4 KiB")
  ASSERT((__stack_start & (COOP_STACK_GUARD - 1)) == 0, "the stack guard (an MPU region) must be aligned to its size")
  ASSERT((__vectors_start & 0xFF) == 0, "the vector table must be 256-byte aligned for VTOR")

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
