# One gearrattle-server with its SQLite steady-state cache on a named volume.
#
# UNTESTED: written on a development machine without a Docker engine; neither this
# file nor docker/Dockerfile has been run there (this file was only checked against
# the Compose schema with a linter). Usage, from the repository root:
#
#   docker compose -f docker/compose.yaml up --build -d
#   docker compose -f docker/compose.yaml ps          # STATUS shows (healthy)
#   build/release/bin/gearrattle --server 127.0.0.1:50051 describe
#   docker compose -f docker/compose.yaml down        # SIGTERM, drain, exit 0
#
# Paths here are relative to this file's directory (docker/): the build context `..`
# is the repository root, where .dockerignore lives. The built image is named
# gearrattle-server (project name + service name).

name: gearrattle

services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    volumes:
      - steady-cache:/var/cache/gearrattle
    environment:
      GEARRATTLE_LOG_LEVEL: info
      # stop_grace_period below must stay longer than this plus about 4 s (2 s for the
      # cancelled calls to finish, 2 s for gRPC to close its connections).
      GEARRATTLE_DRAIN_SECONDS: "10"
      # The default is the host's CPU count, whatever CPU limit the container has: set
      # it to the CPUs the container may really use.
      # GEARRATTLE_WORKERS: "4"
      # GEARRATTLE_QUEUE: "64"
      # GEARRATTLE_CACHE_SALT: ""
    ports:
      # Published on the host's loopback only: the API has no authentication and no TLS.
      - "127.0.0.1:50051:50051"
    # The image's CMD, spelled out: every interface of the container, cache in the volume.
    command: ["--listen", "0.0.0.0:50051", "--cache", "sqlite:/var/cache/gearrattle/steady.sqlite"]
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

volumes:
  # Survives `down` (not `down --volumes`); the image initialises it owned by uid 10001.
  steady-cache:
