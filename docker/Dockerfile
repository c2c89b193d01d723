# syntax=docker/dockerfile:1
#
# gearrattle-server (and the gearrattle CLI, for the health check) on Debian 12.
#
# UNTESTED: this file was written on a development machine that has no Docker engine,
# so it has never been built or run there. The package names below were checked with
# apt-cache on Debian 12, and the runtime list against the shared libraries that the
# release binaries built on that machine actually need (readelf -d / ldd / dpkg -S).
# The runtime stage also checks for missing libraries at build time (see below).
#
# Build from the repository root. The context must be the root, so that the
# /.dockerignore there keeps build/, out/ and .git out of the context:
#
#   docker build -f docker/Dockerfile -t gearrattle-server .
#   docker run --rm -p 127.0.0.1:50051:50051 -v gearrattle-cache:/var/cache/gearrattle \
#       --stop-timeout 20 gearrattle-server
#
# or `docker compose -f docker/compose.yaml up --build` (docker/compose.yaml).
# docs/operations.md describes the flags, the cache, health checks and draining.

ARG DEBIAN_IMAGE=debian:12

# ---------------------------------------------------------------------------------
# build: the whole toolchain and every -dev package (scripts/install-deps.sh), then
# only the two executables the image ships.
FROM ${DEBIAN_IMAGE} AS build

WORKDIR /src

# The dependency script alone first, so that the (slow) apt layer stays cached while
# the sources change.
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN bash scripts/install-deps.sh

COPY . .

# The top-level CMakeLists.txt uses ccache when it is installed (install-deps.sh
# installs it); the cache mount keeps its objects between image builds. Cache mounts
# need BuildKit, the default builder of Docker Engine 23 and later and of Compose v2.
RUN --mount=type=cache,target=/root/.cache/ccache \
    cmake --preset release \
 && cmake --build --preset release --target gearrattle-server gearrattle

# ---------------------------------------------------------------------------------
# runtime: the two executables and the shared libraries they load, nothing else.
FROM ${DEBIAN_IMAGE} AS runtime

# Runtime packages (bookworm names and the sonames they provide):
#   libgrpc++1.51         libgrpc++.so.1.51, libgrpc++_reflection.so.1.51
#   libgrpc29             libgrpc.so.29, libgpr.so.29, libupb.so.29, libaddress_sorting.so.29
#   libprotobuf32         libprotobuf.so.32 (Protobuf 3.21)
#   libabsl20220623       libabsl_*.so.20220623 (Abseil, used by gRPC)
#   libsundials-cvode6    libsundials_cvode.so.6 (SUNDIALS 6.4)
#   libsundials-nvecserial6  libsundials_nvecserial.so.6: core links it, although with
#                         Debian's linker defaults the current binary does not record it
#                         as NEEDED; 0.5 MB of insurance against a change in linking
#   libspdlog1.10, libfmt9  logging (spdlog 1.10 with the external fmt 9)
#   libsqlite3-0          the SQLite cache
#   libssl3               libcrypto.so.3 (SHA-256 of cache keys) and libssl.so.3 (gRPC)
# apt pulls their own dependencies (libc-ares2, libre2-9, zlib1g, libprotoc32,
# libgfortran5, ...); libstdc++6 and libgcc-s1 are in the base image.
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 \
      libsundials-cvode6 libsundials-nvecserial6 \
      libspdlog1.10 libfmt9 \
      libsqlite3-0 libssl3 \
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

EXPOSE 50051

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
# both on the command line and in the environment takes the command-line value; a flag
# given twice on the command line is a usage error).
ENTRYPOINT ["gearrattle-server"]
CMD ["--listen", "0.0.0.0:50051", "--cache", "sqlite:/var/cache/gearrattle/steady.sqlite"]
