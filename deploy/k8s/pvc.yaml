# The shared volume the shards write into and the merge reads: every pod of the indexed Job
# mounts it at /shards. ReadWriteMany, since the pods may run on different nodes (use a
# storage class that offers it: NFS, CephFS, a cloud file store).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: graspbench-shards
  labels:
    app: graspbench
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 2Gi
