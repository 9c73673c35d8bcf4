#!/usr/bin/env bash
# A campaign on a real scheduler: brings up a single-node Slurm on this machine (munged,
# slurmctld, slurmd, each on its own socket, ports and state folder in a temporary directory),
# runs a small campaign as a 4-shard job array with its merge job (scripts/campaign_slurm), and
# requires the merged runs.csv and summary.csv to equal the single-process campaign's field for
# field (the CPU-time column aside, which measures the machine). Where Slurm is not installed or
# cannot start here, it says why and exits 77 (ctest: SKIPPED, not passed).
#   tests/examples/slurm_campaign_test.sh <holdfast-validate> <source dir>
set -uo pipefail
validate=$1
source_dir=$2

skip() {
  echo "SKIPPED: $*"
  exit 77
}
for tool in munged munge slurmctld slurmd sbatch sinfo squeue python3; do
  command -v "$tool" >/dev/null || skip "$tool is not installed (Debian: munge slurmctld slurmd slurm-client; scripts/setup --slurm installs them)"
done
[[ $(id -u) -eq 0 ]] || skip "not root: a single-node slurmd launches jobs as root here"
[[ -x "$validate" ]] || { echo "FAIL: $validate is not built"; exit 1; }

work=$(mktemp -d /tmp/holdfast-slurm.XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  munged --stop -S "$work/munge.socket" >/dev/null 2>&1
  sleep 1
  rm -rf "$work"
}
trap cleanup EXIT
logs() { for f in "$work"/*.log; do echo "--- $f"; tail -5 "$f"; done; }

# munge: a fresh key and a private socket.
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$work/munge.key"
munged --force -S "$work/munge.socket" --key-file="$work/munge.key" --log-file="$work/munged.log" \
       --pid-file="$work/munged.pid" --seed-file="$work/munged.seed" || skip "munged did not start: $(tail -3 "$work/munged.log" 2>/dev/null)"
munge -S "$work/munge.socket" -n | unmunge -S "$work/munge.socket" >/dev/null || skip "munge cannot encode and decode a credential here"

# Slurm: this host as controller and only node, ports chosen per run.
host=$(hostname -s)
port=$((20000 + RANDOM % 20000))
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<EOF
ClusterName=holdfast-test
SlurmctldHost=$host
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
slurmctld -D -f "$SLURM_CONF" > "$work/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/slurmd.out.log" 2>&1 &
pids+=($!)
ready=0
for _ in $(seq 1 60); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed)'; then ready=1; break; fi
  sleep 0.5
done
if [[ $ready -ne 1 ]]; then
  logs
  skip "the single-node Slurm did not come up within 30 s (the daemons' logs above)"
fi
echo "Slurm up: $(sinfo -h -o '%P %T %N')"

# A small campaign: 2 cases x 1 scenario x 2 controllers x 2 seeds = 8 runs, one with sensors.
cat > "$work/campaign.toml" <<EOF
[campaign]
name = "slurm_test"
seed = 42
runs = 2
duration = 12.0
scenarios = ["$source_dir/scenarios/pitch.toml"]
controllers = ["mpc", "koch2017_estimator"]
[[case]]
name = "nominal"
[[case]]
name = "sensors"
sensors = "default"
parameter_spread = 0.2
EOF
"$validate" --campaign "$work/campaign.toml" --jobs 1 --out "$work/single" > "$work/single.out.log" 2>&1 || { cat "$work/single.out.log"; echo "FAIL: the single-process campaign failed"; exit 1; }
if ! bash "$source_dir/scripts/campaign_slurm" --validate "$validate" --shards 4 --jobs 1 --wait "$work/campaign.toml" "$work/slurm" --time=00:05:00; then
  logs
  cat "$work"/slurm/slurm-*.out 2>/dev/null | tail -20
  echo "FAIL: the Slurm campaign (4 shards and the merge) did not succeed"
  exit 1
fi
ls "$work/slurm"

python3 - "$work/single" "$work/slurm" <<'EOF'
import csv, sys
single, slurm = sys.argv[1], sys.argv[2]
def table(path, drop):
    with open(path) as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if name not in drop]
    return [[row[i] for i in keep] for row in rows]
failed = False
for name, drop in (("runs.csv", {"step_cpu_us_max"}), ("summary.csv", {"worst_step_cpu_us"})):
    a, b = table(f"{single}/{name}", drop), table(f"{slurm}/{name}", drop)
    if a != b:
        failed = True
        print(f"FAIL: {name} differs between the single-process and the Slurm campaign")
        for x, y in zip(a, b):
            if x != y: print("  single:", x, "\n  slurm: ", y); break
    else:
        print(f"{name}: {len(a) - 1} rows, equal to the single-process campaign (CPU time aside)")
sys.exit(1 if failed else 0)
EOF
