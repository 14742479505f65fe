#!/usr/bin/env bash
# graspkit serve's measurements for issue 29 (docs/experiments/2026-12-25-serve-load.md), the
# server in its own process (graspkit-lab bench serve --process):
#
#   bench/serve_load.sh ratio BUILD_DIR [ROUNDS]
#     `bench detect` and `bench serve` on the same seeded 640x480 image, interleaved: per round,
#     bench detect (2 threads), 1 worker x 2 threads at 2 clients, 2 workers x 1 thread at
#     4 clients. Meant for an idle machine: with PAUSE_PID set (a process to pause, e.g. a
#     training run), it is sent SIGSTOP for the run and SIGCONT on any exit.
#   bench/serve_load.sh rss BUILD_DIR [REQUESTS] [WARMUP]
#     The service's own memory over REQUESTS calls (default 10000) after WARMUP (1000): a tiny
#     detector trained here for one epoch on a synthetic 64x48 folder, the 64x48 image, one worker
#     and one thread, 4 clients. It measures the service's memory, not the shipped model's.
# Each command is printed before it runs; JSON results are written to OUT (default: a temporary
# folder that is printed).
set -euo pipefail
die() { echo "serve_load.sh: $*" >&2; exit 2; }
[ $# -ge 2 ] || die "usage: bench/serve_load.sh ratio|rss BUILD_DIR [...]"
mode=$1 build=$2
shift 2
L=$build/apps/graspkit-lab/graspkit-lab G=$build/apps/graspkit/graspkit
[ -x "$L" ] && [ -x "$G" ] || die "no graspkit and graspkit-lab in $build/apps"
export OMP_WAIT_POLICY=PASSIVE
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
echo "results in $out"
run() {  # NAME COMMAND...: prints the command, its JSON to $out/NAME.json, a summary line
  local name=$1
  shift
  echo "+ $* --json"
  "$@" --json > "$out/$name.json"
  python3 - "$out/$name.json" "$name" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
name = sys.argv[2]
if "detect_ms" in j:
    print(f"  {name}: detect median {j['detect_ms']['median']:.1f} ms = {1000 / j['detect_ms']['median']:.2f}/s")
else:
    g = 100 * (j["rss_after_mb"] - j["rss_before_mb"]) / j["rss_before_mb"]
    print(f"  {name}: {j['throughput_rps']:.2f}/s p50 {j['p50_ms']:.1f} p95 {j['p95_ms']:.1f} p99 {j['p99_ms']:.1f} ms "
          f"{j['by_status']} RSS {j['rss_start_mb']:.1f} start, {j['rss_before_mb']:.1f} warm -> {j['rss_after_mb']:.1f} MiB "
          f"({g:+.2f} %) exit {j['server_exit']}")
PY
}

case "$mode" in
  ratio)
    rounds=${1:-2}
    if [ -n "${PAUSE_PID:-}" ]; then
      trap 'kill -CONT "$PAUSE_PID" 2>/dev/null || true' EXIT INT TERM
      kill -STOP "$PAUSE_PID"
      echo "paused $PAUSE_PID"
    fi
    date -u +%T; uptime
    for r in $(seq "$rounds"); do
      run "detect-$r" "$L" bench detect --iterations 30 --threads 2
      run "serve-1x2-$r" "$L" bench serve --process --workers 1 --threads 2 --clients 2 --requests 60 --warmup 6
      run "serve-2x1-$r" "$L" bench serve --process --workers 2 --threads 1 --clients 4 --requests 60 --warmup 8
    done
    run "detect-end" "$L" bench detect --iterations 30 --threads 2
    date -u +%T; uptime
    ;;
  rss)
    requests=${1:-10000} warmup=${2:-1000}
    data=$out/tiny-data
    mkdir -p "$data"
    python3 - "$data" <<'PY'
import struct, sys, zlib
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
w, h = 64, 48
rows = b"".join(b"\x00" + b"".join(bytes(((x * 4) % 256, (y * 5) % 256, 150)) for x in range(w)) for y in range(h))
png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
       chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
for i in range(100, 104):
    open(f"{sys.argv[1]}/pcd{i:04d}r.png", "wb").write(png)
    open(f"{sys.argv[1]}/pcd{i:04d}cpos.txt", "w").write("10 20\n30 20\n30 26\n10 26\n40 10\n40 30\n44 30\n44 10\n")
PY
    echo "+ $L train --data $data -o $out/tiny.pt --epochs 1 --width 0.125 --channels 16 --head-hidden 16 --input 64x64 --batch 2 --threads 1 --seed 3 -q"
    "$L" train --data "$data" -o "$out/tiny.pt" --epochs 1 --width 0.125 --channels 16 --head-hidden 16 --input 64x64 \
      --batch 2 --threads 1 --seed 3 -q > /dev/null
    date -u +%T; uptime
    run "rss-$requests" "$L" bench serve --process --model "$out/tiny.pt" --image "$data/pcd0100r.png" --workers 1 \
      --threads 1 --clients 4 --requests "$requests" --warmup "$warmup"
    date -u +%T
    ;;
  *) die "unknown mode $mode (ratio or rss)" ;;
esac
