# The gRPC balancer of docker/compose.yaml: HAProxy from Debian's package, on the same
# base as the server image. Build context: this folder.
#
#   docker build -t gearrattle-balancer docker/balancer
#
# haproxy.cfg (beside this file) says how it balances and why.
FROM debian:bookworm-slim

ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends haproxy \
 && rm -rf /var/lib/apt/lists/*

COPY haproxy.cfg /etc/haproxy/haproxy.cfg
# Fail the build, not the first start, on a configuration error.
RUN haproxy -c -f /etc/haproxy/haproxy.cfg

# The package's unprivileged user; 8080 needs no privilege to bind.
USER haproxy
EXPOSE 8080
# -W: master-worker (the master forwards SIGTERM/SIGUSR1 to the worker); -db: stay in
# the foreground with the logs on stderr.
STOPSIGNAL SIGUSR1
ENTRYPOINT ["haproxy", "-W", "-db", "-f", "/etc/haproxy/haproxy.cfg"]
