/* Startup of the mps2-an500 board (Cortex-M7, FPv5-D16): vector table, reset handler, fault
 * handlers. Memory layout and symbols: linker/mps2_an500.ld.
 *
 * Reset: enable the FPU (CPACR, before any floating-point instruction can run), copy .data from
 * flash, zero .buffers and .bss, paint the stack, enable the separate fault exceptions, run the
 * constructors (__libc_init_array; _init/_fini are defined here because -nostartfiles drops crti),
 * (before .data: copy hot code to ITCM and hot data to DTCM when the board has them, set VTOR),
 * call main and end with its return value through semihosting (coop_platform_exit).
 * Faults: report the fault, the stacked PC/LR and the fault status registers over semihosting,
 * then exit with code 128 + exception number (HardFault: 131, MemManage 132, BusFault 133,
 * UsageFault 134), so QEMU stops and the test fails. Stack overflow: the MPU's no-access region over
 * the stack's guard band faults the first push into it; the handler reports "stack overflow" from a
 * fresh stack and exits with 132. */
#include <stdint.h>
#include <string.h>

#include "coop/platform/console.h"
#include "semihosting.h"

extern uint32_t __vectors_start[];
extern uint32_t __itcm_start[], __itcm_end[], __itcm_load[];
extern uint32_t __stack_start[], __stack_guard_end[], __stack_top[];
extern uint32_t __dtcm_data_start[], __dtcm_data_end[], __dtcm_data_load[];
extern uint32_t __dtcm_bss_start[], __dtcm_bss_end[];
extern uint32_t __data_start[], __data_end[], __data_load[];
extern uint32_t __buffers_start[], __buffers_end[];
extern uint32_t __sim_start[], __sim_end[];
extern uint32_t __bss_start[], __bss_end[];

extern int main(void);
extern void __libc_init_array(void);

#define COOP_STACK_PAINT 0x5AFEC0DEu

/* System control block registers (ARMv7-M ARM, B3.2). */
#define SCB_VTOR (*(volatile uint32_t*)0xE000ED08u)
#define SCB_CPACR (*(volatile uint32_t*)0xE000ED88u)
#define SCB_SHCSR (*(volatile uint32_t*)0xE000ED24u)
#define SCB_CCR (*(volatile uint32_t*)0xE000ED14u)
#define SCB_CFSR (*(volatile uint32_t*)0xE000ED28u)
#define SCB_HFSR (*(volatile uint32_t*)0xE000ED2Cu)
#define SCB_MMFAR (*(volatile uint32_t*)0xE000ED34u)
#define SCB_BFAR (*(volatile uint32_t*)0xE000ED38u)

/* Memory protection unit, PMSAv7 (ARMv7-M ARM, B3.5). */
#define MPU_TYPE (*(volatile uint32_t*)0xE000ED90u)
#define MPU_CTRL (*(volatile uint32_t*)0xE000ED94u)
#define MPU_RNR (*(volatile uint32_t*)0xE000ED98u)
#define MPU_RBAR (*(volatile uint32_t*)0xE000ED9Cu)
#define MPU_RASR (*(volatile uint32_t*)0xE000EDA0u)
#define MPU_CTRL_ENABLE (1u << 0)
#define MPU_CTRL_PRIVDEFENA (1u << 2) /* the default memory map for everything outside the regions */

/* The stack guard: MPU region 0, no access (AP = 000), never executable, over the lowest COOP_STACK_GUARD
 * bytes of the stack (linker/coop_sections.ld: 256 bytes, aligned to 256). A push into it is a MemManage
 * fault before anything below the stack is touched. Off while the guard is painted or read. */
static int stack_guard_on = 0;

static void stack_guard_enable(int on) {
  if ((MPU_TYPE >> 8 & 0xFFu) == 0) return; /* no MPU regions on this core */
  __asm volatile("dsb" ::: "memory");
  if (on) {
    const uint32_t size = (uint32_t)((char*)__stack_guard_end - (char*)__stack_start); /* a power of 2 >= 32 */
    uint32_t log2 = 0;
    while ((1u << log2) < size) ++log2;
    MPU_RNR = 0;
    MPU_RBAR = (uint32_t)(uintptr_t)__stack_start;
    MPU_RASR = (1u << 28) /* XN */ | (0u << 24) /* AP: no access */ | ((log2 - 1u) << 1) | 1u;
    MPU_CTRL = MPU_CTRL_PRIVDEFENA | MPU_CTRL_ENABLE;
  } else {
    MPU_CTRL = 0;
  }
  __asm volatile("dsb\n\tisb" ::: "memory");
  stack_guard_on = on;
}

/* newlib's __libc_init_array calls _init, __libc_fini_array calls _fini; nothing to do in either. */
void _init(void) {}
void _fini(void) {}

/* Static destructors are never run on the board (the image ends with coop_platform_exit); recording
 * them would pull newlib's exit machinery. __dso_handle normally comes from crtbegin.o. */
void* __dso_handle = 0;
int __cxa_atexit(void (*destructor)(void*), void* object, void* dso) {
  (void)destructor;
  (void)object;
  (void)dso;
  return 0;
}

/* A pure virtual call is a program error: report it like a fault. */
void __cxa_pure_virtual(void) {
  coop_platform_write("\ncoop board: pure virtual function called\n");
  coop_platform_exit(127);
}

/* Copy an initialised section from its load address, unless it runs where it was loaded (no TCM). */
static void load_section(uint32_t* start, uint32_t* end, const uint32_t* load) {
  if (start != load) memcpy(start, load, (size_t)((char*)end - (char*)start));
}

__attribute__((noreturn, used)) void coop_reset_continue(void) {
  /* The FPU is on (Reset_Handler); memcpy/memset may use it. Hot code into ITCM first (nothing placed
   * there has run yet), then the initialised data, then zero the rest (linker/coop_sections.ld). */
  load_section(__itcm_start, __itcm_end, __itcm_load);
  __asm volatile("dsb\n\tisb" ::: "memory");
  load_section(__dtcm_data_start, __dtcm_data_end, __dtcm_data_load);
  memset(__dtcm_bss_start, 0, (size_t)((char*)__dtcm_bss_end - (char*)__dtcm_bss_start));
  load_section(__data_start, __data_end, __data_load);
  memset(__buffers_start, 0, (size_t)((char*)__buffers_end - (char*)__buffers_start));
  memset(__sim_start, 0, (size_t)((char*)__sim_end - (char*)__sim_start));
  memset(__bss_start, 0, (size_t)((char*)__bss_end - (char*)__bss_start));

  /* Paint the unused stack below the current frame, for the high-water mark and the guard band. */
  coop_platform_stack_repaint();

  /* MemManage, BusFault and UsageFault report as themselves instead of escalating to HardFault;
   * integer division by zero traps. */
  SCB_VTOR = (uint32_t)(uintptr_t)__vectors_start; /* 0 on the mps2-an500, 0x08000000 on an STM32H7 */
  SCB_SHCSR |= (1u << 16) | (1u << 17) | (1u << 18);
  SCB_CCR |= (1u << 4);
  __asm volatile("dsb\n\tisb" ::: "memory");
  stack_guard_enable(1);

  __libc_init_array();
  const int code = main();
  coop_platform_exit(code);
}

/* Entry at reset. Naked so that no compiler-generated code (which may use VFP registers) runs before
 * the FPU is enabled: CPACR |= full access to CP10 and CP11 (0xF << 20), then dsb/isb. */
__attribute__((naked, noreturn)) void Reset_Handler(void) {
  __asm volatile(
      "ldr r0, =0xE000ED88\n\t"
      "ldr r1, [r0]\n\t"
      "orr r1, r1, #(0xF << 20)\n\t"
      "str r1, [r0]\n\t"
      "dsb\n\t"
      "isb\n\t"
      "b coop_reset_continue\n\t");
}

size_t coop_platform_stack_size(void) { return (size_t)((char*)__stack_top - (char*)__stack_start); }

/* The readers and the painter of the stack open the guard region while they work (start-up and reports,
 * not the control tick): stack_guard_open() returns whether it was on, stack_guard_restore() puts it back. */
static int stack_guard_open(void) {
  const int was_on = stack_guard_on;
  if (was_on) stack_guard_enable(0);
  return was_on;
}

static void stack_guard_restore(int was_on) {
  if (was_on) stack_guard_enable(1);
}

size_t coop_platform_stack_used(void) {
  const int was_on = stack_guard_open();
  const uint32_t* p = __stack_start;
  while (p < __stack_top && *p == COOP_STACK_PAINT) ++p;
  stack_guard_restore(was_on);
  return (size_t)((const char*)__stack_top - (const char*)p);
}

void coop_platform_stack_repaint(void) {
  const int was_on = stack_guard_open();
  uint32_t* sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile uint32_t* p = __stack_start; p < sp - 16; ++p) *p = COOP_STACK_PAINT;
  stack_guard_restore(was_on);
}

int coop_platform_stack_guard_touched(void) {
  const int was_on = stack_guard_open();
  int touched = 0;
  for (const uint32_t* p = __stack_start; p < __stack_guard_end; ++p) {
    if (*p != COOP_STACK_PAINT) touched = 1;
  }
  stack_guard_restore(was_on);
  return touched;
}

/* ---- faults ---------------------------------------------------------------------------------- */

static void put_hex(char* out, uint32_t v) {
  out[0] = '0';
  out[1] = 'x';
  for (int i = 0; i < 8; ++i) out[2 + i] = "0123456789abcdef"[(v >> (28 - 4 * i)) & 0xFu];
  out[10] = '\0';
}

static const char* exception_name(uint32_t number) {
  switch (number) {
    case 2: return "NMI";
    case 3: return "HardFault";
    case 4: return "MemManage";
    case 5: return "BusFault";
    case 6: return "UsageFault";
    case 11: return "SVCall";
    case 12: return "DebugMonitor";
    case 14: return "PendSV";
    case 15: return "SysTick";
    default: return number >= 16 ? "external interrupt" : "reserved exception";
  }
}

/* frame: the exception stack frame (r0-r3, r12, lr, pc, xpsr); number: IPSR. */
__attribute__((noreturn, used)) void coop_fault_report(const uint32_t* frame, uint32_t number) {
  char hex[11];
  coop_platform_write("\ncoop board: FAULT ");
  coop_platform_write(exception_name(number));
  coop_platform_write(" (exception ");
  put_hex(hex, number);
  coop_platform_write(hex);
  coop_platform_write(")\n  pc   ");
  put_hex(hex, frame[6]);
  coop_platform_write(hex);
  coop_platform_write("\n  lr   ");
  put_hex(hex, frame[5]);
  coop_platform_write(hex);
  coop_platform_write("\n  cfsr ");
  put_hex(hex, SCB_CFSR);
  coop_platform_write(hex);
  coop_platform_write("\n  hfsr ");
  put_hex(hex, SCB_HFSR);
  coop_platform_write(hex);
  coop_platform_write("\n  mmfar ");
  put_hex(hex, SCB_MMFAR);
  coop_platform_write(hex);
  coop_platform_write("\n  bfar ");
  put_hex(hex, SCB_BFAR);
  coop_platform_write(hex);
  coop_platform_write("\n");
  coop_platform_exit((int)(128u + (number & 0x7Fu)));
}

/* The main stack ran into its guard: no frame to read (the stacking failed or would fault). Runs on a fresh
 * stack (the old one is gone). */
__attribute__((noreturn, used)) void coop_stack_overflow_report(uint32_t sp, uint32_t number) {
  char hex[11];
  stack_guard_enable(0);
  coop_platform_write("\ncoop board: FAULT stack overflow (");
  coop_platform_write(exception_name(number));
  coop_platform_write(", sp ");
  put_hex(hex, sp);
  coop_platform_write(hex);
  coop_platform_write(", stack ");
  put_hex(hex, (uint32_t)(uintptr_t)__stack_start);
  coop_platform_write(hex);
  coop_platform_write(" .. ");
  put_hex(hex, (uint32_t)(uintptr_t)__stack_top);
  coop_platform_write(hex);
  coop_platform_write(")\n  cfsr ");
  put_hex(hex, SCB_CFSR);
  coop_platform_write(hex);
  coop_platform_write("\n  mmfar ");
  put_hex(hex, SCB_MMFAR);
  coop_platform_write(hex);
  coop_platform_write("\n");
  coop_platform_exit((int)(128u + 4u)); /* reported as the MemManage fault it is */
}

/* Every exception other than reset: pass the active stack's frame and the exception number. When the main
 * stack pointer is inside the guard band or below it (with a frame's room, 0x68 bytes for an FP frame), the
 * stack overflowed: move to the top of the stack and report that instead. */
__attribute__((naked, noreturn)) void Fault_Handler(void) {
  __asm volatile(
      "mrs r0, msp\n\t"
      "ldr r2, =__stack_guard_end\n\t"
      "adds r2, r2, #0x68\n\t"
      "cmp r0, r2\n\t"
      "bhs 1f\n\t"
      "ldr r2, =__stack_top\n\t"
      "mov sp, r2\n\t"
      "mrs r1, ipsr\n\t"
      "b coop_stack_overflow_report\n\t"
      "1:\n\t"
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "mrs r1, ipsr\n\t"
      "b coop_fault_report\n\t");
}

typedef void (*coop_vector)(void);

/* The cycle timer's interrupt (timer.c). */
extern void SysTick_Handler(void);

/* ARMv7-M vector table: initial SP, reset, 14 system exceptions, then the board's interrupts
 * (the AN500 wires 32 to the NVIC; none is used, so all of them report like a fault). */
__attribute__((section(".vectors"), used)) const coop_vector coop_vector_table[16 + 32] = {
    (coop_vector)(uintptr_t)__stack_top,  // 0: initial main stack pointer
    Reset_Handler,                        // 1
    Fault_Handler,                        // 2: NMI
    Fault_Handler,                        // 3: HardFault
    Fault_Handler,                        // 4: MemManage
    Fault_Handler,                        // 5: BusFault
    Fault_Handler,                        // 6: UsageFault
    0, 0, 0, 0,                           // 7-10: reserved
    Fault_Handler,                        // 11: SVCall
    Fault_Handler,                        // 12: DebugMonitor
    0,                                    // 13: reserved
    Fault_Handler,                        // 14: PendSV
    SysTick_Handler,                      // 15: SysTick: the 1 kHz cycle timer (timer.c)
    [16 ... 47] = Fault_Handler,          // external interrupts
};
