cmake_minimum_required(VERSION 3.25)
project(mvfusion VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(MVF_BUILD_TESTS "Build the unit tests" ON)
# Each module library compiles its sources in batches of a few files (CMake's unity build): they
# parse the headers and instantiate the templates of Eigen, Ceres and nlohmann::json once, which
# costs more than their own code (five files of scene/ compile in 29 s instead of 63 s; the whole
# sanitizer build of scripts/sanitize takes 16.5 minutes instead of 22 on two cores). Off for a
# quicker rebuild after an edit of one file. A name at namespace scope of a .cc file (anonymous
# namespace included) must be unique within its library.
option(MVF_UNITY_BUILD "Compile each module library in batches of files" ON)
option(MVF_BUILD_BENCHMARKS "Build the benchmarks" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer for every target (CI runs the tests once so, in a
# build directory of its own: scripts/sanitize).
option(MVF_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# libFuzzer targets of the readers (clang only; scripts/fuzz builds and runs them).
option(MVF_FUZZ "Build the libFuzzer targets in fuzz/" OFF)
if(MVF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MVF_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MVF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# `import mvfusion` (src/mvf/python/, pybind11). Not with the sanitizers: Python would have to
# load their runtime first.
option(MVF_PYTHON "Build the Python module" ON)
if(MVF_SANITIZE OR MVF_FUZZ)
  set(MVF_PYTHON OFF)
endif()
if(MVF_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the module libraries link into the Python module
  if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
    set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, which python3-pybind11 and python3-numpy serve
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Open3D REQUIRED)
find_package(Ceres REQUIRED)
find_package(octomap REQUIRED)
find_package(fcl 0.7 REQUIRED)  # the grasps' collision checks
find_package(mujoco 2.2 REQUIRED)  # the grasps' simulated evaluation
# The importers of robot recordings (src/mvf/import/): sqlite3 and the chunk codecs of bags.
find_package(yaml-cpp REQUIRED)
find_package(TinyGLTF REQUIRED)  # OUT/scene.glb
find_package(SQLite3 REQUIRED)
find_package(BZip2 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# libtorch (CPU here, CUDA where the user's build has it) for the DOPE detector; without it the
# rest builds and the "dope" detector is reported as not in this build.
option(MVF_WITH_DOPE "Build the DOPE network (needs libtorch)" ON)
if(MVF_WITH_DOPE)
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    message(STATUS "libtorch not found: building without the DOPE detector")
    set(MVF_WITH_DOPE OFF)
  endif()
endif()
if(MVF_WITH_DOPE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the module libraries also link into the DOPE module
endif()

include(GNUInstallDirs)
# Where `cmake --install` puts the DOPE plugin (src/mvf/CMakeLists.txt): a folder of its own, as
# plugins go on Debian. Programs of the build tree find it in the build's src/mvf/.
set(MVF_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/mvfusion)
set(CMAKE_BUILD_RPATH ${PROJECT_BINARY_DIR}/src/mvf)
include(cmake/mvf.cmake)
if(MVF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(MVF_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(src/mvf)
if(MVF_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(MVF_FUZZ)
  add_subdirectory(fuzz)
endif()
include(cmake/install.cmake)
