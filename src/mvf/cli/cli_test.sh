#!/usr/bin/env bash
# End-to-end test of the mvfusion binary: commands, exit codes, one-line errors, outputs.
#   cli_test.sh PATH/TO/mvfusion PATH/TO/bag_writers (write_ros2_bag.mjs beside its node_modules)
set -uo pipefail
MVF="$1"
BAG_WRITERS="$2"
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
passed=0
failed=0

check() {  # check NAME CONDITION...
  local name="$1"
  shift
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $name"; fi
}
# expect_error NAME EXPECTED_TEXT COMMAND...: non-zero exit, a one-line error naming the problem.
expect_error() {
  local name="$1" text="$2"
  shift 2
  local err
  err=$("$@" 2>&1 >/dev/null)
  local code=$?
  check "$name exits non-zero" test "$code" -ne 0
  check "$name says '$text'" grep -q -- "$text" <<<"$err"
  check "$name prints one error line" test "$(grep -c 'error:' <<<"$err")" -eq 1
}

check "help exits 0" "$MVF" help
check "--version prints the version" grep -q "mvfusion 0" <<<"$("$MVF" --version)"
expect_error "unknown command" "unknown command" "$MVF" frobnicate

"$MVF" synth --seed 3 --frames 3 --width 160 --height 120 --primitives 3 --supersampling 1 -o "$DIR/capture" >/dev/null 2>&1
check "synth writes scene.json" test -f "$DIR/capture/scene.json"
check "synth writes ground truth" test -f "$DIR/capture/groundtruth.json" -a -f "$DIR/capture/groundtruth_surface.ply"
check "synth writes truth masks" test -f "$DIR/capture/truth/instance/000002.png"
expect_error "synth into an existing folder" "already exists" "$MVF" synth --frames 1 -o "$DIR/capture"
expect_error "synth with a bad size" "options: width = 10: must be in \[64, 4096\]" "$MVF" synth --width 10 -o "$DIR/tiny"

"$MVF" run "$DIR/capture" -o "$DIR/out" --levels 3 >/dev/null 2>&1
check "run writes the scene model" test -f "$DIR/out/scene_model.json"
check "run writes the options it used" grep -q '"levels"' "$DIR/out/options.json"
check "run writes a COLMAP model" test -f "$DIR/out/colmap/images.txt"
check "run writes the scene as a URDF" grep -q "<link name=\"world\"/>" "$DIR/out/scene.urdf"
check "run writes the grasps" grep -q '"format": "mvfusion.grasps/1"' "$DIR/out/grasps.json"
"$MVF" run "$DIR/capture" -o "$DIR/out_robotiq" --levels 3 --gripper robotiq_2f85 >/dev/null 2>&1
check "--gripper sets the grasps' gripper" grep -q '"max_opening_m": 0.085' "$DIR/out_robotiq/grasps.json"
check "bad --gripper is a usage error" test "$("$MVF" run "$DIR/capture" -o "$DIR/bad_out" --gripper panda >/dev/null 2>&1; echo $?)" -ne 0
check "bad --gripper names the grippers" grep -q "franka_hand,robotiq_2f85" <<<"$("$MVF" run "$DIR/capture" -o "$DIR/bad_out" --gripper panda 2>&1)"
eval_output=$("$MVF" eval "$DIR/capture" "$DIR/out" 2>&1)
check "eval prints the pose table" grep -q "kinematic input (absolute)" <<<"$eval_output"
check "eval writes eval.json" test -f "$DIR/out/eval.json"

echo '{"levels": [3]}' >"$DIR/config.json"
"$MVF" run "$DIR/capture" -o "$DIR/out2" --config "$DIR/config.json" >/dev/null 2>&1
check "--config sets options" bash -c "grep -A1 '\"levels\"' '$DIR/out2/options.json' | grep -q 3"
echo '{"levelz": [2]}' >"$DIR/bad_config.json"
expect_error "unknown config key" "unknown option 'levelz'" "$MVF" run "$DIR/capture" -o "$DIR/out3" --config "$DIR/bad_config.json"

"$MVF" export-colmap "$DIR/capture" -o "$DIR/colmap" >/dev/null 2>&1
"$MVF" import-colmap "$DIR/colmap" "$DIR/capture" -o "$DIR/imported" >/dev/null 2>&1
check "import-colmap makes a readable capture" test -f "$DIR/imported/scene.json"
"$MVF" run "$DIR/imported" -o "$DIR/out_imported" --levels 3 >/dev/null 2>&1
check "the imported capture runs" test -f "$DIR/out_imported/scene_model.json"

# Bad captures: a clear one-line error, non-zero exit, no half-written output.
cp -r "$DIR/capture" "$DIR/bad"
printf 'not a png' >"$DIR/bad/images/000001.png"
expect_error "corrupt image" "cannot decode image" "$MVF" run "$DIR/bad" -o "$DIR/bad_out"
check "no output after an error" test ! -e "$DIR/bad_out/scene_model.json"
rm "$DIR/bad/images/000001.png"
expect_error "missing image" "image not found" "$MVF" run "$DIR/bad" -o "$DIR/bad_out"
expect_error "missing capture" "capture folder not found" "$MVF" run "$DIR/nothing" -o "$DIR/bad_out"
expect_error "bad --levels" "levels" "$MVF" run "$DIR/capture" -o "$DIR/bad_out" --levels 4
expect_error "bad --objects-by" 'objects.detector = "shapes": must be "combined", "keypoints" or "shape"' "$MVF" run "$DIR/capture" -o "$DIR/bad_out" \
  --objects-by shapes
expect_error "files detector without a folder" "objects.detection.files.folder = \"\": detector \"files\" needs a folder of detection files" "$MVF" run "$DIR/capture" -o "$DIR/bad_out" \
  --levels 3 --detector files
expect_error "missing detection folder" "no such folder of detection files" "$MVF" run "$DIR/capture" \
  -o "$DIR/bad_out" --levels 3 --detector files --detections "$DIR/nowhere"
expect_error "bad --dope-weights" "expected NAME=FILE" "$MVF" run "$DIR/capture" -o "$DIR/bad_out" --levels 3 \
  --detector dope --dope-weights oops

# The rest of the bad-input matrix (docs/formats.md): scene.json files written here over the
# capture's images (160x120). Each must give one clear error line and leave no scene model.
camera='"camera": {"width": 160, "height": 120, "fx": 150, "fy": 150, "cx": 79.5, "cy": 59.5}'
pose() {  # pose TX: a camera 0.5 m above the table looking down, at x = TX
  echo "[[1, 0, 0, $1], [0, -1, 0, 0], [0, 0, -1, 0.5], [0, 0, 0, 1]]"
}
frame() { echo "{\"image\": \"images/00000$1.png\", \"world_from_camera\": $2}"; }
scene() {  # scene NAME FRAMES [OBJECTS]: writes $DIR/matrix/NAME/scene.json over the capture's images
  mkdir -p "$DIR/matrix/$1"
  ln -sfn "$DIR/capture/images" "$DIR/matrix/$1/images"
  echo "{\"format\": \"mvfusion-capture/1\", $camera, \"frames\": [$2], \"objects\": [${3:-}]}" \
    >"$DIR/matrix/$1/scene.json"
}
expect_bad_capture() {  # expect_bad_capture NAME TEXT
  expect_error "$1" "$2" "$MVF" run "$DIR/matrix/$1" -o "$DIR/matrix/$1/out"
  check "$1 leaves no scene model" test ! -e "$DIR/matrix/$1/out/scene_model.json"
  check "$1 leaves no temporary file" test -z "$(find "$DIR/matrix/$1/out" -name '*.tmp*' 2>/dev/null)"
}
two_frames="$(frame 0 "$(pose 0)"), $(frame 1 "$(pose 0.02)")"
scene zero_frames ""
expect_bad_capture zero_frames "frames: no frames"
scene one_frame "$(frame 0 "$(pose 0)")"
expect_bad_capture one_frame "at least 2 frames, got 1"
scene nan_pose "$(frame 0 "[[NaN, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.5], [0, 0, 0, 1]]"), $(frame 1 "$(pose 0.02)")"
expect_bad_capture nan_pose "invalid JSON"
scene null_pose "$(frame 0 "[[null, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.5], [0, 0, 0, 1]]"), $(frame 1 "$(pose 0.02)")"
expect_bad_capture null_pose "world_from_camera.*expected a number, got null"
scene scaled_pose "$(frame 0 "[[2, 0, 0, 0], [0, -2, 0, 0], [0, 0, -2, 0.5], [0, 0, 0, 1]]"), $(frame 1 "$(pose 0.02)")"
expect_bad_capture scaled_pose "not a rigid transform"
scene sheared_pose "$(frame 0 "[[1, 0.3, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.5], [0, 0, 0, 1]]"), $(frame 1 "$(pose 0.02)")"
expect_bad_capture sheared_pose "not a rigid transform"
scene missing_mesh "$two_frames" '{"name": "Box", "mesh": "models/none.obj"}'
expect_bad_capture missing_mesh "mesh file not found"
scene broken_mesh "$two_frames" '{"name": "Box", "mesh": "broken.obj"}'
printf 'v 0 0 0\nf 1 2 3\nthis is no mesh\n' >"$DIR/matrix/broken_mesh/broken.obj"
expect_bad_capture broken_mesh "broken.obj"
scene broken_ply_mesh "$two_frames" '{"name": "Box", "mesh": "broken.ply"}'
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n' \
  >"$DIR/matrix/broken_ply_mesh/broken.ply"
expect_bad_capture broken_ply_mesh "vertex index 7 outside the 3 vertices"
scene wrong_size "$two_frames"
rm "$DIR/matrix/wrong_size/images"
mkdir -p "$DIR/matrix/wrong_size/images"
cp "$DIR/capture/images/000000.png" "$DIR/matrix/wrong_size/images/"
"$MVF" synth --seed 4 --frames 1 --width 96 --height 72 --supersampling 1 -o "$DIR/small" >/dev/null 2>&1
cp "$DIR/small/images/000000.png" "$DIR/matrix/wrong_size/images/000001.png"
expect_bad_capture wrong_size "96x72"
scene corrupt_jpeg "$(frame 0 "$(pose 0)"), {\"image\": \"broken.jpg\", \"world_from_camera\": $(pose 0.02)}"
printf '\xff\xd8\xff\xe0 not a jpeg' >"$DIR/matrix/corrupt_jpeg/broken.jpg"
expect_bad_capture corrupt_jpeg "cannot decode image"
scene bad_json "$two_frames"
printf '{"format": "mvfusion-capture/1", "frames": [' >"$DIR/matrix/bad_json/scene.json"
expect_bad_capture bad_json "invalid JSON"

# Level 1 on a capture big enough to match, then the same capture with every image identical.
"$MVF" synth --seed 3 --frames 6 --width 320 --height 240 --primitives 3 --supersampling 1 -o "$DIR/six" >/dev/null 2>&1
"$MVF" run "$DIR/six" -o "$DIR/six_out" --levels 1 >/dev/null 2>&1
check "level 1 writes sparse points" test -f "$DIR/six_out/sparse_points.ply"
check "level 1 reports its stage" grep -q '"pose_refinement"' "$DIR/six_out/scene_model.json"

# The same capture as a robot recording: a ROS 1 bag written by python3-rosbag (TF of world, arm
# base, wrist and optical frame; a camera clock 50 ms behind TF), imported and run.
WRITERS="$(cd "$(dirname "$0")/../import/testdata" && pwd)"
/usr/bin/python3 "$WRITERS/capture_to_recipe.py" "$DIR/six" "$DIR/six_recipe.json"
/usr/bin/python3 "$WRITERS/write_ros1_bag.py" "$DIR/six_recipe.json" "$DIR/six.bag" --compression lz4
import_output=$("$MVF" import-ros1 "$DIR/six.bag" -o "$DIR/six_from_bag" --time-offset-s 0.05 2>&1)
check "import-ros1 names the image topic" grep -q "6 of 6 images on /camera/color/image_raw/compressed" <<<"$import_output"
check "import-ros1 names the frames and the TF gap" grep -q "'world' from 'camera_color_optical_frame' along 8 TF edges (2 moving), largest TF gap 0.0340 s" <<<"$import_output"
check "import-ros1 states gravity from the IMU" grep -q "gravity: \[0.0499, -0.0299, -0.9983\] in 'world', from 12 readings of /imu/data" <<<"$import_output"
check "the imported capture holds gravity" grep -q '"gravity"' "$DIR/six_from_bag/scene.json"
list_output=$("$MVF" import-ros1 "$DIR/six.bag" --list 2>&1)
check "import-ros1 --list shows the topics" grep -qE "/camera/color/camera_info +sensor_msgs/CameraInfo +6" <<<"$list_output"
check "import-ros1 --list shows the TF edges" grep -qE "base_link +wrist_link +moving +12" <<<"$list_output"
"$MVF" run "$DIR/six_from_bag" -o "$DIR/six_bag_out" --levels 1 >/dev/null 2>&1
check "the imported bag runs Level 1" grep -q '"pose_refinement"' "$DIR/six_bag_out/scene_model.json"
expect_error "import-ros1 without the clock offset" "outside the TF samples of 'base_link' -> 'wrist_link'" \
  "$MVF" import-ros1 "$DIR/six.bag" -o "$DIR/bad_bag"
check "a failed import leaves no capture" test ! -e "$DIR/bad_bag"
expect_error "import-ros2 of a ROS 1 bag" "not a ROS 2 bag" "$MVF" import-ros2 "$DIR/six.bag" -o "$DIR/bad_bag"
expect_error "import into an existing capture" "already exists" "$MVF" import-ros1 "$DIR/six.bag" -o "$DIR/six_from_bag" --time-offset-s 0.05
# ... as a ROS 2 bag folder (MCAP by @mcap/core), a transforms.json, a BOP scene and a TUM RGB-D
# folder, each run.
node "$BAG_WRITERS/write_ros2_bag.mjs" "$DIR/six_recipe.json" "$DIR/six_ros2" --storage mcap --compression zstd --folder
"$MVF" import-ros2 "$DIR/six_ros2" -o "$DIR/six_from_ros2" --time-offset-s 0.05 >/dev/null 2>&1
/usr/bin/python3 "$WRITERS/write_text_formats.py" "$DIR/six" "$DIR/six_nerf" --format transforms
"$MVF" import-transforms "$DIR/six_nerf/transforms.json" -o "$DIR/six_from_nerf" >/dev/null 2>&1
/usr/bin/python3 "$WRITERS/write_text_formats.py" "$DIR/six" "$DIR/six_bop" --format bop
"$MVF" import-bop "$DIR/six_bop/test/000001" -o "$DIR/six_from_bop" >/dev/null 2>&1
/usr/bin/python3 "$WRITERS/write_text_formats.py" "$DIR/six" "$DIR/six_tum" --format tum
camera=$(/usr/bin/python3 -c "import json,sys; c=json.load(open(sys.argv[1]))['camera']; print('%r,%r,%r,%r' % (c['fx'], c['fy'], c['cx'], c['cy']))" "$DIR/six/scene.json")
"$MVF" import-tum "$DIR/six_tum" --camera "$camera" -o "$DIR/six_from_tum" >/dev/null 2>&1
for format in ros2 nerf bop tum; do
  "$MVF" run "$DIR/six_from_$format" -o "$DIR/six_${format}_out" --levels 1 >/dev/null 2>&1
  check "the imported $format capture runs Level 1" grep -q '"pose_refinement"' "$DIR/six_${format}_out/scene_model.json"
done
check "eval scores the imported BOP scene" grep -q "kinematic input (absolute)" <<<"$("$MVF" eval "$DIR/six_from_bop" "$DIR/six_bop_out" 2>&1)"

# A run out as a ROS 2 bag (MCAP), and back in through import-ros2: the refined poses.
export_output=$("$MVF" export-mcap "$DIR/six" "$DIR/six_out" 2>&1)
check "export-mcap writes the bag" test -f "$DIR/six_out/rosbag/scene.mcap" -a -f "$DIR/six_out/rosbag/metadata.yaml"
check "export-mcap counts the messages" grep -q "6 images" <<<"$export_output"
"$MVF" import-ros2 "$DIR/six_out/rosbag" -o "$DIR/six_from_export" >/dev/null 2>&1
check "the exported bag imports with the refined poses" /usr/bin/python3 -c "
import json, sys
a = json.load(open(sys.argv[1]))['frames']; b = json.load(open(sys.argv[2]))['frames']
assert len(a) == len(b) == 6
assert max(abs(x - y) for fa, fb in zip(a, b) for ra, rb in zip(fa['world_from_camera'], fb['world_from_camera']) for x, y in zip(ra, rb)) < 1e-12
" "$DIR/six_out/scene_model.json" "$DIR/six_from_export/scene.json"
# ... and as a BOP scene with its ground truth, back in through import-bop: the true cameras and objects.
"$MVF" export-bop "$DIR/six" -o "$DIR/six_bop_dataset" --results "$DIR/six_out" --scene-id 3 >/dev/null 2>&1
check "export-bop writes the scene and the results" test -f "$DIR/six_bop_dataset/test/000003/scene_gt.json" -a -f "$DIR/six_bop_dataset/mvfusion_six_bop_dataset-test.csv"
"$MVF" import-bop "$DIR/six_bop_dataset/test/000003" -o "$DIR/six_from_bop_export" >/dev/null 2>&1
check "the exported BOP scene imports with the true poses" /usr/bin/python3 -c "
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert len(a['frames']) == len(b['frames']) == 6
diff = lambda p, q: max(abs(x - y) for rp, rq in zip(p, q) for x, y in zip(rp, rq))
assert max(diff(p['world_from_camera'], q['world_from_camera']) for p, q in zip(a['frames'], b['frames'])) < 1e-9
assert len(a['objects']) == len(b['objects']) and all(diff(o['world_from_object'], p['world_from_object']) < 1e-9 for o, p in zip(a['objects'], b['objects']))
" "$DIR/six/groundtruth.json" "$DIR/six_from_bop_export/groundtruth.json"
cp -r "$DIR/six" "$DIR/same"
for image in "$DIR"/same/images/*.png; do cp "$DIR/six/images/000000.png" "$image"; done
expect_error "all images identical" "contradict the kinematic poses" "$MVF" run "$DIR/same" -o "$DIR/same_out" --levels 1
# A hand-eye offset beyond its bound: the error names the option by its full key and how to set it.
echo '{"pose_refiner": {"mvfusion": {"max_hand_eye_translation_m": 0.001}}}' >"$DIR/tight_hand_eye.json"
expect_error "a hand-eye offset beyond its bound" \
  'beyond the bound pose_refiner.mvfusion.max_hand_eye_translation_m = 0.001: .* (--config FILE with {"pose_refiner": {"mvfusion": {"max_hand_eye_translation_m": ' \
  "$MVF" run "$DIR/six" -o "$DIR/tight_out" --levels 1 --config "$DIR/tight_hand_eye.json"
# An image path out of the capture folder is refused by the reader, naming the field.
cp -r "$DIR/six" "$DIR/escape"
sed -i '0,/"images\/000000.png"/s//"..\/..\/etc\/passwd"/' "$DIR/escape/scene.json"
expect_error "an image path out of the capture folder" "frames\[0\].image: must stay inside the capture folder" \
  "$MVF" run "$DIR/escape" -o "$DIR/escape_out" --levels 1

# One pose prior 10 cm off: its frame's matches all fail the epipolar band under it, and match
# without it: the run goes on, with the frame resected from its images or left out, and named.
cp -r "$DIR/six" "$DIR/off"
awk '/"world_from_camera"/ { seen++ } seen == 3 && ++line == 6 { sub(/[-0-9.e]+/, $1 + 0.1) } { print }' \
  "$DIR/six/scene.json" >"$DIR/off/scene.json"
check "the 10 cm offset is in place" test "$(cmp -l "$DIR/six/scene.json" "$DIR/off/scene.json" | wc -l)" -gt 0
"$MVF" run "$DIR/off" -o "$DIR/off_out" --levels 1 >/dev/null 2>"$DIR/off.log"
check "pose prior 10 cm off is no error" test -f "$DIR/off_out/scene_model.json"
check "pose prior 10 cm off is resected or left out" \
  grep -Eq '"prior_replaced": true|"registered": false' "$DIR/off_out/scene_model.json"
check "a frame left out is named in one warning line" \
  bash -c "! grep -q '\"registered\": false' '$DIR/off_out/scene_model.json' || test \$(grep -c 'left out' '$DIR/off.log') -eq 1"

# An empty table is no error: the table and nothing on it.
"$MVF" synth --seed 5 --frames 6 --width 320 --height 240 --primitives 0 --boxes 0 --cans 0 --supersampling 1 \
  -o "$DIR/empty" >/dev/null 2>&1
empty_log=$("$MVF" run "$DIR/empty" -o "$DIR/empty_out" 2>&1 >/dev/null)
check "an empty table runs" test -f "$DIR/empty_out/scene_model.json"
check "an empty table runs without an error line" bash -c "! grep -q error <<<'$empty_log'"
check "an empty table has no primitives" grep -q '"primitives": \[\]' "$DIR/empty_out/scene_model.json"
check "an empty table has a table plane" grep -q '"table"' "$DIR/empty_out/scene_model.json"

# options: every option with its default, readable back as a config file.
"$MVF" options >"$DIR/defaults.json"
check "options prints the backend choices" grep -q '"backend": "plane_sweep"' "$DIR/defaults.json"
"$MVF" run "$DIR/capture" -o "$DIR/out_defaults" --levels 3 --config "$DIR/defaults.json" >/dev/null 2>&1
check "the printed options are a config file" bash -c "grep -A1 '\"levels\"' '$DIR/out_defaults/options.json' | grep -q 3"
"$MVF" options --synth >"$DIR/synth_defaults.json"
check "options --synth prints the generator's" grep -q '"num_frames": 60' "$DIR/synth_defaults.json"

# demo --config: the generator's and the run's options from one file.
echo '{"synth": {"num_frames": 3, "width": 160, "height": 120, "supersampling": 1}, "run": {"levels": [3]}}' \
  >"$DIR/demo.json"
"$MVF" demo -o "$DIR/demo" --config "$DIR/demo.json" >/dev/null 2>&1
check "demo --config sets the generator's options" test "$(ls "$DIR/demo/capture/images" | wc -l)" -eq 3
check "demo --config sets the run's options" bash -c "grep -A1 '\"levels\"' '$DIR/demo/output/options.json' | grep -q 3"
echo '{"run": {"levelz": [2]}}' >"$DIR/bad_demo.json"
expect_error "unknown demo config key" "unknown option 'levelz'" "$MVF" demo -o "$DIR/demo2" --config "$DIR/bad_demo.json"
echo '{"run": {"levels": [4]}}' >"$DIR/bad_demo.json"
expect_error "bad demo run option" "options: run.levels = \[4\]" "$MVF" demo -o "$DIR/demo2" --config "$DIR/bad_demo.json"

echo "$passed passed, $failed failed"
test "$failed" -eq 0
