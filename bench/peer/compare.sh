#!/usr/bin/env bash
# Side-by-side comparison of gearrattle-paper-cases (C++, exact piecewise solver) and its
# scipy peer (bench/peer/scipy_peer.py): both tables, a per-case agreement line, and the
# wall time and peak memory of the two whole processes.
#
# Usage, from anywhere after `cmake --build --preset release`:
#   bash bench/peer/compare.sh
# Environment: PEER_PYTHON (default /usr/bin/python3, Debian's, which has scipy),
#              BUILD_DIR (default build/release).
# Each program runs once, under GNU time; the tables, the agreement and the timings all
# come from that one run. Exit status 1 if a status or an entry count differs.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$repo_root"

build_dir="${BUILD_DIR:-build/release}"
cpp_bin="$build_dir/bin/gearrattle-paper-cases"
peer_py="${PEER_PYTHON:-/usr/bin/python3}"
gnu_time=/usr/bin/time

if [[ ! -x "$cpp_bin" ]]; then
  echo "compare.sh: $cpp_bin not found; build it first: cmake --preset release &&" \
       "cmake --build --preset release" >&2
  exit 2
fi
if ! "$peer_py" -c 'import scipy, numpy' 2>/dev/null; then
  echo "compare.sh: $peer_py cannot import scipy and numpy (apt-get install" \
       "python3-scipy, or set PEER_PYTHON)" >&2
  exit 2
fi
if ! "$gnu_time" -v true >/dev/null 2>&1; then
  echo "compare.sh: GNU time not found at $gnu_time (apt-get install time)" >&2
  exit 2
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

now_ns() { date +%s%N; }

# run NAME CMD...: runs CMD once under GNU time; stdout to $tmp/NAME.out, GNU time's
# report to $tmp/NAME.time, high-resolution wall nanoseconds to $tmp/NAME.ns.
run() {
  local name="$1"; shift
  local t0 t1
  t0="$(now_ns)"
  if ! "$gnu_time" -v -o "$tmp/$name.time" "$@" >"$tmp/$name.out" 2>"$tmp/$name.err"; then
    echo "compare.sh: $name failed:" >&2
    cat "$tmp/$name.err" "$tmp/$name.time" >&2
    exit 2
  fi
  t1="$(now_ns)"
  echo $((t1 - t0)) >"$tmp/$name.ns"
}

run cpp "$cpp_bin"
run peer "$peer_py" bench/peer/scipy_peer.py --json-out "$tmp/peer.json"

echo "== C++: $cpp_bin"
cat "$tmp/cpp.out"
echo
echo "== peer: $peer_py bench/peer/scipy_peer.py (solve_ivp DOP853)"
cat "$tmp/peer.out"
echo

"$peer_py" - "$tmp" <<'PY'
import json, re, sys

tmp = sys.argv[1]
B = 50e-6  # half backlash of the paper cases, m

cpp = {}
with open(f"{tmp}/cpp.out") as f:
    next(f)  # header
    for line in f:
        c = line.split()
        if len(c) != 11:
            continue
        cpp[(c[0], float(c[1]))] = {
            "status": c[2], "periods": int(c[3]), "k": int(c[4]),
            "x_max_m": float(c[5]), "x_min_m": float(c[6]),
            "a_max_m_s2": float(c[7]), "a_min_m_s2": float(c[8]),
            "entries_driving": int(c[9]), "entries_driven": int(c[10])}
with open(f"{tmp}/peer.json") as f:
    peer = {(r["damping"], round(r["alpha"], 3)): r for r in json.load(f)["cases"]}

def rel(a, b):
    return abs(a - b) / abs(b) if b != 0 else abs(a - b)

print("== agreement (C++ prints x to 7 and a to 6 significant digits: differences below")
print("   about 1e-7 b in x and 5e-6 relative in a are below its print resolution)")
mismatch = 0
for key in sorted(cpp, key=lambda k: (k[0] != "nonlinear", k[1])):
    c, p = cpp[key], peer.get(key)
    if p is None:
        print(f"{key[0]:<9} {key[1]:6.3f}  missing in the peer output")
        mismatch += 1
        continue
    same_status = c["status"] == p["status"]
    same_entries = (c["entries_driving"], c["entries_driven"]) == \
        (p["entries_driving"], p["entries_driven"])
    dx = max(abs(p["x_max_m"] - c["x_max_m"]), abs(p["x_min_m"] - c["x_min_m"])) / B
    da = max(rel(p["a_max_m_s2"], c["a_max_m_s2"]), rel(p["a_min_m_s2"], c["a_min_m_s2"]))
    if not (same_status and same_entries):
        mismatch += 1
    print(f"{key[0]:<9} {key[1]:6.3f}  status {'same' if same_status else 'DIFFERENT'}"
          f"  entries {'same' if same_entries else 'DIFFERENT'}"
          f" ({c['entries_driving']}/{c['entries_driven']} vs"
          f" {p['entries_driving']}/{p['entries_driven']})"
          f"  max|dx|/b {dx:.1e}  max|da|/|a| {da:.1e}")
print("verdict:", "statuses and entry counts all agree" if mismatch == 0
      else f"{mismatch} case(s) differ in status or entries")
open(f"{tmp}/mismatch", "w").write(str(mismatch))
PY
echo

# GNU time: "Elapsed (wall clock) time (h:mm:ss or m:ss): 0:01.23", RSS in kbytes.
rss_kb() { sed -n 's/.*Maximum resident set size (kbytes): *//p' "$1"; }
cpu_s() {
  awk -F': *' '/User time \(seconds\)/ {u = $2} /System time \(seconds\)/ {s = $2}
               END {printf "%.2f", u + s}' "$1"
}
cpp_ns="$(cat "$tmp/cpp.ns")"; peer_ns="$(cat "$tmp/peer.ns")"
cpp_rss="$(rss_kb "$tmp/cpp.time")"; peer_rss="$(rss_kb "$tmp/peer.time")"
echo "== whole-process cost (one run each; wall from date +%N around /usr/bin/time -v,"
echo "   CPU = user + sys and max RSS from /usr/bin/time -v)"
awk -v cn="$cpp_ns" -v pn="$peer_ns" -v cr="$cpp_rss" -v pr="$peer_rss" \
    -v cc="$(cpu_s "$tmp/cpp.time")" -v pc="$(cpu_s "$tmp/peer.time")" 'BEGIN {
  printf "%-8s %12s %10s %14s\n", "", "wall_s", "cpu_s", "max_rss_MiB"
  printf "%-8s %12.4f %10.2f %14.1f\n", "C++", cn / 1e9, cc, cr / 1024
  printf "%-8s %12.4f %10.2f %14.1f\n", "peer", pn / 1e9, pc, pr / 1024
  printf "%-8s %12.0fx %9s %13.1fx\n", "peer/C++", pn / cn, "", pr / cr
}'

[[ "$(cat "$tmp/mismatch")" == 0 ]]
