#!/usr/bin/env bash
# Writes the fuzzers' seed corpora, one folder per target, from the built graspkit itself: the
# camera and hand-eye files of `graspkit demo --box -o`, labels and a prediction file of a synthetic
# Cornell folder, the configurations of `train --print-config`, the fold files and a tiny
# checkpoint of a two-fold run of a tiny detector. Nothing is copied from a data set.
#
#   fuzz/make_corpus.sh GRASPKIT OUT [GRASPKIT_LAB]   (make fuzz runs it; the CLIs of `make build`;
#   the lab's defaults to graspkit-lab beside graspkit's build folder)
set -euo pipefail
if [[ $# -ne 2 ]]; then
  echo "usage: $0 GRASPKIT OUT" >&2
  exit 2
fi
G=$(realpath "$1")
L=$(realpath "${3:-$(dirname "$G")/../graspkit-lab/graspkit-lab}")
OUT=$2
[[ -x $G ]] || { echo "$0: $G is not an executable graspkit" >&2; exit 2; }
[[ -x $L ]] || { echo "$0: $L is not an executable graspkit-lab" >&2; exit 2; }
mkdir -p "$OUT"
OUT=$(realpath "$OUT")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
for t in cornell_labels rotated_iou json_intrinsics json_hand_eye json_grasps model_config fold_file checkpoint; do
  mkdir -p "$OUT/$t"
done

# camera.json, X_BC.json and r.png of the built-in scene (the reference grasp: no detector needed).
"$G" demo --box --reference -o "$TMP/demo" > /dev/null
cp "$TMP/demo/camera.json" "$OUT/json_intrinsics/camera.json"
cp "$TMP/demo/X_BC.json" "$OUT/json_hand_eye/X_BC.json"
python3 - "$TMP/demo" "$OUT" <<'PY'
import json, struct, sys
demo, out = sys.argv[1], sys.argv[2]
X = json.load(open(demo + "/X_BC.json"))["X_BC"]
json.dump(X, open(out + "/json_hand_eye/bare.json", "w"))  # the bare 4x4 form
cam = json.load(open(demo + "/camera.json"))
json.dump(cam, open(out + "/json_intrinsics/compact.json", "w"), separators=(",", ":"))
# Rotated IoU: two grasps as 10 little-endian doubles (x, y, w, h, theta each).
cases = {
    "same": [100, 80, 40, 20, 0.3, 100, 80, 40, 20, 0.3],
    "crossed": [100, 80, 40, 20, 0.0, 100, 80, 40, 20, 1.5707963],
    "apart": [0, 0, 10, 10, 0.1, 500, 500, 10, 10, -0.2],
    "touching": [0, 0, 10, 10, 0.0, 10, 0, 10, 10, 0.0],
    "degenerate": [5, 5, 0, 10, 0.7, 5, 5, 10, 0, -0.7],
    "inside": [50, 50, 100, 100, 0.25, 50, 50, 1, 1, -1.2],
}
for name, v in cases.items():
    open(out + "/rotated_iou/" + name, "wb").write(struct.pack("<10d", *v))
PY

# A synthetic Cornell folder: the demo image as four samples with the labels of the unit tests'
# fixture (CRLF, a trailing space) and a negative rectangle each.
mkdir -p "$TMP/cornell"
for id in 100 101 102 103; do
  n=$(printf "pcd%04d" "$id")
  cp "$TMP/demo/r.png" "$TMP/cornell/${n}r.png"
  printf '310 230 \r\n330 230\r\n330 250\r\n310 250\r\n300 200\r\n340 200\r\n340 212\r\n300 212\r\n' > "$TMP/cornell/${n}cpos.txt"
  printf '0 0\n5 0\n5 5\n0 5\n' > "$TMP/cornell/${n}cneg.txt"
done
cp "$TMP/cornell/pcd0100cpos.txt" "$OUT/cornell_labels/cpos_crlf.txt"
cp "$TMP/cornell/pcd0100cneg.txt" "$OUT/cornell_labels/cneg.txt"
printf '1.5e2 2.25e2\n\n152 230.5\nNaN NaN\n150 231\n  \n' > "$OUT/cornell_labels/nan_blank.txt"
printf '' > "$OUT/cornell_labels/empty.txt"

# A prediction file ({"pcd0100": [grasps]}) and a bare grasp list.
"$G" dataset to-pred "$TMP/cornell" -o "$OUT/json_grasps/pred.json" > /dev/null
python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
pred = json.load(open(out + "/json_grasps/pred.json"))
first = next(iter(pred.values()))
json.dump(first, open(out + "/json_grasps/list.json", "w"))
g = dict(first[0]); g["score"] = 0.5
json.dump(g, open(out + "/json_grasps/one.json", "w"))
PY

# The model and training configurations, as `train --print-config` prints them.
"$G" train --print-config > "$OUT/model_config/cpu.json"
"$L" train --print-config --preset paper --pyramid fpn > "$OUT/model_config/paper_fpn.json"
python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
j = json.load(open(out + "/model_config/cpu.json"))
for k in j:
    json.dump(j[k], open(out + "/model_config/" + k + ".json", "w"))
PY

# A tiny detector (the CLI tests' size): two folds of one epoch write protocol.json and
# foldK.json, then one epoch of training writes the checkpoint seed.
TINY=(--width 0.125 --channels 16 --head-hidden 16 --input 64x64 --batch 2 --threads 1 --seed 3 --epochs 1)
"$L" eval --data "$TMP/cornell" --folds 2 --work "$TMP/folds" "${TINY[@]}" > /dev/null 2>&1
cp "$TMP/folds/protocol.json" "$OUT/fold_file/protocol.json"
for f in "$TMP"/folds/fold*.json; do cp "$f" "$OUT/fold_file/$(basename "$f")"; done
python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
fold = json.load(open(out + "/fold_file/fold0.json"))
json.dump(fold["per_image"], open(out + "/fold_file/per_image.json", "w"))
PY
"$L" train --data "$TMP/cornell" -o "$OUT/checkpoint/tiny.pt" "${TINY[@]}" -q > /dev/null
echo "seed corpora in $OUT:"
for d in "$OUT"/*/; do printf '  %-16s %3d file(s)\n' "$(basename "$d")" "$(ls "$d" | wc -l)"; done
