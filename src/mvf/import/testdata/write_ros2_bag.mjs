// Writes a recipe of capture_to_recipe.py as a ROS 2 bag with independent writers: the CDR of
// every message by @foxglove/rosmsg2-serialization, the MCAP file by @mcap/core (chunks
// compressed by lz4js or @foxglove/wasm-zstd), or a rosbag2 sqlite3 file by the sqlite3 command
// line. The importer test (import/bag_import_test.cc) reads what this writes.
//
//   node write_ros2_bag.mjs RECIPE.json OUT --storage mcap|sqlite3 [--compression none|lz4|zstd] [--folder]
//                           [--bag-compression file|message]
//
// --folder writes OUT as a bag folder (metadata.yaml and bag_0.mcap or bag_0.db3); otherwise OUT
// is the one storage file. --bag-compression (with --folder) compresses as rosbag2's zstd
// compressor does: the storage file as a whole (bag_0.db3.zstd), or each message's bytes.
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";
import lz4 from "lz4js";
import * as zstd from "@foxglove/wasm-zstd";

const SEPARATOR = "\n================================================================================\n";
const HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id" + SEPARATOR +
  "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec";
const DEFINITIONS = {
  "sensor_msgs/msg/Image": "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n" +
    "uint32 step\nuint8[] data" + SEPARATOR + HEADER,
  "sensor_msgs/msg/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data" + SEPARATOR + HEADER,
  "sensor_msgs/msg/CameraInfo": "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n" +
    "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n" +
    "sensor_msgs/RegionOfInterest roi" + SEPARATOR + "MSG: sensor_msgs/RegionOfInterest\nuint32 x_offset\n" +
    "uint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify" + SEPARATOR + HEADER,
  "sensor_msgs/msg/Imu": "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n" +
    "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n" +
    "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance" + SEPARATOR +
    "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w" + SEPARATOR +
    "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z" + SEPARATOR + HEADER,
  "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms" + SEPARATOR +
    "MSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\n" +
    "geometry_msgs/Transform transform" + SEPARATOR + "MSG: geometry_msgs/Transform\n" +
    "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation" + SEPARATOR +
    "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z" + SEPARATOR +
    "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w" + SEPARATOR + HEADER,
};

const args = process.argv.slice(2);
const option = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const [recipePath, out] = args;
const storage = option("--storage", "mcap");
const compression = option("--compression", "none");
const asFolder = args.includes("--folder");
const bagCompression = option("--bag-compression", "");
const recipe = JSON.parse(fs.readFileSync(recipePath, "utf8"));
const writers = Object.fromEntries(
  Object.entries(DEFINITIONS).map(([type, text]) => [type, new MessageWriter(parse(text, { ros2: true }))]));

// Every message of the recipe as (topic, type, log time ns, ROS 2 object).
function rosMessages() {
  return recipe.messages.map((m) => {
    const log = BigInt(m.log.sec) * 1000000000n + BigInt(m.log.nanosec);
    if (m.kind === "tf" || m.kind === "tf_static") {
      return { topic: "/" + m.kind, type: "tf2_msgs/msg/TFMessage", log, message: { transforms: m.transforms.map((t) => ({
        header: { stamp: t.stamp, frame_id: t.parent }, child_frame_id: t.child,
        transform: { translation: { x: t.t[0], y: t.t[1], z: t.t[2] }, rotation: { x: t.q[0], y: t.q[1], z: t.q[2], w: t.q[3] } },
      })) } };
    }
    if (m.kind === "camera_info") {
      return { topic: recipe.camera_info_topic, type: "sensor_msgs/msg/CameraInfo", log, message: {
        header: m.header, height: m.height, width: m.width, distortion_model: m.distortion_model, d: m.d, k: m.k, r: m.r,
        p: m.p, binning_x: 0, binning_y: 0, roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false } } };
    }
    if (m.kind === "imu") {
      const zeros = new Array(9).fill(0);
      const [x, y, z] = m.linear_acceleration;
      return { topic: recipe.imu_topic, type: "sensor_msgs/msg/Imu", log, message: {
        header: m.header, orientation: { x: 0, y: 0, z: 0, w: 1 }, orientation_covariance: [-1, ...zeros.slice(1)],
        angular_velocity: { x: 0, y: 0, z: 0 }, angular_velocity_covariance: zeros,
        linear_acceleration: { x, y, z }, linear_acceleration_covariance: zeros } };
    }
    const data = new Uint8Array(fs.readFileSync(m.file));
    if (m.kind === "image") {
      return { topic: recipe.image_topic, type: "sensor_msgs/msg/Image", log, message: {
        header: m.header, height: m.height, width: m.width, encoding: m.encoding, is_bigendian: 0, step: 3 * m.width, data } };
    }
    return { topic: recipe.image_topic, type: "sensor_msgs/msg/CompressedImage", log, message: {
      header: m.header, format: m.format, data } };
  });
}

// The stored bytes of a message: its CDR, compressed on its own in rosbag2's MESSAGE mode.
function stored(m) {
  const cdr = writers[m.type].writeMessage(m.message);
  return bagCompression === "message" ? new Uint8Array(zstd.compress(cdr)) : cdr;
}

async function writeMcap(file, messages) {
  const chunks = [];
  let position = 0n;
  const writable = { position: () => position, write: async (buffer) => { chunks.push(Buffer.from(buffer)); position += BigInt(buffer.byteLength); } };
  const compressChunk = compression === "none" ? undefined : (data) => ({
    compression, compressedData: compression === "lz4" ? new Uint8Array(lz4.compress(data)) : new Uint8Array(zstd.compress(data)),
  });
  const writer = new McapWriter({ writable, useChunks: true, chunkSize: 256 * 1024, compressChunk });
  await writer.start({ profile: "ros2", library: "mvfusion importer test" });
  const channels = new Map();
  let sequence = 0;
  for (const m of messages) {
    if (!channels.has(m.topic)) {
      const schemaId = await writer.registerSchema({ name: m.type, encoding: "ros2msg", data: new TextEncoder().encode(DEFINITIONS[m.type]) });
      channels.set(m.topic, await writer.registerChannel({ topic: m.topic, messageEncoding: "cdr", schemaId, metadata: new Map() }));
    }
    await writer.addMessage({ channelId: channels.get(m.topic), sequence: sequence++, logTime: m.log, publishTime: m.log,
      data: stored(m) });
  }
  await writer.end();
  fs.writeFileSync(file, Buffer.concat(chunks));
}

function writeSqlite(file, messages) {
  const topics = [...new Map(messages.map((m) => [m.topic, m.type])).entries()];
  const lines = ["BEGIN;",
    "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);",
    "INSERT INTO schema VALUES (3, 'humble');",
    "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);",
    "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, data BLOB NOT NULL);"];
  topics.forEach(([name, type], i) => lines.push(`INSERT INTO topics VALUES (${i + 1}, '${name}', '${type}', 'cdr', '');`));
  messages.forEach((m, i) => {
    const topic = topics.findIndex(([name]) => name === m.topic) + 1;
    lines.push(`INSERT INTO messages VALUES (${i + 1}, ${topic}, ${m.log}, X'${Buffer.from(stored(m)).toString("hex")}');`);
  });
  lines.push("COMMIT;");
  fs.rmSync(file, { force: true });
  execFileSync("sqlite3", [file], { input: lines.join("\n") });
}

await zstd.isLoaded;
const messages = rosMessages();
let file = out;
if (asFolder) {
  fs.mkdirSync(out, { recursive: true });
  file = path.join(out, storage === "mcap" ? "bag_0.mcap" : "bag_0.db3");
}
if (storage === "mcap") await writeMcap(file, messages);
else writeSqlite(file, messages);
if (bagCompression === "file") {
  fs.writeFileSync(file + ".zstd", zstd.compress(fs.readFileSync(file)));
  fs.rmSync(file);
  file += ".zstd";
}
if (asFolder) {
  const counts = new Map();
  for (const m of messages) counts.set(m.topic, { type: m.type, count: (counts.get(m.topic)?.count ?? 0) + 1 });
  const first = messages[0].log, last = messages[messages.length - 1].log;
  const yaml = ["rosbag2_bagfile_information:", "  version: 5", `  storage_identifier: ${storage}`,
    "  duration:", `    nanoseconds: ${last - first}`, "  starting_time:", `    nanoseconds_since_epoch: ${first}`,
    `  message_count: ${messages.length}`, "  topics_with_message_count:"];
  for (const [topic, { type, count }] of counts) {
    yaml.push("    - topic_metadata:", `        name: ${topic}`, `        type: ${type}`, "        serialization_format: cdr",
      "        offered_qos_profiles: \"\"", `      message_count: ${count}`);
  }
  yaml.push(`  compression_format: "${bagCompression ? "zstd" : ""}"`, `  compression_mode: "${bagCompression.toUpperCase()}"`,
    "  relative_file_paths:", `    - ${path.basename(file)}`);
  fs.writeFileSync(path.join(out, "metadata.yaml"), yaml.join("\n") + "\n");
}
