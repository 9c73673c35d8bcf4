# A firmware project that uses an installed holdfast package (not part of the holdfast build).
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<holdfast prefix> [--toolchain <holdfast>/cmake/toolchains/…]
#   cmake --build build && ./build/firmware_consumer
#
# The prefix comes from `cmake --install` of holdfast configured with -DHOLDFAST_BUILD_GENERATOR=OFF
# -DHOLDFAST_BUILD_TESTS=OFF -DHOLDFAST_BUILD_EXAMPLES=OFF (docs/targets.md, "Using the package").
# The ctest targets_consumer builds and runs both programs against the host package.
cmake_minimum_required(VERSION 3.25)
project(firmware_consumer LANGUAGES CXX)

find_package(holdfast 0.1 REQUIRED COMPONENTS koch2017 koch2017_estimator)

# The control task on a measured state (Step) and on sensor readings (StepWithReadings).
add_executable(firmware_consumer main.cpp)
target_link_libraries(firmware_consumer PRIVATE holdfast::koch2017)
target_compile_options(firmware_consumer PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic -Wshadow)
add_executable(firmware_consumer_estimator estimator_main.cpp)
target_link_libraries(firmware_consumer_estimator PRIVATE holdfast::koch2017_estimator)
target_compile_options(firmware_consumer_estimator PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic -Wshadow)
