# The default suite as a Kubernetes Indexed Job of 4 shards. Each pod gets its index in
# JOB_COMPLETION_INDEX (set by Kubernetes for completionMode: Indexed), which run-shard.sh
# reads; every shard writes /results/shards/shard-<index> on a shared volume. Then:
#   kubectl apply -f deploy/kubernetes/artrack-shards.yaml
#   kubectl wait --for=condition=complete job/artrack-shards --timeout=1h
#   (in a pod with the volume)  artrack merge /results/shards/shard-* --out /results/latest
# The image is the repository with `cargo build --release -p artrack` done and the binary on
# PATH (working directory: the repository root); build and push it under this name first.
apiVersion: batch/v1
kind: Job
metadata:
  name: artrack-shards
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 4
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: artrack:latest
          workingDir: /artrack
          command: ["deploy/run-shard.sh", "--threads", "2"]
          env:
            - name: SHARD_COUNT
              value: "4"
            - name: SHARD_OUT
              value: /results/shards
          resources:
            requests:
              cpu: "2"
              memory: 4Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: artrack-results
