# Workers as a Kubernetes Deployment pointed at the server's Service (sowsim-server.yaml). Scale with
#   kubectl scale deployment/sowsim-worker --replicas=20
# The image is built from this repository (build/bin/sowsim-worker plus its shared libraries). The
# worker serves no HTTP, so it has no probes: a worker that hangs loses its lease and the server
# gives the job to another one.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: sowsim-worker
  labels: { app: sowsim-worker, app.kubernetes.io/part-of: sowsim }
spec:
  replicas: 4
  selector:
    matchLabels: { app: sowsim-worker }
  template:
    metadata:
      labels: { app: sowsim-worker }
    spec:
      # SIGTERM first: the worker gives back its job before the pod goes.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        # the token Secret's files are group-readable by fsGroup (defaultMode 0440)
        fsGroup: 10001
      containers:
        - name: worker
          image: registry.example.invalid/sowsim-worker:0.1
          # --threads matches the CPU limit: OpenMP would otherwise start one thread per node core.
          args: ["--server", "http://sowsim-server:8080", "--token-file", "/etc/sowsim/tokens",
                 "--threads", "4"]
          resources:
            requests: { cpu: "4", memory: "1Gi" }
            limits: { cpu: "4", memory: "4Gi" }
          volumeMounts:
            - { name: tokens, mountPath: /etc/sowsim, readOnly: true }
      volumes:
        - name: tokens
          secret: { secretName: sowsim-tokens, defaultMode: 0440 }
