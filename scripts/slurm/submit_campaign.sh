#!/usr/bin/env bash
# Submits a sortie campaign to Slurm: the shard array job and the merge job after it
# (campaign.sbatch documents the SORTIE_* configuration). Prints "ARRAY_JOB_ID MERGE_JOB_ID".
# Usage: SORTIE_OUT=/shared/run1 SORTIE_SHARDS=20 SORTIE_TRIALS=2000 submit_campaign.sh [SBATCH_ARGS...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
: "${SORTIE_OUT:?set SORTIE_OUT}" "${SORTIE_SHARDS:?set SORTIE_SHARDS}" "${SORTIE_TRIALS:?set SORTIE_TRIALS}"
[[ $SORTIE_SHARDS =~ ^[1-9][0-9]*$ ]] || { echo "SORTIE_SHARDS must be a positive integer" >&2; exit 2; }
mkdir -p "$SORTIE_OUT"
array=$(sbatch --parsable --array="1-$SORTIE_SHARDS" --chdir="$SORTIE_OUT" "$@" \
  "$here/campaign.sbatch" shard)
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=sortie-merge \
  --chdir="$SORTIE_OUT" "$@" "$here/campaign.sbatch" merge)
echo "${array} ${merge%%;*}"
