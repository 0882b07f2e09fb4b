# One dataset as a Kubernetes Indexed Job: pod K (JOB_COMPLETION_INDEX, from 0) of `completions` generates its
# part with `--shard env` into the shared volume at /data/OUT, writing manifest-K-of-N.csv. DRUMSIM_SHARD_COUNT
# must equal `completions` (Kubernetes does not put it in the environment). Fill in the image (a Debian 12 image
# in which scripts/setup.sh has run, the workspace at /drumsim) and the claim, then:
#   kubectl apply -f deploy/kubernetes/generate-dataset-job.yaml
#   kubectl wait --for=condition=complete job/drumsim-dataset --timeout=4h
#   kubectl run drumsim-merge --rm -i --restart=Never --image=IMAGE --overrides='...the same volume...' -- \
#     /drumsim/scripts/generate_dataset.sh --merge /data/big --out /data/big
# A failed pod is retried (backoffLimitPerIndex) and resumes: the trials it finished are skipped.
apiVersion: batch/v1
kind: Job
metadata:
  name: drumsim-dataset
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: generate
          image: REGISTRY/drumsim:latest
          workingDir: /drumsim
          command: ["scripts/generate_dataset.sh"]
          args: ["--out", "/data/big", "--trials", "4000", "--seed", "0", "-j", "4", "--shard", "env"]
          env:
            - name: DRUMSIM_SHARD_COUNT
              value: "8"  # = completions
          resources:
            requests: {cpu: "4", memory: 8Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: drumsim-data
