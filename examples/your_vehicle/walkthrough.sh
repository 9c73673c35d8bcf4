#!/usr/bin/env bash
# docs/your-vehicle.md as one script: from a vehicle file to a validated, benchmarked and
# cross-compiled controller, with the installed holdfast package only.
#
# Usage: examples/your_vehicle/walkthrough.sh <holdfast prefix> <work folder> [--targets]
#   <holdfast prefix>  where holdfast is installed (cmake --install <build> --prefix <prefix>
#                      --component holdfast_runtime, then --component holdfast_host)
#   <work folder>      created if missing; the vehicle file, the spec, the build and out/
#   --targets          also count the Cortex-M7 instructions of the controller's steps
#                      (needs scripts/setup --cross: arm-none-eabi-gcc, qemu-system-arm)
set -euo pipefail
prefix=$(cd "$1" && pwd)
mkdir -p "$2"
work=$(cd "$2" && pwd)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
targets=${3:-}
cd "$work"

echo "== 1. The vehicle file: the BlueROV2 Heavy with a 2.5 kg payload at the CG"
sed -e 's/^name = "bluerov2_heavy"/name = "my_rov"/' \
    -e 's/^summary = .*/summary = "BlueROV2 Heavy with a 2.5 kg payload at the CG"/' \
    -e 's/^mass = 13.5 .*/mass = 16.0                           # m [kg]: 13.5 kg + 2.5 kg payload/' \
    "$prefix/share/holdfast/vehicles/bluerov2_heavy.toml" > my_rov.toml
grep -n '^mass' my_rov.toml

echo "== 2. The spec: N = 20 at Ts = 0.1 s (2 s ahead), DARE terminal cost, preview of surge and pitch"
cat > my_rov_spec.toml <<'SPEC'
[controller]
name = "my_rov"
scalar = "double"

[model]
name = "fossen"
vehicle = "my_rov.toml"

[horizon]
sample_time = 0.1
steps = 20

[weights]
state = { x = 1e4, y = 1e4, z = 1e4, phi = 3000.0, theta = 3000.0, psi = 3000.0 }
input = 1e-3
terminal = "dare"

[inputs]
lower = -30.0
upper = 30.0

[preview]
channels = ["w1", "w5"]
SPEC

echo "== 3. Generate and build (holdfast_add_controller, holdfast_add_validation_tool)"
cp "$here/CMakeLists.txt" "$here/recovery_two_channels.toml" "$here/wrench_surge_pitch.csv" .
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" > build.log || { cat build.log; exit 1; }
cmake --build build -j2 >> build.log || { tail -40 build.log; exit 1; }
grep 'holdfast-generate:' build.log | sed 's/^.*holdfast-generate: /holdfast-generate: /' || true
build/my-rov-validate --list

echo "== 4. Validate: recovery from an offset under a recorded two-channel wrench; then time Step on its samples"
build/my-rov-validate --scenario recovery_two_channels.toml --out out --no-plots --bench 20

if [ "$targets" = "--targets" ]; then
  echo "== 5. Cortex-M7: flash, RAM, stack and instructions per step on the scenario's own samples"
  build/my-rov-validate --scenario recovery_two_channels.toml --controller my_rov --certainty 100 --out out/vectors \
    --no-plots --target-vectors out/vectors/my_rov_vectors.hpp
  python3 "$prefix/share/holdfast/targets/targets.py" count --target m7 --controller-dir build/holdfast_generated/my_rov \
    --vectors out/vectors/my_rov_vectors.hpp --prefix "$prefix" --work out/m7 --sample-time 0.1
fi
