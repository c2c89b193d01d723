# Redis for docker/compose.yaml, from Debian's own package (Redis 7.0) on the same base
# as the server image, so that the stack builds without pulling anything but Debian
# packages. Build context: this folder.
#
#   docker build -t gearrattle-redis docker/redis
#
# The command line (memory limit, eviction, no persistence) is compose.yaml's.
FROM debian:bookworm-slim

ARG DEBIAN_FRONTEND=noninteractive
# redis-server brings redis-tools (redis-cli, for the health check).
RUN apt-get update \
 && apt-get install -y --no-install-recommends redis-server \
 && rm -rf /var/lib/apt/lists/*

# The package's own unprivileged user; the working directory is where Redis would write
# a snapshot if one were ever asked for (compose.yaml turns them off).
USER redis
WORKDIR /var/lib/redis
EXPOSE 6379
# Without a configuration file Redis starts in protected mode, which refuses clients
# from other containers: the network, not Redis, is what keeps strangers out here.
CMD ["redis-server", "--protected-mode", "no"]
