#!/usr/bin/env bash
# End-to-end test of the mvfusion binary: commands, exit codes, one-line errors, outputs.
#   cli_test.sh PATH/TO/mvfusion
set -uo pipefail
MVF="$1"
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

"$MVF" run "$DIR/capture" -o "$DIR/out" --levels 3 >/dev/null 2>&1
check "run writes the scene model" test -f "$DIR/out/scene_model.json"
check "run writes the options it used" grep -q '"levels"' "$DIR/out/options.json"
check "run writes a COLMAP model" test -f "$DIR/out/colmap/images.txt"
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
expect_error "files detector without a folder" "needs detections" "$MVF" run "$DIR/capture" -o "$DIR/bad_out" \
  --levels 3 --detector files
expect_error "missing detection folder" "no such folder of detection files" "$MVF" run "$DIR/capture" \
  -o "$DIR/bad_out" --levels 3 --detector files --detections "$DIR/nowhere"
expect_error "bad --dope-weights" "expected NAME=FILE" "$MVF" run "$DIR/capture" -o "$DIR/bad_out" --levels 3 \
  --detector dope --dope-weights oops

# Level 1 on a capture big enough to match, then the same capture with every image identical.
"$MVF" synth --seed 3 --frames 6 --width 320 --height 240 --primitives 3 --supersampling 1 -o "$DIR/six" >/dev/null 2>&1
"$MVF" run "$DIR/six" -o "$DIR/six_out" --levels 1 >/dev/null 2>&1
check "level 1 writes sparse points" test -f "$DIR/six_out/sparse_points.ply"
check "level 1 reports its stage" grep -q '"pose_refinement"' "$DIR/six_out/scene_model.json"
cp -r "$DIR/six" "$DIR/same"
for image in "$DIR"/same/images/*.png; do cp "$DIR/six/images/000000.png" "$image"; done
expect_error "all images identical" "contradict the kinematic poses" "$MVF" run "$DIR/same" -o "$DIR/same_out" --levels 1

echo "$passed passed, $failed failed"
test "$failed" -eq 0
