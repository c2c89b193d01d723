# Several gearrattle-server replicas behind a gRPC balancer (HAProxy), sharing one Redis
# cache. Every image builds from Debian packages on debian:bookworm(-slim): nothing but
# the base images is pulled. From the repository root:
#
#   docker compose -f docker/compose.yaml up --build -d
#   docker compose -f docker/compose.yaml ps                  # servers "(healthy)"
#   build/release/bin/gearrattle --server 127.0.0.1:50051 describe
#   docker compose -f docker/compose.yaml up -d --scale server=5   # more replicas
#   docker compose -f docker/compose.yaml down                # SIGTERM, drain, exit 0
#
# podman-compose (Debian's 1.0.3) runs the same file: scripts/run-container-tests.sh
# builds the images, starts the stack with it and checks it (docs/operations.md,
# "Compose"); its `down` needs `-t 20` for the drain, as it ignores stop_grace_period.
#
# Paths are relative to this file's directory (docker/): the server's build context `..`
# is the repository root, where .dockerignore lives. GEARRATTLE_PORT (default 50051)
# moves the one published port.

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
    # The image's cache volume, as a tmpfs: with Redis as their cache the replicas store
    # nothing there, and an anonymous volume per replica would outlive `down`.
    tmpfs:
      - /var/cache/gearrattle
    depends_on:
      redis:
        condition: service_healthy
    restart: unless-stopped
    # Health: the image's own HEALTHCHECK (`gearrattle ... health`, every 30 s). Not
    # repeated here: podman-compose 1.0.3 (Debian 12) consumes a list-form `test` while
    # setting up the first replica and fails on the second.
    # Longer than GEARRATTLE_DRAIN_SECONDS (10 s) + 2 s + 2 s of shutdown grace.
    stop_grace_period: 20s
    stop_signal: SIGTERM

  redis:
    # Debian's Redis 7.0 (docker/redis/Dockerfile), the same server the official
    # redis:7.0-bookworm image has.
    build:
      context: redis
    image: gearrattle-redis:latest
    # A cache, not a database: no snapshots, no append-only file, and when full the
    # least recently used keys go (any key may go: every entry can be recomputed).
    # maxmemory must stay below the container's memory limit: Redis needs some room of
    # its own on top of the data. Protected mode off: it would refuse the replicas
    # (other hosts, no password); Redis is reachable on the Compose network only.
    command: ["redis-server", "--maxmemory", "256mb", "--maxmemory-policy", "allkeys-lru",
              "--save", "", "--appendonly", "no", "--protected-mode", "no"]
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

  balancer:
    # HAProxy from Debian (docker/balancer/Dockerfile, configured by
    # docker/balancer/haproxy.cfg): per-call round robin over the replicas that accept
    # connections, following the name "server" through the engine's DNS.
    build:
      context: balancer
    image: gearrattle-balancer:latest
    ports:
      # Published on the host's loopback only: the API has no authentication and no TLS.
      - "127.0.0.1:${GEARRATTLE_PORT:-50051}:8080"
    depends_on:
      server:
        condition: service_healthy
    restart: unless-stopped
    # HAProxy's soft stop lets running streams finish, for up to its hard-stop-after.
    stop_grace_period: 20s
