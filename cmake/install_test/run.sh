#!/usr/bin/env bash
# Installs a build into a temporary prefix and uses it as a user would (cmake/install.cmake): the
# installed binary on a tiny capture, a downstream CMake project that finds mvfusion and reads the
# run's scene model, the installed Python module, the man page and the bash completion; then the
# Debian packages that cpack makes, their declared dependencies and contents, and the
# runtime package's binary and module unpacked elsewhere.
#   cmake/install_test/run.sh BUILD_DIR PYTHON PYTHON_INSTALL_DIR
set -euo pipefail
BUILD=$(realpath "$1")
PYTHON=$2
PYTHON_DIR=$3
HERE=$(cd "$(dirname "$0")" && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "install_test: $*" >&2; exit 1; }
step() { echo "install_test: $* ($SECONDS s)"; }

PREFIX=$WORK/prefix
cmake --install "$BUILD" --prefix "$PREFIX" > /dev/null
MVF=$PREFIX/bin/mvfusion
"$MVF" --version | grep -q '^mvfusion [0-9]' || fail "the installed mvfusion --version"
step installed

"$MVF" synth -o "$WORK/capture" --seed 1 --frames 8 --width 320 --height 240 --primitives 2 --boxes 0 --cans 0 \
  --bottles 0 --plain-boxes 0 --supersampling 1 > /dev/null 2>&1
"$MVF" run "$WORK/capture" -o "$WORK/out" --levels 1,2 > "$WORK/run.log" 2>&1 || { cat "$WORK/run.log"; fail "the installed mvfusion run"; }
step "ran the installed binary"

cmake -S "$HERE/downstream" -B "$WORK/downstream" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$PREFIX" > "$WORK/downstream.log" 2>&1 ||
  { cat "$WORK/downstream.log"; fail "configuring the downstream project"; }
cmake --build "$WORK/downstream" > "$WORK/downstream.log" 2>&1 || { cat "$WORK/downstream.log"; fail "building the downstream project"; }
# The installed programs find the plugin through their run path ($ORIGIN-relative).
if [ -f "$BUILD/src/mvf/libmvf_dope.so" ]; then
  for program in "$MVF" "$PREFIX/$PYTHON_DIR"/mvfusion.*.so; do
    runpath=$(readelf -d "$program" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')
    [ -f "${runpath/\$ORIGIN/$(dirname "$program")}/libmvf_dope.so" ] || fail "$program's run path $runpath has no plugin"
  done
fi
summary=$("$WORK/downstream/read_scene" "$WORK/out/scene_model.json")
[ "$summary" = "8 frames, 2 levels, 2 primitives" ] || fail "the downstream program printed '$summary'"
step "built and ran the downstream project"

frames=$(PYTHONPATH="$PREFIX/$PYTHON_DIR" "$PYTHON" -c \
  "import sys, mvfusion; print(len(mvfusion.load(sys.argv[1]).frames), mvfusion.__file__)" "$WORK/out")
[[ $frames == "8 $PREFIX/$PYTHON_DIR/"* ]] || fail "the installed Python module printed '$frames'"

MAN=$PREFIX/share/man/man1/mvfusion.1
grep -q '^\.SS "mvfusion run"' "$MAN" && grep -q '\\-\\-levels' "$MAN" || fail "$MAN lacks the run command's options"

complete() {  # the words the installed completion offers for a command line whose last word is being typed
  PATH="$PREFIX/bin:$PATH" bash -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _mvfusion
    echo "${COMPREPLY[*]}"' _ "$PREFIX/share/bash-completion/completions/mvfusion" "$@"
}
[ "$(complete mvfusion ru)" = run ] || fail "completion of 'mvfusion ru': $(complete mvfusion ru)"
[ "$(complete mvfusion run --lev)" = --levels ] || fail "completion of 'mvfusion run --lev'"
[ "$(complete mvfusion run --detector '')" = "textured dope files" ] || fail "completion of --detector's choices"
step "Python module, man page, completion"

cpack --config "$BUILD/CPackConfig.cmake" -B "$WORK/packages" > "$WORK/cpack.log" 2>&1 || { cat "$WORK/cpack.log"; fail cpack; }
RUNTIME=$(echo "$WORK"/packages/mvfusion_*.deb)
DOPE=$(echo "$WORK"/packages/mvfusion-dope_*.deb)
DEV=$(echo "$WORK"/packages/libmvfusion-dev_*.deb)
[ -f "$RUNTIME" ] && [ -f "$DEV" ] || fail "cpack made $(ls "$WORK/packages")"
depends=$(dpkg-deb --field "$RUNTIME" Depends)
for package in libopen3d libopencv-core libembree3 libtbb liboctomap python3-numpy 'python3 (>= 3'; do
  [[ $depends == *"$package"* ]] || fail "$RUNTIME does not depend on $package: $depends"
done
[[ $depends != *libtorch* ]] || fail "$RUNTIME depends on libtorch, which only the DOPE plugin needs"
[[ $(dpkg-deb --field "$DEV" Depends) == *"mvfusion (= "*"libopen3d-dev"* ]] || fail "$DEV's dependencies"
contents=$(dpkg-deb --contents "$RUNTIME")
for file in usr/bin/mvfusion "usr/$PYTHON_DIR/mvfusion." usr/share/man/man1/mvfusion.1 \
  usr/share/bash-completion/completions/mvfusion usr/share/doc/mvfusion/copyright; do
  [[ $contents == *"./$file"* ]] || fail "$RUNTIME lacks $file"
done
if [ -f "$BUILD/src/mvf/libmvf_dope.so" ]; then
  [[ $(dpkg-deb --contents "$DOPE") == *./usr/lib/mvfusion/libmvf_dope.so* ]] || fail "$DOPE lacks the plugin"
  [[ $(dpkg-deb --field "$DOPE" Depends) == *"mvfusion (= "*libtorch* ]] || fail "$DOPE's dependencies"
fi
contents=$(dpkg-deb --contents "$DEV")
for file in usr/include/mvfusion/mvf/io/scene_model.h usr/include/mvfusion/mvf/scene/pipeline.h \
  usr/lib/cmake/mvfusion/mvfusionConfig.cmake usr/lib/libmvf_scene.a; do
  [[ $contents == *"./$file"* ]] || fail "$DEV lacks $file"
done
dpkg-deb --extract "$RUNTIME" "$WORK/unpacked"
"$WORK/unpacked/usr/bin/mvfusion" --version > /dev/null || fail "the packaged binary"
PYTHONPATH="$WORK/unpacked/usr/$PYTHON_DIR" "$PYTHON" -c "import mvfusion" || fail "the packaged Python module"
step "the Debian packages"
