# Cortex-M4F (single-precision FPU FPv4-SP-D16), hard-float ABI, bare metal: use a float
# controller; double arithmetic is done in software (libgcc's __aeabi_d*, ~25x slower).
# QEMU board: mps2-an386. Usage: cmake --toolchain <this file> …
set(HOLDFAST_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
