# The sowsim server in Kubernetes: one pod of a StatefulSet, so its SQLite database and traces sit
# on a volume that follows the pod (the server is the only writer of both; a second replica would
# be a second database, not a standby). The Service gives workers a stable name:
# http://sowsim-server:8080. Apply with sowsim-tokens.yaml and sowsim-workers.yaml.
apiVersion: v1
kind: Service
metadata:
  name: sowsim-server
  labels: { app: sowsim-server, app.kubernetes.io/part-of: sowsim }
spec:
  selector: { app: sowsim-server }
  ports:
    - { name: http, port: 8080, targetPort: http }
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: sowsim-server
  labels: { app: sowsim-server, app.kubernetes.io/part-of: sowsim }
spec:
  serviceName: sowsim-server
  replicas: 1
  selector:
    matchLabels: { app: sowsim-server }
  template:
    metadata:
      labels: { app: sowsim-server }
    spec:
      # SIGTERM: the server stops taking requests, checkpoints the WAL and closes the database.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: server
          image: registry.example.invalid/sowsim-server:0.1
          args: ["--listen", "0.0.0.0:8080", "--data", "/var/lib/sowsim",
                 "--token-file", "/etc/sowsim/tokens", "--workers", "0",
                 "--static-dir", "/opt/sowsim/web_static", "--durability", "full"]
          ports:
            - { name: http, containerPort: 8080 }
          # Liveness: the process answers. Readiness: the database answers and the server is
          # not shutting down, so a pod that cannot serve is taken out of the Service.
          livenessProbe:
            httpGet: { path: /healthz, port: http }
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
          readinessProbe:
            httpGet: { path: /readyz, port: http }
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          # Migrations run at start; give a large database time before liveness counts.
          startupProbe:
            httpGet: { path: /healthz, port: http }
            periodSeconds: 2
            failureThreshold: 60
          resources:
            requests: { cpu: "1", memory: "512Mi" }
            limits: { cpu: "2", memory: "2Gi" }
          volumeMounts:
            - { name: data, mountPath: /var/lib/sowsim }
            - { name: tokens, mountPath: /etc/sowsim, readOnly: true }
      volumes:
        - name: tokens
          secret: { secretName: sowsim-tokens, defaultMode: 0440 }
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests: { storage: 20Gi }
