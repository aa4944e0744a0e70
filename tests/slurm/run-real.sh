#!/usr/bin/env bash
# The Slurm executor against a real single-node Slurm (`make test-slurm`; `.ci/run` runs it
# when SWIMOPT_SLURM_TEST=1). Needs root on a Debian-like system without systemd:
#   1. installs munge and slurm-wlm from the distribution's packages (when missing),
#   2. starts munged, slurmctld and slurmd for one node (localhost) directly, with a minimal
#      slurm.conf, every file in a temporary directory,
#   3. runs the `test` profile through `swimopt run --executor slurm` into one store and waits
#      for the jobs (squeue), runs it locally into another store,
#   4. checks that both stores hold the same instances with bit-identical artefact files,
#   5. stops the daemons by their PIDs.
# SWIMOPT_BIN: the binary [default: $CARGO_TARGET_DIR or target, then release/swimopt].
# SWIMOPT_SLURM_KEEP=1 keeps the temporary directory (logs, stores) for inspection.
set -euo pipefail

repo="$(cd "$(dirname "$0")/../.." && pwd)"
bin="${SWIMOPT_BIN:-${CARGO_TARGET_DIR:-$repo/target}/release/swimopt}"
bin="$(readlink -f "$bin")"
wait_s=600

say() { echo "test-slurm: $*" >&2; }
die() { say "FAILED: $*"; exit 1; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

[ -x "$bin" ] || die "no swimopt binary at $bin (run \`cargo build --release --locked\` first)"
[ "$(id -u)" = 0 ] || die "needs root (it installs packages and runs slurmd)"

# 1. Packages.
t0=$(now)
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    say "installing munge and slurm-wlm"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null ||
        { apt-get update >/dev/null && apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null; } ||
        die "apt-get install slurm-wlm munge failed"
fi
say "packages ready in $(since "$t0") s ($(slurmctld -V))"

# 2. Daemons.
tmp="$(mktemp -d -t swimopt-slurm.XXXXXX)"
pids=()
cleanup() {
    local rc=$?
    for p in "${pids[@]}"; do
        kill "$p" 2>/dev/null || true
    done
    for p in "${pids[@]}"; do
        wait "$p" 2>/dev/null || true
    done
    [ ${#pids[@]} -gt 0 ] && say "stopped the daemons (PIDs ${pids[*]})"
    if [ $rc -ne 0 ]; then
        for f in "$tmp"/log/*; do
            [ -f "$f" ] && { echo "--- $f (tail)" >&2; tail -n 30 "$f" >&2; }
        done
    fi
    if [ "${SWIMOPT_SLURM_KEEP:-0}" = 1 ] || [ $rc -ne 0 ]; then
        say "kept $tmp"
    else
        rm -rf "$tmp"
    fi
    exit $rc
}
trap cleanup EXIT

t1=$(now)
mkdir -p "$tmp"/{key,munge,state,spool,log,project}
# munged wants its key private and every directory above its socket searchable by all.
chmod 0755 "$tmp" "$tmp/munge"
chmod 0700 "$tmp/key"
dd if=/dev/urandom of="$tmp/key/munge.key" bs=1024 count=1 status=none
chmod 0400 "$tmp/key/munge.key"
socket="$tmp/munge/munge.socket"
munged -F --key-file="$tmp/key/munge.key" --socket="$socket" \
    --pid-file="$tmp/key/munged.pid" --log-file="$tmp/log/munged.log" \
    --seed-file="$tmp/key/munged.seed" >"$tmp/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || die "munged did not create its socket"

cpus=$(nproc)
mem_mb=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.8 }' /proc/meminfo)
port=$((20000 + RANDOM % 20000))
export SLURM_CONF="$tmp/slurm.conf"
cat > "$SLURM_CONF" <<EOF
ClusterName=swimopt-test
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$tmp/log/slurmd.out" 2>&1 &
pids+=($!)
up=""
for _ in $(seq 300); do
    state="$(sinfo -h -N -o %t 2>/dev/null | head -n 1 || true)"
    case "$state" in idle|mix|alloc) up=1; break ;; esac
    sleep 0.2
done
[ -n "$up" ] || die "the node did not come up (sinfo: ${state:-no answer})"
say "Slurm up in $(since "$t1") s: $(sinfo -h -o '%P %D node(s) %c CPUs %t')"

# 3. The test profile through Slurm, then locally.
cp "$repo/pipeline.yaml" "$tmp/project/"
cp -r "$repo/data" "$tmp/project/"
cfg="$tmp/project/pipeline.yaml"
t2=$(now)
"$bin" --config "$cfg" --store "$tmp/store-slurm" run --profile test --executor slurm \
    --array-limit 2 --time 00:10:00
sub="$(ls -d "$tmp"/store-slurm/slurm/*/ | tail -n 1)"
jobs="$(sed -n 's/.*"\(array_job\|downstream_job\)": "\([0-9]*\)".*/\2/p' "$sub/submission.json" | paste -sd, -)"
tasks="$(grep -c '"fingerprint"' "$sub/submission.json" || true)"
[ -n "$jobs" ] || die "no job ids in $sub/submission.json"
say "submitted jobs $jobs ($tasks array task(s)); waiting"
for _ in $(seq $((wait_s * 2))); do
    [ -z "$(squeue -h -j "$jobs" -o %i 2>/dev/null)" ] && break
    sleep 0.5
done
[ -z "$(squeue -h -j "$jobs" -o %i 2>/dev/null)" ] || die "jobs $jobs still queued after $wait_s s"
slurm_s=$(since "$t2")
"$bin" --config "$cfg" --store "$tmp/store-slurm" status --profile test
states="$(scontrol -o show job "${jobs%%,*}" | grep -o 'JobState=[A-Z_]*' | sort | uniq -c | tr -s ' ' | paste -sd, -)"
down_state="$(scontrol -o show job "${jobs##*,}" | grep -o 'JobState=[A-Z_]*' || true)"
say "Slurm run: ${slurm_s} s from submission to an empty queue; array tasks:${states}; downstream: ${down_state}"
for log in "$sub"/logs/*.out; do
    grep -q "error" "$log" && { echo "--- $log" >&2; cat "$log" >&2; }
done
grep -q 'JobState=COMPLETED' <<<"$down_state" || die "the downstream job did not complete"

t3=$(now)
"$bin" --config "$cfg" --store "$tmp/store-local" run --profile test -q
say "local run: $(since "$t3") s"

# 4. Bit identity: the same instance directories, the same bytes in every artefact file
# (manifests hold timings and host names, so they are compared through their artefact hashes).
digest() {
    (cd "$1/objects" && find . -type f ! -name manifest.json ! -path '*/.tmp-*' | LC_ALL=C sort |
        xargs sha256sum)
}
hashes() {
    (cd "$1/objects" && for m in */manifest.json; do
        echo "$m $(tr -d ' \n' < "$m" | grep -o '"artefacts":{.*},"build"')"
    done | LC_ALL=C sort)
}
a="$(digest "$tmp/store-slurm")"
b="$(digest "$tmp/store-local")"
n_inst=$(ls "$tmp/store-local/objects" | grep -vc '^\.' || true)
n_files=$(wc -l <<<"$b")
[ "$n_inst" -gt 0 ] || die "the local store is empty"
if [ "$a" != "$b" ]; then
    diff <(echo "$a") <(echo "$b") >&2 || true
    die "the Slurm store's artefacts differ from the local run's"
fi
[ "$(hashes "$tmp/store-slurm")" = "$(hashes "$tmp/store-local")" ] ||
    die "the manifests' artefact hashes differ"
say "bit-identical: $n_inst instances, $n_files artefact files (sha256), manifests' artefact hashes equal"

# 5. A resubmission has nothing left to send; after losing one sweep it sends that one only.
resubmit() {
    "$bin" --config "$cfg" --store "$tmp/store-slurm" run --profile test --executor slurm 2>&1
}
out="$(resubmit)"
grep -q "nothing to submit" <<<"$out" || die "a resubmission of a complete store submitted: $out"
lost="$(awk -F '\t' '$3 == "sweep[m=1,seed=1]" { print $2 }' "$sub/instances.tsv")"
lost_index="$(awk -F '\t' '$3 == "sweep[m=1,seed=1]" { print $1 }' "$sub/instances.tsv")"
[ -n "$lost" ] && [ -d "$tmp/store-slurm/objects/$lost" ] || die "no stored sweep[m=1,seed=1]"
rm -rf "$tmp/store-slurm/objects/$lost"
out="$(resubmit)"
sub2="$(ls -d "$tmp"/store-slurm/slurm/*/ | tail -n 1)"
jobs2="$(sed -n 's/.*"\(array_job\|downstream_job\)": "\([0-9]*\)".*/\2/p' "$sub2/submission.json" | paste -sd, -)"
array2="$(sed -n 's/^#SBATCH --array=//p' "$sub2/array.sbatch")"
[ "$array2" = "$lost_index" ] ||
    die "the resubmission's array is \`$array2\`, not the lost sweep's index $lost_index: $out"
for _ in $(seq $((wait_s * 2))); do
    [ -z "$(squeue -h -j "$jobs2" -o %i 2>/dev/null)" ] && break
    sleep 0.5
done
[ "$(digest "$tmp/store-slurm")" = "$b" ] || die "the store after the resubmission differs from the local run's"
say "resubmission after losing sweep[m=1,seed=1]: jobs $jobs2, --array=$array2; bit-identical again"
say "PASSED in $(since "$t0") s"
