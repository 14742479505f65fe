#!/usr/bin/env bash
# Writes the fuzzers' seed corpora, one folder per target, from the built graspkit itself: the
# camera and hand-eye files of `graspkit demo --box -o`, labels and a prediction file of a synthetic
# Cornell folder, the configurations of `train --print-config`, the fold files and a tiny
# checkpoint of a two-fold run of a tiny detector, and graspkit serve's DetectRequest messages
# (encoded here by hand, field by field, from the .proto). Nothing is copied from a data set.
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
for t in cornell_labels rotated_iou json_intrinsics json_hand_eye json_grasps model_config fold_file checkpoint \
         serve_request; do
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

# graspkit serve's requests (fuzz/serve_request_fuzz.cpp): a first byte, even for a DetectRequest
# (proto/graspkit/v1/grasp_service.proto, wire format written here), odd for image bytes whose
# header alone is read. Small images: the target's limits are 256 px a side.
python3 - "$OUT/serve_request" <<'PY'
import struct, sys, zlib
out = sys.argv[1]
def varint(n):
    b = b""
    while True:
        c = n & 0x7F; n >>= 7
        if n: b += bytes([c | 0x80])
        else: return b + bytes([c])
def key(f, w): return varint(f << 3 | w)
def u(f, n): return key(f, 0) + varint(n)
def d(f, x): return key(f, 1) + struct.pack("<d", x)
def m(f, body): return key(f, 2) + varint(len(body)) + body
def chunk(t, data): return struct.pack(">I", len(data)) + t + data + struct.pack(">I", zlib.crc32(t + data))
def png(w, h, depth16=False, claim=None):
    cw, ch = claim or (w, h)
    ihdr = struct.pack(">IIBBBBB", cw, ch, 16 if depth16 else 8, 0 if depth16 else 2, 0, 0, 0)
    row = (b"\x00" + (b"\x03\xe8" * w if depth16 else bytes([90, 120, 150]) * w))
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(row * h)) + chunk(b"IEND", b"")
def raw_rgb(w, h): return m(2, u(1, w) + u(2, h) + m(3, bytes([90, 120, 150]) * (w * h)))
def raw_depth(w, h, z=0.7): return m(1, u(1, w) + u(2, h) + m(3, struct.pack("<f", z) * (w * h)))
def camera(w, h): return d(1, 20.0) + d(2, 20.0) + d(3, w / 2) + d(4, h / 2) + u(5, w) + u(6, h)
def pose(x, y, z, qw=1.0): return m(1, d(1, x) + d(2, y) + d(3, z)) + m(2, d(1, qw))
arm = u(1, 1) + d(2, 0.15) + m(3, b"".join(struct.pack("<d", q) for q in (0, -1.57, 1.57, -1.57, -1.57, 0)))
jpeg = (b"\xff\xd8" + b"\xff\xe0" + struct.pack(">H", 16) + b"JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00" +
        b"\xff\xc0" + struct.pack(">HBHHB", 17, 8, 12, 16, 3) + b"\x01\x11\x00\x02\x11\x01\x03\x11\x01" + b"\xff\xd9")
seeds = {
    "raw_rgb": m(1, raw_rgb(16, 12)),
    "raw_rgbd_arm": m(1, raw_rgb(16, 12)) + m(2, raw_depth(16, 12)) + m(3, camera(16, 12)) + m(4, pose(0.5, 0, 0.8)) +
                    m(5, arm) + m(7, u(1, 2) + u(3, 2) + u(4, 3)),
    "png_rgb_png16_depth": m(1, m(1, png(16, 12))) + m(2, m(2, m(1, png(16, 12, True)) + d(2, 0.001))) +
                           m(3, camera(16, 12)) + m(6, m(1, png(16, 12))) + m(7, u(2, 1)),
    "sizes_differ": m(1, raw_rgb(16, 12)) + m(2, raw_depth(8, 6)),
    "bomb": m(1, m(1, png(4, 4, claim=(100000, 100000)))),
    "jpeg_header": m(1, m(1, jpeg)),
    "nan_camera": m(1, raw_rgb(4, 4)) + m(3, d(1, float("nan")) + d(2, 1.0)),
}
for name, body in seeds.items():
    open(out + "/" + name, "wb").write(b"\x00" + body)
for name, body in {"png": png(8, 8), "png16": png(8, 8, True), "png_bomb": png(2, 2, claim=(100000, 100000)),
                   "jpeg": jpeg}.items():
    open(out + "/header_" + name, "wb").write(b"\x01" + body)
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
