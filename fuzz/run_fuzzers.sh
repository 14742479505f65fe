#!/usr/bin/env bash
# Runs every fuzz target of a GRASPKIT_BUILD_FUZZ build for SECONDS each (libFuzzer's
# -max_total_time), first replaying fuzz/regressions/<target>/ (inputs that once failed), and
# prints execs and crashes per target. Exit status 1 when any target found something.
#
#   fuzz/run_fuzzers.sh BUILD_DIR SEED_CORPUS SECONDS [TARGET...]
# The growing corpus is kept in BUILD_DIR/corpus-work/<target> (the seeds are left as they are);
# findings go to BUILD_DIR/findings/<target>-crash-*. FUZZ_WRAP (e.g. "flock /tmp/x.lock") is put
# in front of every fuzzer command.
set -uo pipefail
if [[ $# -lt 3 ]]; then
  echo "usage: $0 BUILD_DIR SEED_CORPUS SECONDS [TARGET...]" >&2
  exit 2
fi
BUILD=$1 SEEDS=$2 SECONDS_EACH=$3
shift 3
HERE=$(cd "$(dirname "$0")" && pwd)
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
  for bin in "$BUILD"/fuzz/fuzz_*; do [[ -x $bin ]] && targets+=("$(basename "$bin" | sed 's/^fuzz_//')"); done
fi
[[ ${#targets[@]} -gt 0 ]] || { echo "$0: no fuzz targets in $BUILD/fuzz (make fuzz builds them with clang)" >&2; exit 2; }
mkdir -p "$BUILD/findings" "$BUILD/logs"
read -r -a wrap <<< "${FUZZ_WRAP:-}"
status=0 total=0
printf '%-16s %12s %8s %8s %s\n' target execs exec/s crashes note
for t in "${targets[@]}"; do
  bin="$BUILD/fuzz/fuzz_$t"
  log="$BUILD/logs/$t.log"
  note=""
  if [[ ! -x $bin ]]; then
    printf '%-16s %12s %8s %8s %s\n' "$t" - - - "not built"
    continue
  fi
  # Each input must finish in 10 s (a hang is a finding); the checkpoint target loads LibTorch.
  opts=(-timeout=10 -rss_limit_mb=4096 -print_final_stats=1)
  [[ $t == checkpoint ]] && opts=(-timeout=30 -rss_limit_mb=6144 -print_final_stats=1)
  regressions=0
  if [[ -d $HERE/regressions/$t ]] && compgen -G "$HERE/regressions/$t/*" > /dev/null; then
    if ! "${wrap[@]}" "$bin" "${opts[@]}" "$HERE/regressions/$t"/* > "$BUILD/logs/$t.regressions.log" 2>&1; then
      regressions=1 note="regression input fails: $BUILD/logs/$t.regressions.log"
    fi
  fi
  work="$BUILD/corpus-work/$t"
  mkdir -p "$work"
  before=$(ls "$BUILD/findings" | grep -c "^$t-" || true)
  "${wrap[@]}" "$bin" "${opts[@]}" -max_total_time="$SECONDS_EACH" -artifact_prefix="$BUILD/findings/$t-" \
    "$work" "$SEEDS/$t" > "$log" 2>&1
  rc=$?
  after=$(ls "$BUILD/findings" | grep -c "^$t-" || true)
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$')
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$')
  crashes=$((after - before))
  if [[ $rc -ne 0 ]]; then
    [[ $crashes -eq 0 ]] && crashes=1
    note="${note:+$note; }exit $rc, see $log"
  fi
  [[ $crashes -ne 0 || $regressions -ne 0 ]] && status=1
  total=$((total + ${execs:-0}))
  printf '%-16s %12s %8s %8s %s\n' "$t" "${execs:-?}" "${rate:-?}" "$crashes" "$note"
done
printf '%-16s %12s\n' total "$total"
exit $status
