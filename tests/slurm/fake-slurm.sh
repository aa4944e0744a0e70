#!/usr/bin/env bash
# A stand-in for Slurm's sbatch, squeue and scontrol for the tests (tests/slurm.rs): the test
# links `sbatch`, `squeue` and `scontrol` to this script in a directory it puts first on PATH.
#   FAKE_SLURM_DIR   where calls are recorded: calls.log (one line per call: name and
#                    arguments), job-<id>.sh (a copy of each submitted script), next-id
#   sbatch           prints the next job id (from 1000) and records the script;
#                    exits 1 with a message when $FAKE_SLURM_DIR/sbatch-fails exists
#   squeue/scontrol  print $FAKE_SLURM_DIR/squeue.out / scontrol.out (written by the test)
set -euo pipefail
dir="${FAKE_SLURM_DIR:?FAKE_SLURM_DIR is not set}"
name="$(basename "$0")"
echo "$name $*" >> "$dir/calls.log"
case "$name" in
  sbatch)
    if [ -e "$dir/sbatch-fails" ]; then
      echo "sbatch: error: Batch job submission failed: Invalid partition name specified" >&2
      exit 1
    fi
    script="${!#}"
    id=$(cat "$dir/next-id" 2>/dev/null || echo 1000)
    echo $((id + 1)) > "$dir/next-id"
    cp "$script" "$dir/job-$id.sh"
    echo "$id"
    ;;
  squeue)
    cat "$dir/squeue.out" 2>/dev/null || true
    ;;
  scontrol)
    cat "$dir/scontrol.out" 2>/dev/null || true
    ;;
  *)
    echo "fake-slurm.sh: called as unknown command $name" >&2
    exit 2
    ;;
esac
