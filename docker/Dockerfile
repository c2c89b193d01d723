# syntax=docker/dockerfile:1
#
# gearrattle-server, with the gearrattle CLI for its health check, on Debian 12.
#
# Build from the repository root (the context must be the root, where .dockerignore
# keeps build/, out/ and .git out of it):
#
#   docker build -f docker/Dockerfile -t gearrattle-server .
#   docker run --rm -p 127.0.0.1:50051:50051 -v gearrattle-cache:/var/cache/gearrattle \
#       --stop-timeout 20 gearrattle-server
#
# or through docker/compose.yaml (replicas, Redis, a gRPC balancer). docs/operations.md
# describes flags, cache, health, metrics and draining.
#
# Built and run for real by scripts/run-container-tests.sh (podman, on CI too), which
# builds it unchanged with `podman build --pull=never --format docker` (the OCI format
# would drop the HEALTHCHECK); tests/deploy/test_deploy_files.py (ctest -L deploy) checks
# statically that the paths it copies exist, the build stage runs exactly the scripts CI
# runs, the binaries it copies are targets the release preset builds, and every shared
# library those binaries need directly comes from a package installed below (or from
# the base image).

# ---------------------------------------------------------------------------------
# build: the project's own scripts, as CI runs them (.ci/run -> scripts/run-tests.sh,
# which runs scripts/install-deps.sh, configures and builds the release preset, then
# ctest). Only the unit tests run by default: the service and e2e suites start servers
# and need a minute or more; `--build-arg TEST_LABELS=.` runs them all.
FROM debian:bookworm AS build

WORKDIR /src

# The dependency script alone first, so that the (slow) apt layer stays cached while
# the sources change; run-tests.sh runs it again, which then finds everything present.
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN bash scripts/install-deps.sh

COPY . .

# The top-level CMakeLists.txt uses ccache when installed (install-deps.sh installs it);
# the cache mount keeps its objects between image builds (BuildKit, the default builder
# of Docker Engine 23+ and Compose v2).
ARG TEST_LABELS=unit
RUN --mount=type=cache,target=/root/.cache/ccache \
    bash scripts/run-tests.sh -L "${TEST_LABELS}"

# ---------------------------------------------------------------------------------
# runtime: the two executables and the shared libraries they load, nothing else.
FROM debian:bookworm-slim AS runtime

# Runtime packages (bookworm names and what they provide):
#   libgrpc++1.51            libgrpc++.so.1.51, libgrpc++_reflection.so.1.51
#   libgrpc29                libgrpc.so.29, libgpr.so.29, libupb.so.29, ...
#   libprotobuf32            libprotobuf.so.32 (Protobuf 3.21)
#   libabsl20220623          libabsl_*.so.20220623 (Abseil, used by gRPC)
#   libsundials-cvodes6      libsundials_cvodes.so.6 (SUNDIALS 6.4: CVODE with the
#                            quadratures of the power integrals)
#   libsundials-nvecserial6  core links it; with Debian's linker defaults the binary does
#                            not record it as NEEDED today, 0.5 MB against a change there
#   libspdlog1.10, libfmt9   logging (spdlog 1.10 with the external fmt 9)
#   libsqlite3-0             the SQLite cache
#   libssl3                  libcrypto.so.3 (SHA-256 of cache keys) and libssl.so.3 (gRPC)
#   libcpp-httplib0.11       the /metrics endpoint (--metrics-listen)
#   libhiredis0.14           the Redis cache tier (--cache redis://HOST:PORT)
# apt pulls their own dependencies (libc-ares2, libre2-9, zlib1g, libbrotli1, ...);
# libc6, libstdc++6 and libgcc-s1 are in the base image.
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 \
      libsundials-cvodes6 libsundials-nvecserial6 \
      libspdlog1.10 libfmt9 \
      libsqlite3-0 libssl3 \
      libcpp-httplib0.11 \
      libhiredis0.14 \
 && rm -rf /var/lib/apt/lists/*

COPY --from=build /src/build/release/bin/gearrattle-server /src/build/release/bin/gearrattle \
     /usr/local/bin/

# Fail the image build, rather than the first container start, when a shared library
# is missing; then make sure both programs load and parse their flags.
RUN set -eu; \
    for program in gearrattle-server gearrattle; do \
      if ldd "/usr/local/bin/${program}" | grep 'not found'; then \
        echo "${program}: shared libraries missing from the runtime stage" >&2; exit 1; \
      fi; \
    done; \
    gearrattle-server --help > /dev/null; \
    gearrattle --help > /dev/null

# A fixed, numeric, unprivileged user (numeric so that Kubernetes' runAsNonRoot can
# verify it). The cache directory is created here, owned by that user, before the
# VOLUME line: a new named volume is initialised from it, ownership included. A bind
# mount is not: the host directory must then be writable by uid 10001 (otherwise the
# server logs a warning and keeps serving from its memory LRU, see operations.md).
RUN groupadd --system --gid 10001 gearrattle \
 && useradd --system --uid 10001 --gid gearrattle --home-dir /nonexistent --no-create-home \
      --shell /usr/sbin/nologin gearrattle \
 && install -d -o gearrattle -g gearrattle -m 0750 /var/cache/gearrattle

# With XDG_CACHE_HOME=/var/cache the server's default cache path (used when --cache is
# not given) is /var/cache/gearrattle/steady.sqlite, the same file as the explicit
# --cache below, so a replaced command line keeps using the volume.
ENV XDG_CACHE_HOME=/var/cache

VOLUME ["/var/cache/gearrattle"]
USER 10001:10001
WORKDIR /var/cache/gearrattle

# 50051: gRPC. 9090: /metrics, only when --metrics-listen 0.0.0.0:9090 is given (the
# server's default is no metrics endpoint; a bare port would mean 127.0.0.1).
EXPOSE 50051 9090

# The server drains on SIGTERM (health NOT_SERVING, new calls UNAVAILABLE, calls in
# flight get --drain-seconds, default 10 s, then are cancelled) and exits 0. Give it
# more than that before SIGKILL: `docker stop -t 20`, `docker run --stop-timeout 20`,
# or stop_grace_period in compose.yaml. It runs as PID 1 without an init: it blocks
# SIGTERM/SIGINT and takes them with sigwait, so the kernel's rule that drops signals
# to PID 1 without a handler does not apply, and it starts no child processes.
STOPSIGNAL SIGTERM

# gearrattle health exits 0 only when the server answers SERVING (NOT_SERVING while it
# drains, UNREACHABLE when it is down: exit 3). It must use the port in --listen.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["gearrattle", "--server", "127.0.0.1:50051", "--timeout", "3", "health"]

# Flags given as a command replace all of CMD, so repeat --listen and --cache there,
# or set any other option through its GEARRATTLE_* environment variable (a flag given
# both on the command line and in the environment takes the command-line value).
ENTRYPOINT ["gearrattle-server"]
CMD ["--listen", "0.0.0.0:50051", "--cache", "sqlite:/var/cache/gearrattle/steady.sqlite"]
