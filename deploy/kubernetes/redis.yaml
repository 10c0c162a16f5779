# Redis for shadelab's jobs and result cache: one StatefulSet pod with an append-only file on a
# persistent volume (a restarted pod finds every queued job and kept result). An operator with
# a managed Redis deletes this file and points SHADELAB_REDIS at it.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: shadelab-redis
spec:
  serviceName: shadelab-redis
  replicas: 1
  selector:
    matchLabels: { app: shadelab-redis }
  template:
    metadata:
      labels: { app: shadelab-redis }
    spec:
      terminationGracePeriodSeconds: 30
      containers:
        - name: redis
          image: docker.io/library/redis:7
          args: ["--appendonly", "yes", "--appendfsync", "always", "--save", "",
                 "--maxmemory", "2gb", "--maxmemory-policy", "noeviction", "--dir", "/data"]
          ports: [{ name: redis, containerPort: 6379 }]
          resources:
            requests: { cpu: 250m, memory: 1Gi }
            limits: { memory: 2560Mi }
          readinessProbe:
            exec: { command: ["redis-cli", "ping"] }
            periodSeconds: 5
          livenessProbe:
            tcpSocket: { port: redis }
            periodSeconds: 10
          volumeMounts: [{ name: data, mountPath: /data }]
  volumeClaimTemplates:
    - metadata: { name: data }
      spec:
        accessModes: ["ReadWriteOnce"]
        resources: { requests: { storage: 4Gi } }
---
apiVersion: v1
kind: Service
metadata:
  name: shadelab-redis
spec:
  selector: { app: shadelab-redis }
  ports: [{ name: redis, port: 6379, targetPort: redis }]
