# Sourced by scripts/run-container-tests.sh: makes this Debian 12 machine run containers
# with podman, without a Docker engine and without an image registry.
#
#   install_container_packages   the Debian packages (idempotent, like install-deps.sh),
#                                and Debian's kubectl when there is none
#   configure_podman             a containers.conf drop-in of our own (rewritten each run)
#
# Why each setting (found by running containers on the development machines):
#   runtime = "runc"        crun (podman's first choice when installed) refuses these
#                           machines' cgroup v1 layout; runc runs on it.
#   default_ulimits = []    otherwise podman raises RLIMIT_NOFILE in every container above
#                           the sandbox's hard limit and the start fails with
#                           "setrlimit ... Operation not permitted".
#   network_backend         netavark with aardvark-dns: a Compose network needs its
#                           containers to find each other by service name (the replicas
#                           "redis", the balancer "server"), which aardvark-dns answers.
#                           Set explicitly: podman's automatic choice is CNI on a machine
#                           that has images already, which resolves no names without
#                           the separate dnsname plugin.

container_packages=(
  podman runc conmon uidmap slirp4netns fuse-overlayfs
  netavark aardvark-dns
  # netavark sets up every container network with iptables, but Debian's netavark does
  # not depend on it: on a machine without it the first RUN of an image build fails with
  # "netavark: No such file or directory (os error 2)" (seen on a fresh machine)
  iptables
  # the base image
  debootstrap
  # the replicated stack
  podman-compose
)

install_container_packages() {
  local missing=() p
  if ! command -v kubectl >/dev/null 2>&1; then
    # Only for `kubectl kustomize` (rendering docker/k8s offline); any kubectl will do.
    container_packages+=(kubernetes-client)
  fi
  for p in "${container_packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "container-tests: all ${#container_packages[@]} container packages present"
    return 0
  fi
  echo "container-tests: installing ${missing[*]}"
  local sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq \
    --no-install-recommends "${missing[@]}"
}

podman_conf_dropin=/etc/containers/containers.conf.d/50-gearrattle-container-tests.conf

configure_podman() {
  local wanted
  wanted=$(cat <<'EOF'
# Written by GearRattle's scripts/lib/podman-setup.sh (the reasons are there).
[containers]
default_ulimits = []

[engine]
runtime = "runc"

[network]
network_backend = "netavark"
EOF
)
  if [ -f "$podman_conf_dropin" ] && [ "$(cat "$podman_conf_dropin")" = "$wanted" ]; then
    return 0
  fi
  local sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  "${sudo_cmd[@]}" mkdir -p "$(dirname "$podman_conf_dropin")"
  printf '%s\n' "$wanted" | "${sudo_cmd[@]}" tee "$podman_conf_dropin" >/dev/null
  echo "container-tests: wrote $podman_conf_dropin"
}
