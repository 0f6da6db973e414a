#!/usr/bin/python3
"""Writes a recipe of capture_to_recipe.py as a ROS 1 bag with python3-rosbag (Debian), the
independent writer of the ROS 1 importer's test.

    write_ros1_bag.py RECIPE.json OUT.bag [--compression none|bz2|lz4]
"""
import argparse
import json

import genpy
import rosbag
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, Imu
from tf2_msgs.msg import TFMessage


def time(stamp):
    return genpy.Time(stamp["sec"], stamp["nanosec"])


def header(msg, h):
    msg.header.stamp = time(h["stamp"])
    msg.header.frame_id = h["frame_id"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("recipe")
    parser.add_argument("out")
    parser.add_argument("--compression", default="none")
    args = parser.parse_args()
    with open(args.recipe) as f:
        recipe = json.load(f)
    with rosbag.Bag(args.out, "w", compression=args.compression, chunk_threshold=256 * 1024) as bag:
        for m in recipe["messages"]:
            kind = m["kind"]
            if kind in ("tf", "tf_static"):
                msg = TFMessage()
                for t in m["transforms"]:
                    ts = TransformStamped()
                    ts.header.stamp = time(t["stamp"])
                    ts.header.frame_id = t["parent"]
                    ts.child_frame_id = t["child"]
                    ts.transform.translation.x, ts.transform.translation.y, ts.transform.translation.z = t["t"]
                    r = ts.transform.rotation
                    r.x, r.y, r.z, r.w = t["q"]
                    msg.transforms.append(ts)
                topic = "/" + kind
            elif kind == "camera_info":
                msg = CameraInfo()
                header(msg, m["header"])
                msg.width, msg.height = m["width"], m["height"]
                msg.distortion_model = m["distortion_model"]
                msg.D, msg.K, msg.R, msg.P = m["d"], m["k"], m["r"], m["p"]
                topic = recipe["camera_info_topic"]
            elif kind == "imu":
                msg = Imu()
                header(msg, m["header"])
                msg.orientation_covariance[0] = -1.0  # no orientation, as REP 145 marks it
                a = msg.linear_acceleration
                a.x, a.y, a.z = m["linear_acceleration"]
                topic = recipe["imu_topic"]
            else:
                with open(m["file"], "rb") as f:
                    data = f.read()
                if kind == "image":
                    msg = Image()
                    msg.width, msg.height, msg.encoding = m["width"], m["height"], m["encoding"]
                    msg.step = 3 * m["width"]
                else:
                    msg = CompressedImage()
                    msg.format = m["format"]
                header(msg, m["header"])
                msg.data = data
                topic = recipe["image_topic"]
            bag.write(topic, msg, t=time(m["log"]))


if __name__ == "__main__":
    main()
