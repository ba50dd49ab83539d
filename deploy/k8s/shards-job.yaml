# One shard of a graspbench run per pod: an Indexed Job of 4 completions; pod I gets
# JOB_COMPLETION_INDEX=I and runs `--shard I/4` into /shards/I on the shared volume. A pod
# that is restarted resumes its shard from the checkpoint (--resume). Change the study's
# command in STUDY, and the shard count in completions, parallelism and SHARD_COUNT together
# (and the merge Job's list).
apiVersion: batch/v1
kind: Job
metadata:
  name: graspbench-shards
  labels:
    app: graspbench
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 8
  template:
    metadata:
      labels:
        app: graspbench
    spec:
      securityContext:
        fsGroup: 1000
      # Studies that scan (paper lab, --perception scan) give one machine's numbers only on
      # one CPU type: pin the pods to one, e.g. with a nodeSelector on a CPU-model label.
      restartPolicy: OnFailure
      containers:
        - name: shard
          image: graspbench:latest
          env:
            - name: SHARD_COUNT
              value: "4"
            - name: STUDY
              value: "paper sim"
          command: ["/bin/sh", "-c"]
          args:
            - exec graspbench $STUDY --shard "$JOB_COMPLETION_INDEX/$SHARD_COUNT" --resume --out "/shards/$JOB_COMPLETION_INDEX"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
          volumeMounts:
            - name: shards
              mountPath: /shards
      volumes:
        - name: shards
          persistentVolumeClaim:
            claimName: graspbench-shards
