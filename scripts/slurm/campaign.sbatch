#!/usr/bin/env bash
# A sortie campaign on a Slurm cluster (issue 22; docs/campaigns.md): an array job whose task K
# runs `sortie run --shard K/N` into its own database, and a merge job, submitted with
# --dependency=afterok on the array, that joins the N databases with `sortie merge` and writes the
# campaign's statistics. submit_campaign.sh submits both; by hand:
#   jid=$(sbatch --parsable --array=1-$SORTIE_SHARDS scripts/slurm/campaign.sbatch shard)
#   sbatch --dependency=afterok:$jid scripts/slurm/campaign.sbatch merge
# Configuration (environment, exported to the jobs by sbatch's default --export=ALL):
#   SORTIE_BIN      the sortie executable, on a path every node sees (default: sortie on PATH)
#   SORTIE_OUT      a directory every node sees: shard-K-of-N.db, merged.db, stats.txt, stats.json
#   SORTIE_SHARDS   N, the number of shards (= the array's size)
#   SORTIE_TRIALS   the campaign's trial count (all shards together)
#   SORTIE_SEED     the campaign's first seed (default 1)
#   SORTIE_MISSION  mission file (default: the shipped pick_place)
#   SORTIE_RUN_ARGS further `sortie run` options, the same for every shard (e.g. "--faults F
#                   --max-time 300 --engine msm"); shards of one campaign must agree on them
#   SORTIE_JOBS     worker threads per shard (default: the task's --cpus-per-task, else 1)
# A shard whose database exists already (a requeued or restarted task) resumes it: trials that
# were committed are not run again. `sortie run` exits 1 when some trial failed, which is a
# result, not an error: the task then succeeds, so that the merge runs.
#SBATCH --job-name=sortie-campaign
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=sortie-%x-%A_%a.out
set -euo pipefail

role=${1:-shard}
sortie=${SORTIE_BIN:-sortie}
out=${SORTIE_OUT:?set SORTIE_OUT to a directory every node sees}
shards=${SORTIE_SHARDS:?set SORTIE_SHARDS (the array size)}
mkdir -p "$out"

case $role in
  shard)
    k=${SLURM_ARRAY_TASK_ID:?run as an array job: sbatch --array=1-$shards}
    trials=${SORTIE_TRIALS:?set SORTIE_TRIALS}
    jobs=${SORTIE_JOBS:-${SLURM_CPUS_PER_TASK:-1}}
    db=$out/shard-$k-of-$shards.db
    mission=()
    [ -n "${SORTIE_MISSION:-}" ] && mission=("$SORTIE_MISSION")
    # shellcheck disable=SC2206  # SORTIE_RUN_ARGS is a list of words
    extra=(${SORTIE_RUN_ARGS:-})
    status=0
    if [ -e "$db" ]; then
      echo "sortie shard $k/$shards: resuming $db"
      "$sortie" run "${mission[@]}" --resume --db "$db" --jobs "$jobs" "${extra[@]}" || status=$?
    else
      "$sortie" run "${mission[@]}" --trials "$trials" --seed "${SORTIE_SEED:-1}" \
        --shard "$k/$shards" --db "$db" --jobs "$jobs" "${extra[@]}" || status=$?
    fi
    [ "$status" -le 1 ] || { echo "sortie shard $k/$shards: exit $status" >&2; exit "$status"; }
    ;;
  merge)
    inputs=()
    for k in $(seq 1 "$shards"); do inputs+=("$out/shard-$k-of-$shards.db"); done
    "$sortie" merge "$out/merged.db" "${inputs[@]}"
    "$sortie" stats "$out/merged.db" > "$out/stats.txt"
    "$sortie" stats "$out/merged.db" --format json > "$out/stats.json"
    cat "$out/stats.txt"
    ;;
  *)
    echo "campaign.sbatch: the role is 'shard' (array task) or 'merge', not '$role'" >&2
    exit 2
    ;;
esac
