#!/usr/bin/env bash
# The Python client (clients/python/detect.py) against a live graspkit serve on loopback, on the
# box demo's scene: it must print the box as one object, planned (status ok, joints).
# Usage: python_client_test.sh GRASPKIT CLIENT_DIR STUBS_DIR. Exit 77 (skipped) without Debian's
# python3 grpc, protobuf and opencv modules or the shipped model.
set -euo pipefail
graspkit=$1 client=$2 stubs=$3
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" -c "import grpc, google.protobuf, cv2" 2>/dev/null || { echo "skip: python3-grpcio, python3-protobuf or python3-opencv missing"; exit 77; }
model="$(dirname "$0")/../../models/default.pt"
[ -f "$model" ] || { echo "skip: no shipped model"; exit 77; }
dir=$(mktemp -d)
server=""
cleanup() { [ -n "$server" ] && kill -9 "$server" 2>/dev/null; rm -rf "$dir"; }
trap cleanup EXIT
"$graspkit" demo --box -o "$dir/demo" >/dev/null
"$graspkit" serve --listen 127.0.0.1:0 --model "$model" 2>"$dir/server.log" &
server=$!
for _ in $(seq 1 240); do
  grep -q "port [0-9]" "$dir/server.log" && break
  kill -0 "$server" 2>/dev/null || { cat "$dir/server.log"; exit 1; }
  sleep 0.5
done
port=$(grep -o "port [0-9]*" "$dir/server.log" | head -1 | cut -d' ' -f2)
[ -n "$port" ] || { echo "the server did not start"; cat "$dir/server.log"; exit 1; }
out=$("$py" "$client/detect.py" "$dir/demo/r.png" --depth "$dir/demo/d.tiff" --camera "$dir/demo/camera.json" \
      --hand-eye "$dir/demo/X_BC.json" --robot ur5 --server "127.0.0.1:$port" --stubs "$stubs")
echo "$out"
echo "$out" | grep -q "^object [0-9]*: ok" || { echo "FAIL: no planned object"; exit 1; }
echo "$out" | grep -q "joints (deg)" || { echo "FAIL: no joints"; exit 1; }
# A bad request is the server's INVALID_ARGUMENT, one line, exit 1.
printf 'not an image' >"$dir/bad.png"
if err=$("$py" "$client/detect.py" "$dir/bad.png" --server "127.0.0.1:$port" --stubs "$stubs" 2>&1); then
  echo "FAIL: a bad image was accepted"; exit 1
fi
echo "$err" | grep -q "INVALID_ARGUMENT: rgb.encoded" || { echo "FAIL: $err"; exit 1; }
kill -TERM "$server"
wait "$server" && code=0 || code=$?
server=""
[ "$code" -eq 0 ] || { echo "FAIL: serve exited $code after SIGTERM"; cat "$dir/server.log"; exit 1; }
grep -q "Detect OK" "$dir/server.log" || { echo "FAIL: no request line"; cat "$dir/server.log"; exit 1; }
echo "python client: ok"
