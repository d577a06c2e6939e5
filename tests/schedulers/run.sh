#!/usr/bin/env bash
# Shards on real schedulers. A single-node Slurm on this machine (Debian's slurm-wlm and munge;
# slurmctld and slurmd on localhost, started here and stopped on exit) runs the README's own
# Slurm array scripts, an animation in 4 tasks and a regression suite in 3, and the merged
# results are held to an unsharded run: the same frames byte for byte, the same outcomes case
# by case. Then the Open Job Description template jobs/frames.openjd.yaml is checked and run
# locally (openjd-cli, from PyPI), its frames and joined file held to the same run.
# Usage: tests/schedulers/run.sh [SDF_VAO_BINARY]
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
binary=$(realpath "${1:-$repo/target/debug/sdf-vao}")

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/sdf-vao-slurm.XXXXXX)
pids=()
stop() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap stop EXIT

# munge: a key of our own, its socket in the work folder.
mkdir -p "$work/munge"
chmod 700 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" --force
munged --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/pid" --log-file="$work/munge/log" --seed-file="$work/munge/seed" --force
export MUNGE_SOCKET="$work/munge/socket"

host=$(hostname)
cpus=$(nproc)
mkdir -p "$work/spool" "$work/state"
cat > "$work/slurm.conf" <<CONF
ClusterName=sdfvao
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmdSpoolDir=$work/spool
StateSaveLocation=$work/state
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
JobCompType=jobcomp/none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -D -i >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D >"$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed)' && break
  sleep 0.2
done
if ! sinfo -h -o '%T' | grep -qE '^(idle|mixed)'; then
  echo "slurm did not start:"; cat "$work"/slurm*.log "$work"/*.out; exit 1
fi
echo "slurm: $(sinfo -h -o '%P %D %T %c')"

# The README's Slurm scripts, as written: each ```sh block with an #SBATCH --array line.
mkdir -p "$work/run" "$work/bin"
ln -s "$binary" "$work/bin/sdf-vao"
ln -s "$repo/scenes" "$work/run/scenes"
ln -s "$repo/tests" "$work/run/tests"
awk -v dir="$work/run" '
  /^```sh$/ { block = ""; inside = 1; next }
  /^```$/ && inside { if (block ~ /#SBATCH --array/) { n++; print block > (dir "/job-" n ".sh") } inside = 0; next }
  inside { block = block $0 "\n" }
' "$repo/README.md"
jobs=("$work"/run/job-*.sh)
[ "${#jobs[@]}" -eq 2 ] || { echo "the README has ${#jobs[@]} Slurm array scripts, not 2"; exit 1; }
cd "$work/run"
export PATH="$work/bin:$PATH"
for job in "${jobs[@]}"; do
  tasks=$(sed -n 's/^#SBATCH --array=0-\([0-9]*\)$/\1/p' "$job")
  echo "sbatch $(basename "$job"): $(grep -m1 '^sdf-vao' "$job") ($((tasks + 1)) tasks)"
  start=$(date +%s)
  sbatch --wait --quiet --chdir="$work/run" --output="$work/run/slurm-%A_%a.out" "$job" \
    || { cat "$work"/run/slurm-*.out; exit 1; }
  echo "  done in $(( $(date +%s) - start )) s"
done

# The animation: every frame once, each the unsharded run's bytes, and joined alike.
frames=$(grep -m1 '^sdf-vao render' "${jobs[0]}")
whole=${frames/ --shard env/}
whole=${whole//frames\//whole\/}
mkdir -p whole
eval "$whole -q"
count=$(ls frames | wc -l)
[ "$count" -eq "$(ls whole | wc -l)" ] && [ "$count" -eq 24 ] \
  || { echo "the array wrote $count frames, the unsharded run $(ls whole | wc -l), of 24"; exit 1; }
for f in whole/*.png; do cmp "$f" "frames/$(basename "$f")"; done
sdf-vao join-frames 'frames/f-%04d.png' --fps 12 -q -o sharded.apng
sdf-vao join-frames 'whole/f-%04d.png' --fps 12 -q -o whole.apng
cmp sharded.apng whole.apng
echo "frames: $count, each the unsharded run's bytes; joined APNGs equal"

# The suite: the merged outcomes are the unsharded run's, case by case (times aside).
outcomes() { awk 'NF >= 3 && $2 == "cpu" { print $1, $2, $3 }' | sort; }
sdf-vao regress merge out/shard-* | outcomes > merged.txt
sdf-vao regress "$repo/tests/regress" --backend cpu --out "$work/run/out-whole" | outcomes > whole.txt
[ -s whole.txt ] || { echo "the unsharded suite reported no cases"; exit 1; }
diff merged.txt whole.txt
echo "suite: $(wc -l < whole.txt) cases, the merged shards' outcomes the unsharded run's"

# The Open Job Description template: checked, then both steps run locally in 4 tasks.
if ! command -v openjd >/dev/null; then
  python3 -m pip install -q openjd-cli 2>&1 | grep -v "^WARNING: Running pip as" || true
fi
openjd check "$repo/jobs/frames.openjd.yaml"
openjd run "$repo/jobs/frames.openjd.yaml" --step Join --run-dependencies \
  -p Scene="$repo/scenes/showcase.toml" -p Out="$work/openjd" -p Size=160x120 \
  -p TimeRange=0:2 -p Fps=12 -p Shards=4 -p Animation=animation.apng > "$work/openjd.log" 2>&1 \
  || { cat "$work/openjd.log"; exit 1; }
for f in whole/*.png; do cmp "$f" "$work/openjd/frames/$(basename "$f")"; done
cmp "$work/openjd/animation.apng" whole.apng
echo "openjd: the template's 4 tasks and join give the unsharded run's frames and APNG"
