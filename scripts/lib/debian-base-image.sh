# Sourced by scripts/run-container-tests.sh: a Debian 12 base image made here from
# Debian's packages, since no image registry can be reached from these machines.
#
#   ensure_debian_base_image   makes it once (about 2 minutes), then finds it in podman's
#                              storage and does nothing
#
# debootstrap --variant=minbase gives the Essential packages plus apt; the root file
# system is then trimmed as Debian's own -slim images are (no documentation, manual
# pages or translations, now or in packages installed later; copyright files stay) and
# imported under both names the Dockerfiles use, debian:bookworm and
# debian:bookworm-slim: one image, since neither stage needs what the full image adds.
# Podman stores an imported short name as localhost/NAME, and FROM debian:bookworm with
# --pull=never resolves to it; elsewhere the same FROM pulls the official images.

base_image_label=org.gearrattle.base-image

ensure_debian_base_image() {
  if podman image exists localhost/debian:bookworm \
      && podman image exists localhost/debian:bookworm-slim; then
    echo "container-tests: base image debian:bookworm present, reused"
    return 0
  fi
  local rootfs
  rootfs=$(mktemp -d /var/tmp/gearrattle-rootfs.XXXXXX)
  echo "container-tests: making the base image with debootstrap (once per machine)"
  if ! nice -n 15 debootstrap --variant=minbase bookworm "$rootfs" >"$rootfs.log" 2>&1; then
    tail -n 30 "$rootfs.log" >&2
    rm -rf "$rootfs" "$rootfs.log"
    echo "container-tests: debootstrap failed (log above)" >&2
    return 1
  fi
  trim_rootfs "$rootfs"
  local status=0
  tar -C "$rootfs" --numeric-owner -c . \
    | podman import --change 'CMD ["bash"]' \
        --change "LABEL $base_image_label=debootstrap-minbase-bookworm" \
        - localhost/debian:bookworm >/dev/null || status=$?
  rm -rf "$rootfs" "$rootfs.log"
  [ "$status" -eq 0 ] || return "$status"
  podman tag localhost/debian:bookworm localhost/debian:bookworm-slim
  echo "container-tests: base image $(podman image inspect --format '{{.Size}}' \
    localhost/debian:bookworm | awk '{printf "%.0f MB", $1 / 1e6}')"
}

trim_rootfs() {
  local rootfs=$1
  # The suites an official bookworm image lists, so that apt-get in a build gets the
  # same (point release and security) package versions as the host it is compared to,
  # from the mirror debootstrap used (its security archive beside it, as on Debian's
  # default mirror).
  local mirror
  mirror=$(awk '$1 == "deb" { print $2; exit }' "$rootfs/etc/apt/sources.list")
  [ -n "$mirror" ] || { echo "container-tests: no mirror in the rootfs's sources.list" >&2; return 1; }
  rm -f "$rootfs/etc/apt/sources.list"
  cat >"$rootfs/etc/apt/sources.list.d/debian.sources" <<EOF
Types: deb
URIs: $mirror
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: $mirror-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  # Packages installed in a container later leave these out too.
  cat >"$rootfs/etc/dpkg/dpkg.cfg.d/gearrattle-slim" <<'EOF'
# Containers need no documentation, manual pages or message translations.
path-exclude=/usr/share/doc/*
path-include=/usr/share/doc/*/copyright
path-exclude=/usr/share/man/*
path-exclude=/usr/share/info/*
path-exclude=/usr/share/locale/*
path-exclude=/usr/share/lintian/*
EOF
  # Image layers should keep neither downloaded packages nor apt's binary caches of the
  # package lists (80 MB after an apt-get update; apt works without them).
  cat >"$rootfs/etc/apt/apt.conf.d/50gearrattle-no-caches" <<'EOF'
APT::Keep-Downloaded-Packages "false";
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
EOF
  find "$rootfs/usr/share/doc" -mindepth 1 ! -type d ! -name copyright -delete
  find "$rootfs/usr/share/doc" -mindepth 1 -type d -empty -delete
  rm -rf "$rootfs/usr/share/man/"* "$rootfs/usr/share/info/"* "$rootfs/usr/share/locale/"*
  rm -rf "$rootfs/var/lib/apt/lists/"* "$rootfs/var/cache/apt/"*.bin \
    "$rootfs/var/cache/apt/archives/"*.deb "$rootfs/var/log/"*.log
  # The engine provides these per container; debootstrap copied the host's.
  : >"$rootfs/etc/resolv.conf"
  : >"$rootfs/etc/hostname"
}
