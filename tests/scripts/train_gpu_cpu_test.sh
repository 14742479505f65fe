#!/usr/bin/env bash
# scripts/train-gpu.sh's train step on CPU with the tiny network (issue 16 item 5): the command the
# GPU machine runs, here in seconds, on a synthetic Cornell folder this test writes; then its
# dry run and its one-line errors. No shared data, no GPU. Exit 77: skipped (ctest SKIP_RETURN_CODE).
#   train_gpu_cpu_test.sh SCRIPT GRASPKIT
set -euo pipefail
script=$1
gk=$2
[ -x "$gk" ] || { echo "SKIP: no graspkit binary at $gk"; exit 77; }
"$gk" train --print-config 2>/dev/null | grep -q '"model"' || { echo "SKIP: graspkit is built without the nets layer"; exit 77; }
command -v base64 >/dev/null || { echo "SKIP: base64 not found"; exit 77; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Six 64x48 samples (tests/test_util.h's WriteSample, with a blue block on a brown table so that
# the colour pseudo-masks find an object): the same PNG, two positive rectangles with CRLF.
png='iVBORw0KGgoAAAANSUhEUgAAAEAAAAAwCAIAAAAuKetIAAAAUUlEQVR42u3YQQ0AIAwAsclBBEqmBCVoQhYqyDLS5Az0e7FXti4AAAAAAJ4AxjwlAQAAAAAAAAAAAAAAAAAAAADUApw5AAAAAAAAAAAAgO8BF2Ez/+Kxej6pAAAAAElFTkSuQmCC'
mkdir "$tmp/data"
for id in 0100 0101 0102 0103 0104 0105; do
  printf '%s' "$png" | base64 -d >"$tmp/data/pcd${id}r.png"
  printf '10 20 \r\n30 20\r\n30 26\r\n10 26\r\n40 10\r\n40 30\r\n44 30\r\n44 10\r\n' >"$tmp/data/pcd${id}cpos.txt"
done
common=(--device cpu --tiny --data "$tmp/data" --graspkit "$gk")

# 1. The tiny run writes the exported model, the CSV log, the plot and the JSON result, and says
#    what it held out.
bash "$script" train "${common[@]}" --out "$tmp/out" --work "$tmp/work" >"$tmp/stdout" 2>"$tmp/stderr" ||
  { cat "$tmp/stdout" "$tmp/stderr"; fail "the tiny run failed"; }
for f in model.pt train.csv train.png result.json train.log; do
  [ -s "$tmp/out/$f" ] || fail "no $f in the output folder"
done
grep -q '"finished": true' "$tmp/out/result.json" || fail "result.json does not say finished: $(cat "$tmp/out/result.json")"
grep -q '"monitor_set": "val"' "$tmp/out/result.json" || fail "nothing was held out: $(cat "$tmp/out/result.json")"
[ "$(grep -c . "$tmp/out/train.csv")" -eq 2 ] || fail "train.csv should hold a header and one epoch"

# 2. --dry-run prints the graspkit command and writes nothing.
dry=$(bash "$script" train "${common[@]}" --out "$tmp/dry" --work "$tmp/work2" --dry-run) || fail "--dry-run failed"
grep -q -- "$gk train --data $tmp/data --preset cpu --width 0.125" <<<"$dry" || fail "--dry-run did not print the train command: $dry"
grep -q -- "--epochs 1 " <<<"$dry" || fail "--dry-run: --tiny should train one epoch: $dry"
if [ -e "$tmp/dry" ] || [ -e "$tmp/work2" ]; then fail "--dry-run wrote files"; fi

# 3. Clear one-line errors, before any work.
expect_error() {  # WANT ARGS...: fails with exactly one line on stderr, containing WANT
  local want=$1 err
  shift
  if err=$(env -u OUT bash "$script" "$@" 2>&1 >/dev/null); then fail "expected a failure: $*"; fi
  [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "more than one line for $*: $err"
  grep -qF -- "$want" <<<"$err" || fail "'$want' not in: $err"
}
expect_error "train-gpu.sh: train: no such data folder: $tmp/none" \
  train --device cpu --tiny --data "$tmp/none" --out "$tmp/o" --graspkit "$gk"
expect_error "train-gpu.sh: train: $tmp/out has no Cornell images" \
  train --device cpu --tiny --data "$tmp/out" --out "$tmp/o" --graspkit "$gk"
expect_error "train-gpu.sh: train: no graspkit binary at $tmp/none" \
  train --device cpu --tiny --data "$tmp/data" --out "$tmp/o" --graspkit "$tmp/none"
expect_error "train-gpu.sh: train: --out DIR is required" \
  train --device cpu --tiny --data "$tmp/data" --graspkit "$gk" </dev/null
mkdir "$tmp/nodebs"
expect_error "train-gpu.sh: build: no .deb files in $tmp/nodebs" build --debs "$tmp/nodebs"
expect_error "train-gpu.sh: unknown option: --bogus" train --bogus
expect_error "train-gpu.sh: --preset: expected paper, wide or cpu, got huge" train --preset huge
expect_error "train-gpu.sh: --gpus: expected a positive integer, got '0'" \
  train --device cpu --tiny --data "$tmp/data" --out "$tmp/o" --graspkit "$gk" --gpus 0
[ ! -e "$tmp/o" ] || fail "a failed command wrote its output folder"

# 4. --gpus 2 launches two ranks through torchrun (Gloo on CPU here, NCCL on the GPU machine).
if command -v torchrun >/dev/null; then
  bash "$script" train "${common[@]}" --gpus 2 --out "$tmp/dp" --work "$tmp/work3" >"$tmp/stdout" 2>"$tmp/stderr" ||
    { cat "$tmp/stdout" "$tmp/stderr"; fail "the tiny two-rank run failed"; }
  grep -q '"finished": true' "$tmp/dp/result.json" || fail "two ranks: result.json does not say finished"
  [ -s "$tmp/dp/model.pt" ] || fail "two ranks: no model.pt"
  grep -q "torchrun --standalone --nproc_per_node 2" "$tmp/dp/train.log" || fail "two ranks: not launched by torchrun"
else
  echo "note: torchrun not installed (python3-torch): the --gpus 2 run is not tested"
fi
echo "PASS"
