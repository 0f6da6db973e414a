#!/usr/bin/env python3
"""Turns a capture (scene.json) into the message list of a robot recording, for the importer tests.

The TF tree is world -> base_link (static) -> wrist_link (moving) -> camera_color_optical_frame
(static), plus world -> table (static, sent in its own /tf_static message), base_link ->
finger_base -> finger (moving) and a tree of its own, odom -> imu, so that a static edge sent once, TF messages of several transforms and edges
the camera does not need are all exercised. An IMU rigid to the wrist (wrist_link -> imu_link, static)
publishes sensor_msgs/Imu on /imu/data 5 ms before and after each TF time (TF's clock): the
specific force of the recipe's "gravity" (a direction in the world frame, tilted as a motion
capture's world may be) in its frame, plus an arm acceleration of +-0.05 m/s^2 that the pair
cancels. For frame i (TF time t_i = 100 s + 0.1 s i) the moving
edge is sampled at t_i - 13 ms and t_i + 21 ms on the geodesic through the true pose, so that
interpolation at t_i gives it back exactly; the image's header stamp is t_i - OFFSET (a camera
clock behind TF's), so the import needs --time-offset-s OFFSET.

    capture_to_recipe.py CAPTURE RECIPE.json [--offset S] [--raw-dir DIR]

With --raw-dir, frame i's image is raw rgb8 read from DIR/NNNNNN.rgb (written by the test);
otherwise it is a CompressedImage of the capture's PNG bytes as they are.
Pure Python on purpose: the math here is independent of the project's C++.
"""
import argparse
import json
import math
import os


def quat_from_matrix(m):
    # Shepperd's method; returns (x, y, z, w) with w >= 0.
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        q = (0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s)
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        q = ((m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s)
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s, (m[1][0] - m[0][1]) / s)
    n = math.sqrt(sum(c * c for c in q))
    q = tuple(c / n for c in q)
    return q if q[3] >= 0 else tuple(-c for c in q)


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_conj(q):
    return (-q[0], -q[1], -q[2], q[3])


def quat_rotate(q, v):
    x, y, z, _ = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), quat_conj(q))
    return (x, y, z)


def quat_exp(rv):
    angle = math.sqrt(sum(c * c for c in rv))
    if angle < 1e-15:
        return (0.0, 0.0, 0.0, 1.0)
    s = math.sin(0.5 * angle) / angle
    return (rv[0] * s, rv[1] * s, rv[2] * s, math.cos(0.5 * angle))


def compose(a, b):  # (q, t) transforms: a * b
    return (quat_mul(a[0], b[0]), tuple(x + y for x, y in zip(quat_rotate(a[0], b[1]), a[1])))


def inverse(a):
    qi = quat_conj(a[0])
    return (qi, tuple(-c for c in quat_rotate(qi, a[1])))


def axis_angle(axis, degrees):
    return quat_exp(tuple(c * math.radians(degrees) for c in axis))


def stamp(ns):
    return {"sec": ns // 1000000000, "nanosec": ns % 1000000000}


def transform(ns, parent, child, pose):
    return {"stamp": stamp(ns), "parent": parent, "child": child, "t": list(pose[1]), "q": list(pose[0])}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("capture")
    parser.add_argument("recipe")
    parser.add_argument("--offset", type=float, default=0.05)
    parser.add_argument("--raw-dir")
    args = parser.parse_args()
    with open(os.path.join(args.capture, "scene.json")) as f:
        scene = json.load(f)
    camera = scene["camera"]
    world_from_base = (quat_mul(axis_angle((0, 0, 1), 30), axis_angle((1, 0, 0), 2)), (0.2, -0.1, 0.05))
    wrist_from_camera = (quat_mul(axis_angle((0, 0, 1), 90), axis_angle((1, 0, 0), 5)), (0.0, 0.03, 0.06))
    world_from_table = (axis_angle((0, 0, 1), -10), (0.5, 0.0, 0.7))
    wrist_from_imu = (axis_angle((0, 1, 0), 20), (0.01, 0.0, 0.02))
    norm = math.sqrt(0.05 ** 2 + 0.03 ** 2 + 1.0)
    gravity = (0.05 / norm, -0.03 / norm, -1.0 / norm)
    optical = "camera_color_optical_frame"
    offset_ns = round(args.offset * 1e9)
    before_ns, after_ns = 13000000, 21000000
    omega = (0.02, -0.03, 0.01)   # rad/s of the moving edge about the true pose
    velocity = (0.05, 0.02, -0.01)  # m/s
    messages = [
        {"kind": "tf_static", "log": stamp(99000000000),
         "transforms": [transform(99000000000, "world", "base_link", world_from_base),
                        transform(99000000000, "base_link", "finger_base", ((0, 0, 0, 1), (0, 0, 0.3))),
                        transform(99000000000, "odom", "imu", ((0, 0, 0, 1), (0, 0, 0.1)))]},
        {"kind": "tf_static", "log": stamp(99000000001),
         "transforms": [transform(99000000001, "wrist_link", optical, wrist_from_camera),
                        transform(99000000001, "world", "table", world_from_table),
                        transform(99000000001, "wrist_link", "imu_link", wrist_from_imu)]},
    ]
    k = [camera["fx"], 0.0, camera["cx"], 0.0, camera["fy"], camera["cy"], 0.0, 0.0, 1.0]
    info = {"kind": "camera_info", "frame_id": optical, "width": camera["width"], "height": camera["height"],
            "distortion_model": "plumb_bob", "d": (list(camera.get("distortion", [])) + [0.0] * 5)[:5],
            "k": k, "r": [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
            "p": [camera["fx"], 0.0, camera["cx"], 0.0, 0.0, camera["fy"], camera["cy"], 0.0, 0.0, 0.0, 1.0, 0.0]}
    for i, frame in enumerate(scene["frames"]):
        m = frame["world_from_camera"]
        world_from_camera = (quat_from_matrix([row[:3] for row in m[:3]]), (m[0][3], m[1][3], m[2][3]))
        base_from_wrist = compose(compose(inverse(world_from_base), world_from_camera), inverse(wrist_from_camera))
        t_ns = 100000000000 + 100000000 * i
        samples = []
        for dt_ns in (-before_ns, after_ns):
            dt = dt_ns * 1e-9
            q = quat_mul(base_from_wrist[0], quat_exp(tuple(c * dt for c in omega)))
            t = tuple(x + dt * v for x, v in zip(base_from_wrist[1], velocity))
            finger = ((0.0, 0.0, math.sin(0.1 * i), math.cos(0.1 * i)), (0.01 * i, 0, 0))
            samples.append({"kind": "tf", "log": stamp(t_ns + dt_ns),
                            "transforms": [transform(t_ns + dt_ns, "finger_base", "finger", finger),
                                           transform(t_ns + dt_ns, "base_link", "wrist_link", (q, t))]})
        header = {"stamp": stamp(t_ns - offset_ns), "frame_id": optical}
        image = {"log": stamp(t_ns), "header": header}
        if args.raw_dir:
            image.update({"kind": "image", "encoding": "rgb8", "width": camera["width"], "height": camera["height"],
                          "file": os.path.join(args.raw_dir, "%06d.rgb" % i)})
        else:
            image.update({"kind": "compressed", "format": "png", "file": os.path.join(args.capture, frame["image"])})
        imu = []
        for dt_ns, push in ((-5000000, 0.05), (5000000, -0.05)):
            dt = dt_ns * 1e-9
            q = quat_mul(base_from_wrist[0], quat_exp(tuple(c * dt for c in omega)))
            t = tuple(x + dt * v for x, v in zip(base_from_wrist[1], velocity))
            world_from_imu = compose(compose(world_from_base, (q, t)), wrist_from_imu)
            force = quat_rotate(quat_conj(world_from_imu[0]), tuple(-9.81 * g for g in gravity))
            imu.append({"kind": "imu", "log": stamp(t_ns + dt_ns),
                        "header": {"stamp": stamp(t_ns + dt_ns), "frame_id": "imu_link"},
                        "linear_acceleration": [force[0] + push, force[1], force[2]]})
        messages += [samples[0], imu[0], image, dict(info, log=stamp(t_ns), header=header), imu[1], samples[1]]
    topic = "/camera/color/image_raw" + ("" if args.raw_dir else "/compressed")
    with open(args.recipe, "w") as f:
        json.dump({"image_topic": topic, "camera_info_topic": "/camera/color/camera_info", "imu_topic": "/imu/data",
                   "gravity": list(gravity), "messages": messages}, f)


if __name__ == "__main__":
    main()
