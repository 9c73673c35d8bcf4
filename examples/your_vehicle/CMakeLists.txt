# Your vehicle's project (docs/your-vehicle.md): a controller generated from your spec at build
# time and a validation tool for it, from the installed holdfast package. Configure with
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<holdfast prefix>
cmake_minimum_required(VERSION 3.25)
project(my_rov LANGUAGES CXX)

find_package(holdfast 0.1 REQUIRED)

# Runs holdfast-generate on my_rov_spec.toml whenever it, my_rov.toml or the generator change;
# gives the static library holdfast::my_rov (header my_rov/my_rov.hpp) for your firmware.
holdfast_add_controller(my_rov SPEC my_rov_spec.toml)

# holdfast-validate for this controller: closed loop on scenario files, --bench, campaigns.
holdfast_add_validation_tool(my-rov-validate CONTROLLERS my_rov)
