#!/usr/bin/env bash
# ctest your_vehicle_walkthrough: docs/your-vehicle.md end to end, as a user would run it. In a
# temporary folder: install holdfast from this build (components holdfast_runtime, holdfast_host),
# then examples/your_vehicle/walkthrough.sh writes a vehicle file and a spec that are not in the
# repository, generates and builds through holdfast_add_controller / holdfast_add_validation_tool,
# validates (an initial offset and a two-channel CSV wrench), benchmarks, and counts Cortex-M7
# instructions. The checks below fail when a step's output is missing or wrong. Without the cross
# tools everything but the Cortex-M7 step runs and the test reports SKIPPED (exit 77), not passed.
# Usage: walkthrough_test.sh <build folder> <source folder>
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for component in holdfast_runtime holdfast_host; do
  cmake --install "$build" --prefix "$tmp/prefix" --component "$component" > /dev/null
done
cross=--targets
for tool in arm-none-eabi-gcc arm-none-eabi-g++ arm-none-eabi-nm arm-none-eabi-size qemu-system-arm; do
  command -v "$tool" > /dev/null || cross=""
done
"$src/examples/your_vehicle/walkthrough.sh" "$tmp/prefix" "$tmp/work" $cross | tee "$tmp/log"
out=$tmp/work/out
fail() { echo "FAIL: $*"; exit 1; }
# A column of metrics.csv / bench.csv for a run id.
field() { awk -F, -v id="$2" -v col="$3" 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next} $1==id{print $h[col]}' "$1"; }

grep -q '(160 variables' "$tmp/log" || fail "the generator did not report the 160-variable controller"
mpc=recovery_two_channels_my_rov_c100
[ "$(field "$out/metrics.csv" $mpc peak_abs_x_m)" = "0.3" ] || fail "the initial offset x = -0.3 m is not the peak |x|"
[ "$(field "$out/metrics.csv" $mpc capped_samples)" = "0" ] || fail "a step of $mpc ended at an iteration cap"
[ "$(field "$out/metrics.csv" $mpc invalid_samples)" = "0" ] || fail "a step of $mpc had invalid input"
settle=$(field "$out/metrics.csv" $mpc settle_time_s)
awk -v s="$settle" 'BEGIN{exit !(s > 0.1 && s < 3.0)}' || fail "$mpc settled at $settle s, outside (0.1, 3) s"
# The CSV wrench acts on w1 and w5 only: at t = 10 s w1 = 8 + 2 sin(2 pi 6/5) = 9.9021 N, w5 = 1.5 N m.
row=$(awk -F, 'NR==1{for(i=1;i<=NF;i++)h[$i]=i; next} $1=="10.000"{print $h["w1"] " " $h["w2"] " " $h["w5"]}' "$out/$mpc.csv")
[ "$row" = "9.9021 0 1.5" ] || fail "the logged wrench at t = 10 s is '$row', not '9.9021 0 1.5'"
[ "$(field "$out/bench.csv" $mpc steps)" = "200" ] || fail "the bench did not time the run's 200 samples"
[ "$(field "$out/bench.csv" $mpc capped_steps)" = "0" ] || fail "the bench saw a capped step"
if [ -z "$cross" ]; then
  echo "SKIPPED: the Cortex-M7 step needs arm-none-eabi-gcc/g++/nm/size and qemu-system-arm (scripts/setup --cross)"
  exit 77
fi
grep -q 'my_rov, 100 steps of its run' "$tmp/log" || fail "the Cortex-M7 image did not run the 100 steps"
grep -q 'FAILED\|^FAIL' "$tmp/log" && fail "the Cortex-M7 image reported a failure"
grep -q 'every solve at both iteration caps: instructions per step' "$tmp/log" || fail "no Cortex-M7 instruction count at the caps"
echo "PASS: walkthrough"
