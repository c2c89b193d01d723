# Several gearrattle-server replicas behind Envoy, sharing one Redis cache.
#
# NOT RUN HERE: the development machine has no Docker engine. tests/deploy checks what
# can be checked without one (this file parses, names existing files, flags and ports
# that agree with docker/envoy.yaml and the Dockerfile). From the repository root:
#
#   docker compose -f docker/compose.yaml up --build -d
#   docker compose -f docker/compose.yaml ps                  # servers "(healthy)"
#   build/release/bin/gearrattle --server 127.0.0.1:50051 describe
#   docker compose -f docker/compose.yaml up -d --scale server=5   # more replicas
#   docker compose -f docker/compose.yaml down                # SIGTERM, drain, exit 0
#
# Paths are relative to this file's directory (docker/): the build context `..` is the
# repository root, where .dockerignore lives.
#
# Envoy is the only published port. It balances every gRPC call (an HTTP/2 request) on
# its own, round robin over the replicas that pass its gRPC health check, so one client
# connection is spread over all of them; a client may also skip Envoy and balance
# itself (docs/operations.md, "Scale").

name: gearrattle

services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: gearrattle-server:latest
    deploy:
      replicas: 3
    # Replicas are stateless apart from the cache: all of them share Redis, with each
    # one's memory LRU in front (--cache-entries). The metrics port is reachable on the
    # Compose network only (for a Prometheus there), never published.
    command: ["--listen", "0.0.0.0:50051", "--cache", "redis://redis:6379",
              "--metrics-listen", "0.0.0.0:9090"]
    environment:
      GEARRATTLE_LOG_LEVEL: info
      # stop_grace_period below must stay longer than this plus about 4 s (2 s for the
      # cancelled calls to finish, 2 s for gRPC to close its connections).
      GEARRATTLE_DRAIN_SECONDS: "10"
      # The default is the host's CPU count, whatever CPU limit the container has: set
      # it to the CPUs a replica may really use.
      # GEARRATTLE_WORKERS: "2"
      # GEARRATTLE_QUEUE: "64"
      # Change it to invalidate everything Redis holds for this deployment.
      # GEARRATTLE_CACHE_SALT: ""
    expose:
      - "50051"
      - "9090"
    depends_on:
      redis:
        condition: service_healthy
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "gearrattle", "--server", "127.0.0.1:50051", "--timeout", "3", "health"]
      interval: 30s
      timeout: 5s
      retries: 3
      start_period: 10s
    # Longer than GEARRATTLE_DRAIN_SECONDS (10 s) + 2 s + 2 s of shutdown grace.
    stop_grace_period: 20s
    stop_signal: SIGTERM

  redis:
    # Debian 12 ships Redis 7.0 too; the official image is used for its small size.
    image: redis:7.0-bookworm
    # A cache, not a database: no snapshots, no append-only file, and when full the
    # least recently used keys go (any key may go: every entry can be recomputed).
    # maxmemory must stay below the container's memory limit: Redis needs some room of
    # its own on top of the data.
    command: ["redis-server", "--maxmemory", "256mb", "--maxmemory-policy", "allkeys-lru",
              "--save", "", "--appendonly", "no"]
    expose:
      - "6379"
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 10s
      timeout: 3s
      retries: 3
    deploy:
      resources:
        limits:
          memory: 320m

  envoy:
    image: envoyproxy/envoy:v1.31-latest
    command: ["envoy", "--config-path", "/etc/envoy/envoy.yaml"]
    volumes:
      - ./envoy.yaml:/etc/envoy/envoy.yaml:ro
    ports:
      # Published on the host's loopback only: the API has no authentication and no TLS.
      - "127.0.0.1:50051:8080"
    depends_on:
      server:
        condition: service_healthy
    restart: unless-stopped
