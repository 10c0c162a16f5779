# Three shadelab replicas behind nginx, jobs and the fleet-wide result cache in Redis (AOF on).
#   scripts/container.sh                 # builds the image shadelab:latest (podman)
#   docker compose -f docker/compose.yaml up     (or podman-compose)
#   curl -s http://127.0.0.1:8080/readyz
name: shadelab
x-shadelab: &shadelab
  image: shadelab:latest
  restart: unless-stopped
  depends_on:
    redis:
      condition: service_healthy
  # The drain (SIGTERM: finish the work in hand) gets its 30 s before SIGKILL.
  stop_grace_period: 35s
  deploy:
    resources:
      limits: { memory: 1536M, cpus: "2" }
      reservations: { memory: 512M }
services:
  redis:
    image: docker.io/library/redis:7
    command: ["redis-server", "--appendonly", "yes", "--appendfsync", "always",
              "--save", "", "--maxmemory", "2gb", "--maxmemory-policy", "noeviction"]
    volumes: ["redis-data:/data"]
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 2s
      retries: 10
  shadelab-1:
    <<: *shadelab
    environment:
      SHADELAB_REDIS: redis://redis:6379
      SHADELAB_REPLICA_ID: shadelab-1
      SHADELAB_WORKERS: "2"
      SHADELAB_DRAIN_TIMEOUT: "30"
      SHADELAB_ACCESS_LOG: "false"
  shadelab-2:
    <<: *shadelab
    environment:
      SHADELAB_REDIS: redis://redis:6379
      SHADELAB_REPLICA_ID: shadelab-2
      SHADELAB_WORKERS: "2"
      SHADELAB_DRAIN_TIMEOUT: "30"
      SHADELAB_ACCESS_LOG: "false"
  shadelab-3:
    <<: *shadelab
    environment:
      SHADELAB_REDIS: redis://redis:6379
      SHADELAB_REPLICA_ID: shadelab-3
      SHADELAB_WORKERS: "2"
      SHADELAB_DRAIN_TIMEOUT: "30"
      SHADELAB_ACCESS_LOG: "false"
  nginx:
    image: docker.io/library/nginx:1.22
    volumes: ["./nginx.conf:/etc/nginx/nginx.conf:ro"]
    ports: ["8080:8080"]
    depends_on: [shadelab-1, shadelab-2, shadelab-3]
volumes:
  redis-data: {}
