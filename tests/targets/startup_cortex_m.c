/* Bare-metal start-up for the target test images on QEMU's MPS2 boards (Cortex-M4 an386,
 * Cortex-M7 an500), and platform.h over Arm semihosting. With mps2.ld.
 *
 * Reset: FPU on (CPACR) before any floating-point instruction, .data copied from flash, .bss
 * zeroed, the stack below the current frame painted (stack high-water mark), static
 * constructors run, main(), then semihosting SYS_EXIT_EXTENDED with main's return value (QEMU
 * exits with it). Faults print their exception number and exit with status 3.
 *
 * No newlib stdio (it would pull in malloc). The heap has size zero: _sbrk below is linked only
 * if something references malloc, which the symbol check (targets.py symbols) then reports, and
 * if it is ever called the run stops with exit status 5. */
#include <stdint.h>

#include "platform.h"

int main(void);

/* Linker-script symbols (mps2.ld). */
extern uint32_t __hf_data_load[], __hf_data_start[], __hf_data_end[];
extern uint32_t __hf_bss_start[], __hf_bss_end[];
extern uint32_t __hf_stack_limit[], __hf_stack_top[];
extern void (*__hf_init_array_start[])(void);
extern void (*__hf_init_array_end[])(void);

enum {
  kSysWrite0 = 0x04,
  kSysExit = 0x18,
  kSysExitExtended = 0x20,
  kAdpStoppedApplicationExit = 0x20026,
  kAdpStoppedRunTimeError = 0x20023,
};
#define HF_STACK_PAINT 0xC5C5C5C5u

/* Semihosting call (Thumb, M profile): operation in r0, argument block in r1, BKPT 0xAB. */
static inline uint32_t Semihost(uint32_t operation, const void* argument) {
  register uint32_t r0 __asm__("r0") = operation;
  register const void* r1 __asm__("r1") = argument;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void hf_write(const char* text) { Semihost(kSysWrite0, text); }

volatile int hf_marker_sink;
__attribute__((noinline)) void hf_marker_begin(void) { hf_marker_sink = 1; }
__attribute__((noinline)) void hf_marker_end(void) { hf_marker_sink = 2; }

long hf_stack_high_water(void) {
  const uint32_t* p = __hf_stack_limit;
  while (p < __hf_stack_top && *p == HF_STACK_PAINT) ++p;
  return (long)((uintptr_t)__hf_stack_top - (uintptr_t)p);
}

static uint32_t* stack_mark;

void hf_stack_mark(void) {
  uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  stack_mark = sp;
  for (uint32_t* p = __hf_stack_limit; p < sp - 8;) *p++ = HF_STACK_PAINT;  /* below this frame */
}

long hf_stack_since_mark(void) {
  const uint32_t* p = __hf_stack_limit;
  while (p < stack_mark && *p == HF_STACK_PAINT) ++p;
  return (long)((uintptr_t)stack_mark - (uintptr_t)p);
}

static __attribute__((noreturn)) void Exit(int code) {
  const uint32_t block[2] = {kAdpStoppedApplicationExit, (uint32_t)code};
  Semihost(kSysExitExtended, block);
  /* Hosts without the extended call: plain SYS_EXIT (success or failure only). */
  Semihost(kSysExit, (const void*)(uintptr_t)(code == 0 ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeError));
  for (;;) {
  }
}

static void FaultHandler(void) {
  uint32_t ipsr;
  __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
  char message[] = "\nFAULT: exception 00 (2 NMI, 3 HardFault, 4 MemManage, 5 BusFault, 6 UsageFault, 11+ other)\n";
  message[19] = (char)('0' + (ipsr & 0x1ffu) / 10 % 10);
  message[20] = (char)('0' + (ipsr & 0x1ffu) % 10);
  hf_write(message);
  Exit(3);
}

/* newlib's malloc asks for memory here: there is none, and asking is a test failure. */
void* _sbrk(int increment) {
  (void)increment;
  hf_write("\nFAIL: the heap was used (_sbrk called)\n");
  Exit(5);
}

void Reset_Handler(void) __attribute__((noreturn));

/* Cortex-M vector table at address 0: initial MSP, reset, then the system exceptions. */
__attribute__((section(".vectors"), used)) void (*const hf_vector_table[16])(void) = {
    (void (*)(void))__hf_stack_top,
    Reset_Handler,
    FaultHandler, /* NMI */
    FaultHandler, /* HardFault */
    FaultHandler, /* MemManage */
    FaultHandler, /* BusFault */
    FaultHandler, /* UsageFault */
    0, 0, 0, 0,   /* reserved */
    FaultHandler, /* SVCall */
    FaultHandler, /* DebugMonitor */
    0,            /* reserved */
    FaultHandler, /* PendSV */
    FaultHandler, /* SysTick */
};

void Reset_Handler(void) {
#if defined(__ARM_FP)
  /* CPACR: full access to CP10 and CP11 before the first FP instruction (else a NOCP fault). */
  *(volatile uint32_t*)0xE000ED88u |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
  for (uint32_t *src = __hf_data_load, *dst = __hf_data_start; dst < __hf_data_end;) *dst++ = *src++;
  for (uint32_t* dst = __hf_bss_start; dst < __hf_bss_end;) *dst++ = 0;

  /* Paint the stack from its limit up to a little below this frame. */
  uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* p = __hf_stack_limit; p < sp - 16;) *p++ = HF_STACK_PAINT;

  for (void (**f)(void) = __hf_init_array_start; f < __hf_init_array_end; ++f) (*f)();
  Exit(main());
}
