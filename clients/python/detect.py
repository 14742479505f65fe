#!/usr/bin/env python3
"""Ask a `graspkit serve` for a grasp per object in one image and print the objects.

    detect.py RGB [--depth D [--depth-scale S] --camera K.json --hand-eye X_BC.json [--robot ur5]]
              [--server 127.0.0.1:50051] [--token-file F] [--tls-ca CERT.pem] [--json]

RGB is sent as its PNG or JPEG bytes. Depth: a 16-bit PNG is sent as it is with --depth-scale
(metres per unit); a float32 TIFF in metres is decoded here (python3-opencv) and sent as raw
float32. camera.json and X_BC.json are graspkit's own files (README, Conventions).

The stubs come from the build (<build>/clients/python, made by protoc and grpc_python_plugin);
--stubs or $GRASPKIT_PY_STUBS points elsewhere.
"""
import argparse
import json
import math
import os
import sys


def parse_args():
    p = argparse.ArgumentParser(description="Detect grasps with a graspkit serve")
    p.add_argument("rgb")
    p.add_argument("--depth")
    p.add_argument("--depth-scale", type=float, default=0.0)
    p.add_argument("--camera")
    p.add_argument("--hand-eye")
    p.add_argument("--robot", choices=["ur5", "ur5e"])
    p.add_argument("--server", default="127.0.0.1:50051")
    p.add_argument("--token-file")
    p.add_argument("--tls-ca")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds")
    p.add_argument("--json", action="store_true")
    here = os.path.dirname(os.path.abspath(__file__))
    default_stubs = os.environ.get("GRASPKIT_PY_STUBS", os.path.join(here, "..", "..", "build", "clients", "python"))
    p.add_argument("--stubs", default=default_stubs)
    return p.parse_args()


def quaternion(R):
    """Rotation matrix (3x3 nested lists) to (w, x, y, z), Shepperd's method."""
    t = R[0][0] + R[1][1] + R[2][2]
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        return (0.25 * s, (R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s)
    i = max(range(3), key=lambda k: R[k][k])
    j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(1.0 + R[i][i] - R[j][j] - R[k][k]) * 2
    q = [0.0] * 4
    q[0] = (R[k][j] - R[j][k]) / s
    q[i + 1] = 0.25 * s
    q[j + 1] = (R[j][i] + R[i][j]) / s
    q[k + 1] = (R[k][i] + R[i][k]) / s
    return tuple(q)


def build_request(pb, a):
    req = pb.DetectRequest()
    with open(a.rgb, "rb") as f:
        req.rgb.encoded = f.read()
    if a.depth:
        if not (a.camera and a.hand_eye):
            sys.exit("detect.py: error: --depth needs --camera and --hand-eye")
        with open(a.depth, "rb") as f:
            data = f.read()
        if data[:8] == b"\x89PNG\r\n\x1a\n":
            req.depth.png16.png = data
            req.depth.png16.scale_m = a.depth_scale
        else:
            try:
                import cv2
            except ImportError:
                sys.exit("detect.py: error: a float32 TIFF depth needs python3-opencv (or give a 16-bit PNG)")
            d = cv2.imread(a.depth, cv2.IMREAD_UNCHANGED)
            if d is None or d.dtype.name != "float32" or d.ndim != 2:
                sys.exit("detect.py: error: %s: expected a single-channel float32 depth image" % a.depth)
            req.depth.raw_float32.width = d.shape[1]
            req.depth.raw_float32.height = d.shape[0]
            req.depth.raw_float32.data = d.astype("<f4").tobytes()
        with open(a.camera) as f:
            k = json.load(f)
        req.camera.fx, req.camera.fy, req.camera.cx, req.camera.cy = k["fx"], k["fy"], k["cx"], k["cy"]
        req.camera.width, req.camera.height = k["width"], k["height"]
        req.camera.distortion.extend(k.get("distortion", []))
        with open(a.hand_eye) as f:
            X = json.load(f)["X_BC"]
        req.X_BC.position_m.x, req.X_BC.position_m.y, req.X_BC.position_m.z = X[0][3], X[1][3], X[2][3]
        q = quaternion([row[:3] for row in X[:3]])
        o = req.X_BC.orientation
        o.w, o.x, o.y, o.z = q
    if a.robot:
        req.arm.robot = pb.ROBOT_UR5E if a.robot == "ur5e" else pb.ROBOT_UR5
    return req


def main():
    a = parse_args()
    sys.path.insert(0, os.path.abspath(a.stubs))
    try:
        import grpc
        from graspkit.v1 import grasp_service_pb2 as pb
        from graspkit.v1 import grasp_service_pb2_grpc as rpc
    except ImportError as e:
        sys.exit("detect.py: error: %s (python3-grpcio, python3-protobuf, and the stubs in --stubs %s)" % (e, a.stubs))
    from google.protobuf import json_format

    if a.tls_ca:
        with open(a.tls_ca, "rb") as f:
            channel = grpc.secure_channel(a.server, grpc.ssl_channel_credentials(root_certificates=f.read()))
    else:
        channel = grpc.insecure_channel(a.server)
    metadata = []
    if a.token_file:
        with open(a.token_file) as f:
            metadata.append(("authorization", "Bearer " + f.read().strip()))
    stub = rpc.GraspServiceStub(channel)
    try:
        r = stub.Detect(build_request(pb, a), timeout=a.timeout, metadata=metadata)
    except grpc.RpcError as e:
        sys.exit("detect.py: error: %s: %s: %s" % (a.server, e.code().name, e.details()))
    if a.json:
        print(json_format.MessageToJson(r, preserving_proto_field_name=True))
        return
    print("%s: %d object(s) (from %s) in %.1f ms" % (r.model.description, len(r.objects), r.object_source,
                                                    r.timings.server_ms))
    for o in r.objects:
        status = pb.ObjectStatus.Name(o.status).replace("OBJECT_STATUS_", "").lower()
        print("object %d: %s%s" % (o.label, status, " (%s)" % o.reason if o.reason else ""))
        if o.HasField("grasp"):
            g = o.grasp
            print("  grasp x %.1f y %.1f w %.1f h %.1f theta %.1f deg score %.3f" %
                  (g.x_px, g.y_px, g.w_px, g.h_px, math.degrees(o.theta_rad), g.score))
        if o.HasField("pose"):
            p = o.pose.X_BG.position_m
            print("  p_BG (m) %.4f %.4f %.4f  opening %.4f m" % (p.x, p.y, p.z, o.pose.opening_m))
        if o.HasField("plan") and o.plan.status == pb.PLAN_STATUS_OK:
            print("  joints (deg) " + " ".join("%.2f" % math.degrees(q) for q in o.plan.grasp_joints_rad))


if __name__ == "__main__":
    main()
