/* Linker script of the target test images on QEMU's MPS2 boards (mps2-an386 Cortex-M4,
 * mps2-an500 Cortex-M7): code and constants in the 4 MiB SSRAM at 0 (the "flash"), data, bss
 * and the stack in the 4 MiB at 0x20000000. The stack is the top HF_STACK_SIZE bytes of RAM
 * (default 32 KiB, -Wl,--defsym=HF_STACK_SIZE=…); there is no heap. Sizes are reported from
 * the ELF (docs/targets.md), so the regions are generous on purpose. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(Reset_Handler)
HF_STACK_SIZE = DEFINED(HF_STACK_SIZE) ? HF_STACK_SIZE : 32K;

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    . = ALIGN(4);
  } > FLASH

  .rodata :
  {
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* With -fno-exceptions only "cannot unwind" entries remain; kept for libgcc objects. */
  .ARM.exidx :
  {
    *(.ARM.exidx .ARM.exidx.*)
  } > FLASH

  .init_array :
  {
    __hf_init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __hf_init_array_end = .;
  } > FLASH

  .data : ALIGN(8)
  {
    __hf_data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __hf_data_end = .;
  } > RAM AT > FLASH
  __hf_data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __hf_bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(8);
    __hf_bss_end = .;
  } > RAM

  __hf_stack_top = ORIGIN(RAM) + LENGTH(RAM);
  __hf_stack_limit = __hf_stack_top - HF_STACK_SIZE;
  ASSERT(__hf_stack_limit >= __hf_bss_end, "RAM overflow: .data + .bss + stack do not fit")
}
