# An endoswarm plan as a Kubernetes Indexed Job: one pod per run of the plan,
# each running `endoswarm run --plan` for its JOB_COMPLETION_INDEX and writing
# /results/run-I.json to a shared volume. docs/cluster.md walks through it.
#
#   endoswarm plan --scenario world1 --robots 1-7 --runs 10 --duration 1200 \
#       --checkpoints 300,1200 --seed 1 --out plan.json      # prints "70 runs ..."
#   kubectl apply -f docker/k8s/indexed-job.yaml -l app.kubernetes.io/component=storage
#   kubectl wait --for=condition=ready pod/endoswarm-results
#   kubectl cp plan.json endoswarm-results:/results/plan.json
#   kubectl apply -f docker/k8s/indexed-job.yaml -l app.kubernetes.io/component=sweep
#   kubectl wait --for=condition=complete job/endoswarm-sweep --timeout=24h
#   kubectl cp endoswarm-results:/results results/
#   endoswarm collect --plan plan.json results/
#
# completions must equal the plan's run count (`jq '.runs | length' plan.json`);
# a different count leaves runs missing (collect lists them) or fails the extra
# indices (their --index is out of range, exit status 2).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: endoswarm-results
  labels:
    app.kubernetes.io/name: endoswarm
    app.kubernetes.io/component: storage
spec:
  # Every pod writes its own file; ReadWriteMany lets them run on any node.
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
# A pod holding the volume, to copy the plan in and the results out.
apiVersion: v1
kind: Pod
metadata:
  name: endoswarm-results
  labels:
    app.kubernetes.io/name: endoswarm
    app.kubernetes.io/component: storage
spec:
  securityContext:
    runAsNonRoot: true
    fsGroup: 999
  containers:
    - name: shell
      image: endoswarm:latest
      imagePullPolicy: IfNotPresent
      command: ["sleep", "infinity"]
      volumeMounts:
        - name: results
          mountPath: /results
  volumes:
    - name: results
      persistentVolumeClaim:
        claimName: endoswarm-results
---
apiVersion: batch/v1
kind: Job
metadata:
  name: endoswarm-sweep
  labels:
    app.kubernetes.io/name: endoswarm
    app.kubernetes.io/component: sweep
spec:
  completionMode: Indexed
  completions: 70          # = the plan's run count
  parallelism: 8           # pods at once; each uses one core
  # A retried index simply rewrites its own run-I.json (written, then renamed).
  backoffLimit: 20
  template:
    metadata:
      labels:
        app.kubernetes.io/name: endoswarm
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        # The volume must be writable by the image's endoswarm user: set fsGroup to its
        # group id (docker run --rm --entrypoint id endoswarm:latest).
        fsGroup: 999
      containers:
        - name: run
          image: endoswarm:latest    # docker build -f docker/Dockerfile -t endoswarm:latest .
          imagePullPolicy: IfNotPresent
          # The image's entrypoint is `endoswarm serve`; a task replaces it.
          # JOB_COMPLETION_INDEX is set by Kubernetes in every pod of an Indexed Job.
          command: ["endoswarm", "run", "--plan", "/results/plan.json", "--out", "/results"]
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              memory: 1Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: endoswarm-results
