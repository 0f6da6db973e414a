#!/usr/bin/env python3
"""Writes a generated capture in another tool's text format, for the importer tests: the
independent writer of import-transforms, import-tum and import-bop. Pure Python (json, math).

    write_text_formats.py CAPTURE OUT --format transforms|tum|bop

transforms: nerfstudio's transforms.json (OpenGL camera axes, pixel-corner principal point, an
    applied_transform and applied_scale as ns-process-data writes them, frame 1 with its own fl_x).
tum: rgb.txt and groundtruth.txt (a pose at each image stamp, and one image without a pose),
    images under rgb/.
bop: OUT/models (models_info.json, obj_000001.ply in mm, a cylindrical symmetry) and
    OUT/test/000001 (scene_camera.json with cam_R_w2c / cam_t_w2c in mm, scene_gt.json, rgb/).
"""
import argparse
import json
import math
import os
import shutil

from capture_to_recipe import quat_from_matrix  # the same folder: the script's own


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def rigid_inverse(m):
    r = [[m[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(r[i][k] * m[k][3] for k in range(3)) for i in range(3)]
    return [r[0] + [t[0]], r[1] + [t[1]], r[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def transforms(scene, capture, out):
    camera = scene["camera"]
    # ns-process-data's applied_transform for COLMAP input: swap x and y, negate z.
    applied = [[0.0, 1.0, 0.0, 0.1], [1.0, 0.0, 0.0, -0.2], [0.0, 0.0, -1.0, 0.3], [0.0, 0.0, 0.0, 1.0]]
    scale = 0.8
    cv_to_gl = [[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, -1.0, 0], [0, 0, 0, 1.0]]
    d = camera.get("distortion", [0.0] * 5)
    doc = {"camera_model": "OPENCV", "fl_x": camera["fx"], "fl_y": camera["fy"], "cx": camera["cx"] + 0.5,
           "cy": camera["cy"] + 0.5, "w": camera["width"], "h": camera["height"], "k1": d[0], "k2": d[1], "p1": d[2],
           "p2": d[3], "applied_transform": applied[:3], "applied_scale": scale, "frames": []}
    os.makedirs(os.path.join(out, "images"))
    for i, frame in enumerate(scene["frames"]):
        m = matmul(matmul(applied, frame["world_from_camera"]), cv_to_gl)
        for r in range(3):
            m[r][3] *= scale
        name = "images/frame_%05d.png" % (i + 1)
        shutil.copy(os.path.join(capture, frame["image"]), os.path.join(out, name))
        entry = {"file_path": name, "transform_matrix": m}
        if i == 1:
            entry["fl_x"] = camera["fx"] * 1.01
        doc["frames"].append(entry)
    with open(os.path.join(out, "transforms.json"), "w") as f:
        json.dump(doc, f, indent=2)


def tum(scene, capture, out):
    os.makedirs(os.path.join(out, "rgb"))
    rgb = ["# color images", "# file: 'rgbd_dataset_mvfusion'", "# timestamp filename"]
    truth = ["# ground truth trajectory", "# timestamp tx ty tz qx qy qz qw"]
    for i, frame in enumerate(scene["frames"]):
        microseconds = 175304 + 100000 * i
        stamp = "%d.%06d" % (1305031102 + microseconds // 1000000, microseconds % 1000000)
        name = "rgb/%s.png" % stamp
        shutil.copy(os.path.join(capture, frame["image"]), os.path.join(out, name))
        rgb.append("%s %s" % (stamp, name))
        m = frame["world_from_camera"]
        q = quat_from_matrix(m)
        line = "%s %r %r %r %r %r %r %r" % (stamp, m[0][3], m[1][3], m[2][3], q[0], q[1], q[2], q[3])
        truth.append(line)
    # One image 1 s after the last, with no pose near it.
    rgb.append("1305031199.000000 " + rgb[-1].split()[1])
    with open(os.path.join(out, "rgb.txt"), "w") as f:
        f.write("\n".join(rgb) + "\n")
    with open(os.path.join(out, "groundtruth.txt"), "w") as f:
        f.write("\n".join(truth) + "\n")


def bop(scene, capture, out, truth_file):
    models = os.path.join(out, "models")
    scene_dir = os.path.join(out, "test", "000001")
    os.makedirs(models)
    os.makedirs(os.path.join(scene_dir, "rgb"))
    # A small cylinder-like model (a square prism is enough for the format), in mm.
    with open(os.path.join(models, "obj_000001.ply"), "w") as f:
        f.write("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
                "-20 -20 0\n20 -20 0\n20 20 0\n-20 20 80\n3 0 1 2\n3 0 2 3\n")
    with open(os.path.join(models, "models_info.json"), "w") as f:
        json.dump({"1": {"diameter": 90.0, "min_x": -20, "min_y": -20, "min_z": 0, "size_x": 40, "size_y": 40, "size_z": 80,
                         "symmetries_continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0]}]}}, f)
    world_from_object = [[0.0, -1.0, 0.0, 0.1], [1.0, 0.0, 0.0, 0.05], [0.0, 0.0, 1.0, 0.72], [0, 0, 0, 1.0]]
    camera = scene["camera"]
    cams, gts = {}, {}
    for i, frame in enumerate(scene["frames"]):
        shutil.copy(os.path.join(capture, frame["image"]), os.path.join(scene_dir, "rgb", "%06d.png" % i))
        w2c = rigid_inverse(frame["world_from_camera"])
        cams[str(i)] = {"cam_K": [camera["fx"], 0.0, camera["cx"], 0.0, camera["fy"], camera["cy"], 0.0, 0.0, 1.0],
                        "cam_R_w2c": [w2c[r][c] for r in range(3) for c in range(3)],
                        "cam_t_w2c": [w2c[r][3] * 1000.0 for r in range(3)], "depth_scale": 1.0}
        m2c = matmul(w2c, world_from_object)
        gts[str(i)] = [{"obj_id": 1, "cam_R_m2c": [m2c[r][c] for r in range(3) for c in range(3)],
                        "cam_t_m2c": [m2c[r][3] * 1000.0 for r in range(3)]}]
    with open(os.path.join(scene_dir, "scene_camera.json"), "w") as f:
        json.dump(cams, f)
    with open(os.path.join(scene_dir, "scene_gt.json"), "w") as f:
        json.dump(gts, f)
    with open(truth_file, "w") as f:
        json.dump({"world_from_object": world_from_object}, f)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("capture")
    parser.add_argument("out")
    parser.add_argument("--format", required=True, choices=["transforms", "tum", "bop"])
    args = parser.parse_args()
    with open(os.path.join(args.capture, "scene.json")) as f:
        scene = json.load(f)
    if args.format == "transforms":
        transforms(scene, args.capture, args.out)
    elif args.format == "tum":
        tum(scene, args.capture, args.out)
    else:
        bop(scene, args.capture, args.out, args.out + "_object.json")


if __name__ == "__main__":
    main()
