# Cortex-M7 with the double-precision FPU (FPv5-D16), hard-float ABI, bare metal: double and float
# controllers run in hardware. QEMU board: mps2-an500. Usage: cmake --toolchain <this file> …
set(HOLDFAST_ARM_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
