# A sortie campaign as a Kubernetes Indexed Job (issue 22; docs/campaigns.md): pod K-1 of N runs
# `sortie run --shard K/N` into /campaign/shard-K-of-N.db on a shared volume; a second Job merges
# the N databases with `sortie merge` once the first has completed. Kubernetes has no dependency
# between Jobs, so apply them in two steps (the label selects the document):
#   kubectl apply -f scripts/k8s/campaign.yaml -l sortie.io/role=storage
#   kubectl apply -f scripts/k8s/campaign.yaml -l sortie.io/role=shards
#   kubectl wait --for=condition=complete --timeout=24h job/sortie-campaign-shards
#   kubectl apply -f scripts/k8s/campaign.yaml -l sortie.io/role=merge
#   kubectl logs job/sortie-campaign-merge        # the campaign's statistics
# Before use: an image with the sortie executable and its missions (IMAGE below, e.g. built from
# this repository on Debian 12 with scripts/setup.sh), a ReadWriteMany storage class for the
# claim, and the campaign's numbers: SHARDS in three places (completions, SORTIE_SHARDS twice),
# TRIALS, SEED and the run options, which must be the same for every shard.
# UNTESTED HERE: Debian 12 packages only kubectl (kubernetes-client 1.20), no kubelet or API
# server, so no local cluster could be started on this machine; the Slurm path is the tested one
# (scripts/slurm/test_one_node.sh). Indexed Jobs need Kubernetes >= 1.21 (stable in 1.24).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: sortie-campaign
  labels:
    sortie.io/role: storage
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 10Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: sortie-campaign-shards
  labels:
    sortie.io/role: shards
spec:
  completionMode: Indexed
  completions: 4          # SHARDS
  parallelism: 4          # pods at once (<= SHARDS)
  backoffLimit: 8         # a failed pod is retried; its shard resumes from its database
  template:
    metadata:
      labels:
        sortie.io/role: shards
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: IMAGE    # an image with /usr/local/bin/sortie and the shipped missions
          resources:
            requests: {cpu: "1"}
          env:
            - name: SORTIE_SHARDS
              value: "4"  # SHARDS
            - name: SORTIE_TRIALS
              value: "100"
            - name: SORTIE_SEED
              value: "1"
            - name: SORTIE_RUN_ARGS
              value: ""   # e.g. "--faults /opt/sortie/missions/faults/thesis_mix.toml"
          command: ["/bin/bash", "-c"]
          args:
            - |
              set -u
              k=$((JOB_COMPLETION_INDEX + 1))
              db=/campaign/shard-$k-of-$SORTIE_SHARDS.db
              if [ -e "$db" ]; then
                sortie run --resume --db "$db" --jobs 1 $SORTIE_RUN_ARGS
              else
                sortie run --trials "$SORTIE_TRIALS" --seed "$SORTIE_SEED" \
                  --shard "$k/$SORTIE_SHARDS" --db "$db" --jobs 1 $SORTIE_RUN_ARGS
              fi
              status=$?
              # 1: some trials failed, a result; 2 and above: an error.
              [ "$status" -le 1 ]
          volumeMounts:
            - {name: campaign, mountPath: /campaign}
      volumes:
        - name: campaign
          persistentVolumeClaim: {claimName: sortie-campaign}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: sortie-campaign-merge
  labels:
    sortie.io/role: merge
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        sortie.io/role: merge
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: IMAGE
          env:
            - name: SORTIE_SHARDS
              value: "4"  # SHARDS
          command: ["/bin/bash", "-c"]
          args:
            - |
              set -eu
              inputs=()
              for k in $(seq 1 "$SORTIE_SHARDS"); do
                inputs+=("/campaign/shard-$k-of-$SORTIE_SHARDS.db")
              done
              sortie merge /campaign/merged.db "${inputs[@]}"
              sortie stats /campaign/merged.db | tee /campaign/stats.txt
          volumeMounts:
            - {name: campaign, mountPath: /campaign}
      volumes:
        - name: campaign
          persistentVolumeClaim: {claimName: sortie-campaign}
