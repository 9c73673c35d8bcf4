# Loaded after CMake's GNU rules (CMAKE_USER_MAKE_RULES_OVERRIDE_CXX in arm-none-eabi-common.cmake):
# position-independent code has no loader to serve on bare metal, so POSITION_INDEPENDENT_CODE
# adds nothing to the compile line.
set(CMAKE_CXX_COMPILE_OPTIONS_PIC "")
set(CMAKE_CXX_COMPILE_OPTIONS_PIE "")
