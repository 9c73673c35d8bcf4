# Bare-metal Arm Cortex-M with Debian's arm-none-eabi GCC and newlib (packages gcc-arm-none-eabi,
# libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-dev). Included by the per-core files, which set
# HOLDFAST_ARM_CPU_FLAGS first; use those (arm-none-eabi-cortex-m7.cmake, arm-none-eabi-cortex-m4.cmake) with --toolchain.
#
# What it gives a firmware project:
# - C and C++ compiled for the core with hard-float FP, unused sections removable
#   (-ffunction-sections -fdata-sections, linked with --gc-sections), no errno from math
#   (sqrt inlines to VSQRT); C++ without exceptions, RTTI or thread-safe statics.
# - C++ executables are linked by the C driver, arm-none-eabi-gcc: g++ would add -lstdc++_nano,
#   which only the 1.6 GB libstdc++-arm-none-eabi-newlib provides. The holdfast controllers use
#   no C++ runtime, so any use of it (exceptions, operator new, std::__throw_*) fails to link.
# - newlib-nano (--specs=nano.specs); the startup code and linker script are the firmware's own.
# - Static libraries without -fPIC (the generated controllers ask for PIC, which on bare metal
#   only adds GOT indirections): see arm-none-eabi-rules.cmake.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No startup code or syscalls exist yet when CMake checks the compiler: test with a library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(holdfast_arm_common "${HOLDFAST_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-math-errno")
set(CMAKE_C_FLAGS_INIT "${holdfast_arm_common}")
set(CMAKE_ASM_FLAGS_INIT "${HOLDFAST_ARM_CPU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${holdfast_arm_common} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs -Wl,--gc-sections")
set(CMAKE_CXX_LINK_EXECUTABLE
    "arm-none-eabi-gcc <FLAGS> <CMAKE_CXX_LINK_FLAGS> <LINK_FLAGS> <OBJECTS> -o <TARGET> <LINK_LIBRARIES>")
set(CMAKE_USER_MAKE_RULES_OVERRIDE_CXX ${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-rules.cmake)

# Libraries and headers for the target come from the toolchain; CMake packages may also be the
# host's (Eigen is header-only and architecture-independent).
set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
