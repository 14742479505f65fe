#!/usr/bin/env bash
# Training throughput of the local set-ups, paired in one run (issue 26 item 7):
#   A  one process, 2 threads            graspkit-lab train --threads 2
#   B  two ranks, 1 thread each (Gloo)   torchrun --standalone --nproc_per_node 2 --no_python graspkit-lab train --threads 1
#                                        (or the same environment by hand without torchrun)
#   C  one process, 1 thread, --accumulate 2
# The same recipe (the cpu preset, --batch 4, augmentation on, no monitor) on the first IMAGES
# images of a Cornell folder, the set-ups in turn A B C A B C ..., REPS times. Images per second =
# images trained / the run's own training wall time (`train --json`'s wall_s: loading excluded).
#
#   bench/train_throughput.sh GRASPKIT_LAB DATA_DIR [--reps N] [--images N] [--epochs N] [--json]
set -euo pipefail
die() { echo "train_throughput.sh: $*" >&2; exit 2; }
[ $# -ge 2 ] || die "usage: bench/train_throughput.sh GRASPKIT_LAB DATA_DIR [--reps N] [--images N] [--epochs N] [--json]"
gk=$1 data=$2
shift 2
reps=3 images=16 epochs=5 json=0
while [ $# -gt 0 ]; do
  case "$1" in
    --reps) reps=$2; shift ;;
    --images) images=$2; shift ;;
    --epochs) epochs=$2; shift ;;
    --json) json=1 ;;
    *) die "unknown option: $1" ;;
  esac
  shift
done
[ -x "$gk" ] || die "no graspkit-lab binary at $gk"
[ -d "$data" ] || die "no such data folder: $data"
for v in "$reps" "$images" "$epochs"; do [[ $v =~ ^[1-9][0-9]*$ ]] || die "expected a positive integer, got '$v'"; done
export OMP_WAIT_POLICY=PASSIVE

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/data"
n=0
for f in $(cd "$data" && ls pcd*r.png | head -n "$images"); do
  ln -s "$(cd "$data" && pwd)/$f" "$tmp/data/$f"
  ln -s "$(cd "$data" && pwd)/${f%r.png}cpos.txt" "$tmp/data/"
  n=$((n + 1))
done
[ "$n" -eq "$images" ] || die "$data has $n Cornell images (pcdXXXXr.png), not $images"
recipe=(--data "$tmp/data" --preset cpu --lr 0.02 --batch 4 --epochs "$epochs" --seed 0 --monitor-every 1000
  --checkpoint-every 0 --json -q)

launch=()
if command -v torchrun >/dev/null; then launch=(torchrun --standalone --nproc_per_node 2 --redirects 2 --tee 2 --no_python); fi

run() {  # NAME: one run of a set-up; prints its wall_s
  local name=$1 out=$tmp/$1.pt
  rm -f "$out"
  case "$name" in
    A) "$gk" train "${recipe[@]}" -o "$out" --threads 2 >"$tmp/r.json" 2>"$tmp/r.err" ;;
    B)
      if [ ${#launch[@]} -gt 0 ]; then
        OMP_NUM_THREADS=1 "${launch[@]}" "$gk" train "${recipe[@]}" -o "$out" --threads 1 >"$tmp/r.json" 2>"$tmp/r.err"
      else
        local port=$((20000 + RANDOM % 20000))
        RANK=1 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=$port "$gk" train "${recipe[@]}" -o "$out" --threads 1 \
          >/dev/null 2>"$tmp/r1.err" &
        RANK=0 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=$port "$gk" train "${recipe[@]}" -o "$out" --threads 1 \
          >"$tmp/r.json" 2>"$tmp/r.err"
        wait
      fi ;;
    C) "$gk" train "${recipe[@]}" -o "$out" --threads 1 --accumulate 2 >"$tmp/r.json" 2>"$tmp/r.err" ;;
  esac || die "set-up $name failed: $(tail -n 1 "$tmp/r.err")"
  sed -n 's/^  "wall_s": *\([0-9.eE+-]*\),\{0,1\}$/\1/p' "$tmp/r.json" | head -n 1
}

declare -A walls
trained=$((epochs * (images / 4) * 4))
for ((r = 1; r <= reps; r++)); do
  for s in A B C; do
    w=$(run $s)
    [ -n "$w" ] || die "set-up $s printed no wall_s"
    walls[$s]="${walls[$s]:-} $w"
  done
done

label() { case $1 in A) echo "1 process x 2 threads" ;; B) echo "2 ranks x 1 thread (Gloo, loopback)" ;; C) echo "1 process x 1 thread, --accumulate 2" ;; esac; }
median() { tr ' ' '\n' | grep . | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2) }'; }
if [ "$json" = 1 ]; then
  printf '{"images_per_run": %d, "reps": %d, "launcher": "%s", "setups": {' "$trained" "$reps" "${launch[0]:-by hand}"
  sep=""
  for s in A B C; do
    m=$(echo "${walls[$s]}" | median)
    printf '%s"%s": {"label": "%s", "wall_s": [%s], "images_per_s_median": %.3f}' "$sep" "$s" "$(label $s)" \
      "$(echo "${walls[$s]}" | xargs | tr ' ' ',')" "$(awk -v n="$trained" -v w="$m" 'BEGIN { print n / w }')"
    sep=", "
  done
  printf '}, "ratio_B_over_A": %.3f}\n' "$(awk -v a="$(echo "${walls[A]}" | median)" -v b="$(echo "${walls[B]}" | median)" 'BEGIN { print a / b }')"
else
  printf '%-40s %-28s %s\n' "set-up" "wall s (each rep)" "images/s (median)"
  for s in A B C; do
    m=$(echo "${walls[$s]}" | median)
    printf '%-40s %-28s %.2f\n' "$(label $s)" "$(echo "${walls[$s]}" | xargs)" "$(awk -v n="$trained" -v w="$m" 'BEGIN { print n / w }')"
  done
  echo "($trained images a run; throughput B / A = $(awk -v a="$(echo "${walls[A]}" | median)" -v b="$(echo "${walls[B]}" | median)" 'BEGIN { printf "%.2f", a / b }'))"
fi
