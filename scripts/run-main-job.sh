#!/usr/bin/env bash
# The project's main job: the paper's six steady-state cases through the real service.
#
#   1. installs missing Debian packages, builds gearrattle and gearrattle-server if
#      needed (CMake preset "release");
#   2. starts gearrattle-server on 127.0.0.1 (port 50051 if free, else one the kernel
#      picks) with its SQLite cache ($GEARRATTLE_CACHE, else the server's default path);
#   3. runs alpha = 0.5, 0.996, 2 for both damping laws (GSND "nonlinear", GSLD "linear"),
#      every other input at its default, through `gearrattle steady --json`;
#   4. prints a summary table and writes, per case, the steady JSON and one steady orbit
#      as CSV (simulated from the steady state's strobe point, so the CSV starts on the
#      orbit; 1e-5 s samples) under out/;
#   5. stops the server on exit, whatever happens.
#
# A second run answers every steady state from the cache (cache_hit = true).
# Environment: OUT_DIR (default <repo>/out), GEARRATTLE_CACHE (sqlite:PATH, or a PATH),
# SAMPLE_DT (default 1e-5), GEARRATTLE_BUILD_LOCK (default /tmp/gearrattle-build.lock:
# builds take this lock so that they never overlap with other builds on the machine).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir="$repo/build/release"
bin_dir="$build_dir/bin"
out_dir=${OUT_DIR:-"$repo/out"}
sample_dt=${SAMPLE_DT:-1e-5}
lock=${GEARRATTLE_BUILD_LOCK:-/tmp/gearrattle-build.lock}
mkdir -p "$out_dir"

locked() {
  if command -v flock >/dev/null 2>&1; then flock "$lock" "$@"; else "$@"; fi
}

# --- 1. install what is missing, then build --------------------------------------
cd "$repo"
bash "$repo/scripts/install-deps.sh"
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  locked cmake --preset release
fi
# Only what this job runs; ninja makes it a no-op when they are up to date.
locked cmake --build --preset release --target gearrattle gearrattle-server
cli="$bin_dir/gearrattle"

# --- 2. server -----------------------------------------------------------------------
port_in_use() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
if port_in_use 50051; then listen=127.0.0.1:0; else listen=127.0.0.1:50051; fi

server_args=(--listen "$listen")
if [ -n "${GEARRATTLE_CACHE:-}" ]; then
  case "$GEARRATTLE_CACHE" in
    sqlite:* | memory | none) server_args+=(--cache "$GEARRATTLE_CACHE") ;;
    *) server_args+=(--cache "sqlite:$GEARRATTLE_CACHE") ;;
  esac
fi

server_log="$out_dir/server.log"
# shellcheck source=lib/server.sh
source "$repo/scripts/lib/server.sh"
start_gearrattle_server run-main-job "$bin_dir/gearrattle-server" "$server_log" "${server_args[@]}"
address=$server_address
export GEARRATTLE_SERVER=$address
echo "run-main-job: server on $address ($(sed -n 's/.*\] cache \(.*\)/\1/p' "$server_log" | head -n 1))"
"$cli" health >/dev/null

# --- 3./4. the six cases -------------------------------------------------------------
summary_files=()
for damping in nonlinear linear; do
  for alpha in 0.5 0.996 2; do
    name="${damping}_alpha${alpha}"
    json="$out_dir/steady_$name.json"
    "$cli" steady --json --damping "$damping" --load-ratio "$alpha" >"$json"

    # One steady orbit (k periods), started from the strobe point x(nT), v(nT): the
    # forcing has period T, so the run from t = 0 is the steady orbit itself.
    read -r x0 v0 duration < <(python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))
print(repr(s["strobe_x_m"]), repr(s["strobe_v_m_s"]),
      repr(s["multiplicity"] * s["resolved"]["period_s"]))' "$json")
    "$cli" simulate --damping "$damping" --load-ratio "$alpha" --x0-m "$x0" --v0 "$v0" \
      --t-end "$duration" --sample-dt "$sample_dt" \
      --output "$out_dir/orbit_$name.csv" --events "$out_dir/events_$name.csv" 2>/dev/null
    summary_files+=("$json")
  done
done

python3 - "${summary_files[@]}" <<'PY'
import csv, json, os, sys
header = ("damping", "alpha", "status", "x_max_m", "x_min_m", "a_max_m_s2", "a_min_m_s2",
          "entries", "cache_hit", "orbit_csv_closure_m")
rows = []
for path in sys.argv[1:]:
    s = json.load(open(path))
    orbit = path.replace("steady_", "orbit_").replace(".json", ".csv")
    with open(orbit) as f:
        samples = list(csv.reader(f))[1:]
    # |x(end) - x(0)| of the CSV: ~0 when the simulated period is the steady orbit.
    closure = abs(float(samples[-1][1]) - float(samples[0][1]))
    rows.append((s["params"]["damping"], f'{s["params"]["load_ratio"]:g}', s["status"],
                 f'{s["x_max_m"]:.6e}', f'{s["x_min_m"]:.6e}', f'{s["a_max_m_s2"]:.6g}',
                 f'{s["a_min_m_s2"]:.6g}', f'{s["entries_driving"]}/{s["entries_driven"]}',
                 str(s["cache_hit"]).lower(), f"{closure:.1e}"))
widths = [max(len(r[i]) for r in rows + [header]) for i in range(len(header))]
for row in [header, tuple("-" * w for w in widths)] + rows:
    print("  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
PY
echo "run-main-job: steady JSON, orbit and event CSVs in $out_dir"
