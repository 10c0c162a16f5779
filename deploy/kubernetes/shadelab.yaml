# shadelab on Kubernetes: replicas behind a Service, jobs and the result cache in Redis
# (redis.yaml, or an external Redis: change SHADELAB_REDIS). kubectl apply -f deploy/kubernetes/
apiVersion: apps/v1
kind: Deployment
metadata:
  name: shadelab
  labels: { app: shadelab }
spec:
  replicas: 3
  selector:
    matchLabels: { app: shadelab }
  strategy:
    rollingUpdate: { maxUnavailable: 0, maxSurge: 1 }
  template:
    metadata:
      labels: { app: shadelab }
    spec:
      # preStop 5 s (the endpoint leaves the Service first) + the drain's 30 s + margin.
      terminationGracePeriodSeconds: 40
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      containers:
        - name: shadelab
          image: shadelab:latest
          imagePullPolicy: IfNotPresent
          ports: [{ name: http, containerPort: 8080 }]
          env:
            - { name: SHADELAB_REDIS, value: "redis://shadelab-redis:6379" }
            - name: SHADELAB_REPLICA_ID
              valueFrom: { fieldRef: { fieldPath: metadata.name } }
            - { name: SHADELAB_WORKERS, value: "2" }
            - { name: SHADELAB_DRAIN_TIMEOUT, value: "30" }
            - { name: SHADELAB_ACCESS_LOG, value: "false" }
          # The service stays under 1 GiB at its default limits and memory budget; the limit
          # leaves room for the allocator's cached blocks (64 MiB trim threshold) and the cache.
          resources:
            requests: { cpu: "1", memory: 512Mi }
            limits: { cpu: "2", memory: 1280Mi }
          readinessProbe:
            httpGet: { path: /readyz, port: http }
            periodSeconds: 2
            timeoutSeconds: 1
            failureThreshold: 2
          livenessProbe:
            httpGet: { path: /healthz, port: http }
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
          lifecycle:
            # Keep serving while the endpoint is removed everywhere; then SIGTERM drains.
            preStop:
              exec: { command: ["bash", "-c", "sleep 5"] }
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: { drop: ["ALL"] }
---
apiVersion: v1
kind: Service
metadata:
  name: shadelab
spec:
  selector: { app: shadelab }
  ports: [{ name: http, port: 80, targetPort: http }]
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: shadelab
spec:
  scaleTargetRef: { apiVersion: apps/v1, kind: Deployment, name: shadelab }
  minReplicas: 3
  maxReplicas: 12
  metrics:
    # Rendering is CPU-bound: the workers saturate the CPU before anything else.
    - type: Resource
      resource: { name: cpu, target: { type: Utilization, averageUtilization: 70 } }
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: shadelab
spec:
  minAvailable: 2
  selector:
    matchLabels: { app: shadelab }
