# Shared by the benchmark scripts (sourced): the executable's check and the idle-machine warning.
# usage: bench_preamble RISER   (exits 2 if RISER is not executable; warns if the load is >= 1)
bench_preamble() {
  [ -x "$1" ] || { echo "riser executable not found: $1 (build first)" >&2; exit 2; }
  local load
  load=$(cut -d' ' -f1 /proc/loadavg)
  if awk "BEGIN{exit !($load >= 1.0)}"; then
    echo "warning: load average $load >= 1: the figures will be pessimistic" >&2
  fi
}
