# Merges the 4 shard folders on the shared volume into /shards/merged, the run folder the
# unsharded run writes. Apply it once the shards' Job is complete:
#   kubectl wait --for=condition=complete job/graspbench-shards --timeout=24h
#   kubectl apply -f deploy/k8s/merge-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: graspbench-merge
  labels:
    app: graspbench
spec:
  completions: 1
  backoffLimit: 2
  template:
    metadata:
      labels:
        app: graspbench
    spec:
      securityContext:
        fsGroup: 1000
      restartPolicy: Never
      containers:
        - name: merge
          image: graspbench:latest
          command: ["graspbench", "merge", "/shards/0", "/shards/1", "/shards/2", "/shards/3", "--out", "/shards/merged"]
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: shards
              mountPath: /shards
      volumes:
        - name: shards
          persistentVolumeClaim:
            claimName: graspbench-shards
