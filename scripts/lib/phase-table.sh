# Sourced by .ci/run: runs the steps of a CI run as named phases and prints a table of
# their wall times (and ccache's hits and misses in each) when the run ends, also when a
# phase fails or the run is interrupted, so that every landing records where its time
# went.
#
#   phase NAME COMMAND [ARGS...]   runs COMMAND; a failure ends the run (exit status kept)
#   phase_table_file=PATH          also writes the table there (default out/ci-phases.txt)
#
# The table is Markdown, so it can be pasted into docs/operations.md as it is.

phase_names=()
phase_seconds=()
phase_results=()
phase_ccache=()
phase_run_started=$(date +%s)
phase_table_file=${phase_table_file:-out/ci-phases.txt}

# "hits/misses" of ccache since the counters were last read, or "-" without ccache.
phase_ccache_counts() {
  command -v ccache >/dev/null 2>&1 || { echo "- -"; return; }
  ccache --print-stats 2>/dev/null | awk '
    $1 == "direct_cache_hit" || $1 == "preprocessed_cache_hit" { hits += $2 }
    $1 == "cache_miss" { misses += $2 }
    END { print hits + 0, misses + 0 }'
}

phase_running=()

phase_record() {
  local name=$1 begun=$2 before=$3 result=$4 after
  after=$(phase_ccache_counts)
  phase_names+=("$name")
  phase_seconds+=($(($(date +%s) - begun)))
  phase_results+=("$result")
  phase_ccache+=("$(awk -v b="$before" -v a="$after" 'BEGIN {
      split(b, x, " "); split(a, y, " ");
      if (x[1] == "-") { print "-"; exit }
      h = y[1] - x[1]; m = y[2] - x[2];
      if (h + m == 0) print "-"; else printf "%d / %d", h, m }')")
}

phase() {
  local name=$1
  shift
  local begun before status=0
  begun=$(date +%s)
  before=$(phase_ccache_counts)
  echo "ci: ---- $name ($(date -u +%H:%M:%S) UTC)"
  phase_running=("$name" "$begun" "$before")
  "$@" || status=$?
  phase_running=()
  phase_record "$name" "$begun" "$before" \
    "$([ "$status" -eq 0 ] && echo passed || echo "FAILED ($status)")"
  if [ "$status" -ne 0 ]; then
    echo "ci: $name failed with status $status" >&2
    exit "$status"
  fi
}

phase_print_table() {
  local total=$(($(date +%s) - phase_run_started)) i
  {
    echo "| phase | wall time | ccache hits / misses | result |"
    echo "|---|---:|---:|---|"
    for i in "${!phase_names[@]}"; do
      printf '| %s | %d min %02d s | %s | %s |\n' "${phase_names[$i]}" \
        $((phase_seconds[i] / 60)) $((phase_seconds[i] % 60)) "${phase_ccache[$i]}" \
        "${phase_results[$i]}"
    done
    printf '| **total** | **%d min %02d s** | | |\n' $((total / 60)) $((total % 60))
  } >"$phase_table_file.tmp"
  echo
  echo "ci: phases ($(hostname), $(nproc) cores, $(date -u +%Y-%m-%dT%H:%MZ)):"
  cat "$phase_table_file.tmp"
  mv "$phase_table_file.tmp" "$phase_table_file"
}

phase_on_exit() {
  local status=$?
  if [ ${#phase_running[@]} -gt 0 ]; then  # interrupted inside a phase
    phase_record "${phase_running[0]}" "${phase_running[1]}" "${phase_running[2]}" \
      "INTERRUPTED ($status)"
  fi
  mkdir -p "$(dirname "$phase_table_file")"
  phase_print_table
  exit "$status"
}
trap phase_on_exit EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
