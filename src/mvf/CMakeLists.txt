mvf_add_library(util SRCS util/check.cc util/markup.cc util/memory.cc util/options_json.cc util/random.cc util/registry.cc util/text_table.cc util/threads.cc
  DEPS Eigen3::Eigen spdlog::spdlog TBB::tbb nlohmann_json::nlohmann_json)
if(MVF_BUILD_TESTS)
  add_library(mvf_testing STATIC util/test_main.cc)
  target_include_directories(mvf_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(mvf_testing PUBLIC mvf_util GTest::gtest GTest::gmock)
endif()

# util/version.h: the version and a hash of the sources, regenerated whenever a source changes
# (the command reruns when any file under src/ changes; the file is rewritten only when its text
# changes). A library of its own, linked by scene and cli alone, so that a changed source relinks
# only what depends on those.
file(GLOB_RECURSE MVF_ALL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/build_id.cc
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/build_id.cc -P ${PROJECT_SOURCE_DIR}/cmake/build_id.cmake
  DEPENDS ${MVF_ALL_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/build_id.cmake ${PROJECT_SOURCE_DIR}/CMakeLists.txt
  COMMENT "Hashing the sources for the build id")
mvf_add_library(version SRCS ${CMAKE_CURRENT_BINARY_DIR}/build_id.cc DEPS)

mvf_add_test(util/text_table_test DEPS mvf_util)
mvf_add_test(util/options_test DEPS mvf_util)
mvf_add_test(util/memory_test DEPS mvf_util)
mvf_add_test(util/registry_test DEPS mvf_util)
mvf_add_test(util/markup_test DEPS mvf_util)

mvf_add_library(geometry
  SRCS geometry/rigid3d.cc geometry/camera.cc geometry/mesh.cc geometry/primitive.cc
       geometry/cuboid_keypoints.cc geometry/sim3d.cc geometry/sift.cc geometry/pnp.cc
  DEPS mvf_util opencv_core opencv_calib3d opencv_features2d opencv_imgproc)
mvf_add_test(geometry/rigid3d_test DEPS mvf_geometry)
mvf_add_test(geometry/camera_test DEPS mvf_geometry)
mvf_add_test(geometry/mesh_test DEPS mvf_geometry)
mvf_add_test(geometry/primitive_test DEPS mvf_geometry)
mvf_add_test(geometry/sim3d_test DEPS mvf_geometry)
mvf_add_test(geometry/sift_test DEPS mvf_geometry)
mvf_add_test(geometry/pnp_test DEPS mvf_geometry)

mvf_add_library(io
  SRCS io/atomic_file.cc io/file_stamp.cc io/json_fields.cc io/image_io.cc io/mesh_io.cc io/capture.cc
       io/groundtruth.cc io/scene_model.cc io/colmap_text.cc io/detection_io.cc io/bop_format.cc
  DEPS mvf_geometry nlohmann_json::nlohmann_json opencv_imgcodecs tinyobjloader::tinyobjloader
       Open3D::Open3D TBB::tbb)
mvf_add_test(io/capture_test DEPS mvf_io)
mvf_add_test(io/colmap_text_test DEPS mvf_io)
mvf_add_test(io/mesh_io_test DEPS mvf_io)
mvf_add_test(io/scene_model_test DEPS mvf_io)
mvf_add_test(io/detection_io_test DEPS mvf_io)
mvf_add_test(io/groundtruth_test DEPS mvf_io)
mvf_add_test(io/bop_format_test DEPS mvf_io)

# ROS's wire formats and recordings: CDR and ROS 1 messages, MCAP, rosbag2 (sqlite3,
# metadata.yaml), ROS 1 bags, the TF tree.
mvf_add_library(ros
  SRCS ros/ros_messages.cc ros/ros_message_writer.cc ros/tf_buffer.cc ros/decompress.cc ros/mapped_file.cc ros/mcap_bag.cc
       ros/mcap_writer.cc ros/ros2_bag.cc ros/ros1_bag.cc
  DEPS mvf_geometry TBB::tbb yaml-cpp SQLite::SQLite3 BZip2::BZip2 ZLIB::ZLIB PkgConfig::LZ4 PkgConfig::ZSTD)
mvf_add_test(ros/ros_messages_test DEPS mvf_ros)
mvf_add_test(ros/tf_buffer_test DEPS mvf_ros)

# Importers of other tools' recordings (ROS bags, transforms.json, TUM RGB-D, BOP) as captures.
mvf_add_library(import
  SRCS import/capture_folder.cc import/bag_import.cc import/text_captures.cc
  DEPS mvf_io mvf_ros opencv_imgproc TBB::tbb)
mvf_add_test(import/text_captures_test DEPS mvf_import mvf_synth)
mvf_add_test(import/bag_import_test DEPS mvf_import mvf_synth)
if(MVF_BUILD_TESTS)
  # The importer tests' independent writers: Python scripts run by Debian's python3 (rosbag), and
  # the ROS 2 bag writer with its npm packages (versions pinned by package-lock.json), installed
  # beside a copy of the script so that node resolves them.
  find_program(NPM_PROGRAM npm REQUIRED)
  set(BAG_WRITERS_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/import/testdata)
  set(BAG_WRITERS ${CMAKE_CURRENT_BINARY_DIR}/bag_writers)
  add_custom_command(OUTPUT ${BAG_WRITERS}/node_modules/.package-lock.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${BAG_WRITERS}
    COMMAND ${CMAKE_COMMAND} -E copy ${BAG_WRITERS_SOURCE}/package.json ${BAG_WRITERS_SOURCE}/package-lock.json ${BAG_WRITERS}
    COMMAND ${NPM_PROGRAM} ci --no-audit --no-fund --loglevel=error --prefix ${BAG_WRITERS}
    DEPENDS ${BAG_WRITERS_SOURCE}/package.json ${BAG_WRITERS_SOURCE}/package-lock.json
    COMMENT "Installing the bag writers' npm packages (@mcap/core, @foxglove/rosmsg2-serialization)")
  set(BAG_SCRIPTS write_ros2_bag.mjs read_mcap.mjs validate_gltf.mjs)
  list(TRANSFORM BAG_SCRIPTS PREPEND ${BAG_WRITERS}/ OUTPUT_VARIABLE BAG_SCRIPT_COPIES)
  list(TRANSFORM BAG_SCRIPTS PREPEND ${BAG_WRITERS_SOURCE}/ OUTPUT_VARIABLE BAG_SCRIPT_SOURCES)
  add_custom_command(OUTPUT ${BAG_SCRIPT_COPIES}
    COMMAND ${CMAKE_COMMAND} -E copy ${BAG_SCRIPT_SOURCES} ${BAG_WRITERS}
    DEPENDS ${BAG_SCRIPT_SOURCES} ${BAG_WRITERS}/node_modules/.package-lock.json)
  add_custom_target(bag_writers ALL DEPENDS ${BAG_SCRIPT_COPIES})
  foreach(test import_bag_import_test import_text_captures_test)
    target_compile_definitions(${test} PRIVATE MVF_IMPORT_TESTDATA="${BAG_WRITERS_SOURCE}" MVF_IMPORT_WRITERS="${BAG_WRITERS}")
  endforeach()
  add_dependencies(import_bag_import_test bag_writers)
endif()

mvf_add_library(optim SRCS optim/ransac.cc optim/xmeans.cc optim/table_plane.cc DEPS mvf_geometry opencv_imgproc)
mvf_add_test(optim/ransac_test DEPS mvf_optim)
mvf_add_test(optim/xmeans_test DEPS mvf_optim)

mvf_add_library(render SRCS render/render_scene.cc render/renderer.cc
  DEPS mvf_geometry embree TBB::tbb opencv_core)
mvf_add_test(render/renderer_test DEPS mvf_render)

mvf_add_library(synth
  SRCS synth/texture.cc synth/layout.cc synth/camera_path.cc synth/pose_noise.cc synth/known_objects.cc
       synth/synthesize.cc synth/primitive_scene.cc synth/detection_simulator.cc synth/rig_overlay.cc
  DEPS mvf_io mvf_optim mvf_render opencv_imgproc)
mvf_add_test(synth/camera_path_test DEPS mvf_synth)
mvf_add_test(synth/layout_test DEPS mvf_synth)
mvf_add_test(synth/detection_simulator_test DEPS mvf_synth)
mvf_add_test(synth/synthesize_test DEPS mvf_synth mvf_eval)

mvf_add_library(eval
  SRCS eval/camera_errors.cc eval/depth_errors.cc eval/information_limit.cc eval/point_cloud_metrics.cc
       eval/accuracy_curve.cc eval/primitive_metrics.cc eval/pose_metrics.cc eval/detection_rate.cc
  DEPS mvf_geometry Ceres::ceres Open3D::Open3D TBB::tbb)
mvf_add_test(eval/camera_errors_test DEPS mvf_eval)
mvf_add_test(eval/information_limit_test DEPS mvf_eval)
mvf_add_test(eval/point_cloud_metrics_test DEPS mvf_eval)
mvf_add_test(eval/primitive_metrics_test DEPS mvf_eval)
mvf_add_test(eval/pose_metrics_test DEPS mvf_eval)
mvf_add_test(eval/detection_rate_test DEPS mvf_eval)

mvf_add_library(recon
  SRCS recon/features.cc recon/matching.cc recon/tracks.cc recon/bundle_adjustment.cc recon/pose_refinement.cc
       recon/pose_refiner.cc recon/depth_estimator.cc
       recon/colmap_backend.cc recon/view_selection.cc recon/plane_sweep.cc recon/depth_fusion.cc
       recon/dense_reconstruction.cc recon/surface_mesh.cc recon/camera_mask.cc recon/placement_accuracy.cc
       recon/scan_keyframes.cc
  DEPS mvf_io mvf_optim Ceres::ceres opencv_features2d opencv_calib3d opencv_imgproc opencv_video Open3D::Open3D
       TBB::tbb)
# Lets the stereo's per-pixel loops vectorise: square roots without errno, and selects between
# floating-point values without assuming that computing both could trap (nothing here reads the
# floating-point environment).
target_compile_options(mvf_recon PRIVATE -fno-math-errno -fno-trapping-math)
mvf_add_test(recon/features_test DEPS mvf_recon)
mvf_add_test(recon/matching_test DEPS mvf_recon)
mvf_add_test(recon/tracks_test DEPS mvf_recon)
mvf_add_test(recon/camera_mask_test DEPS mvf_recon)
mvf_add_test(recon/bundle_adjustment_test DEPS mvf_recon)
mvf_add_test(recon/pose_refinement_test END_TO_END DEPS mvf_recon mvf_synth mvf_eval)
mvf_add_test(recon/placement_accuracy_test DEPS mvf_recon mvf_synth mvf_eval)
mvf_add_test(recon/scan_keyframes_test END_TO_END DEPS mvf_recon mvf_synth mvf_eval)
mvf_add_test(recon/colmap_backend_test DEPS mvf_recon mvf_synth mvf_eval)
mvf_add_test(recon/view_selection_test DEPS mvf_recon)
mvf_add_test(recon/plane_sweep_test DEPS mvf_recon mvf_synth mvf_eval)
mvf_add_test(recon/depth_fusion_test DEPS mvf_recon mvf_eval)
mvf_add_test(recon/dense_reconstruction_test END_TO_END DEPS mvf_recon mvf_synth mvf_eval)

mvf_add_library(shapes
  SRCS shapes/depth_refinement.cc shapes/primitive_fitting.cc shapes/primitive_segmentation.cc
       shapes/segmenters.cc shapes/footprint_split.cc
       shapes/multiview_voting.cc shapes/primitive_shapes.cc
  DEPS mvf_optim mvf_geometry Ceres::ceres opencv_imgproc Open3D::Open3D TBB::tbb)
mvf_add_test(optim/table_plane_test DEPS mvf_optim mvf_synth)
mvf_add_test(shapes/depth_refinement_test DEPS mvf_shapes mvf_synth)
mvf_add_test(shapes/primitive_fitting_test DEPS mvf_shapes mvf_synth)
mvf_add_test(shapes/primitive_segmentation_test DEPS mvf_shapes mvf_synth)
mvf_add_test(shapes/multiview_voting_test DEPS mvf_shapes mvf_synth)
mvf_add_test(shapes/footprint_split_test DEPS mvf_shapes mvf_synth)
mvf_add_test(shapes/primitive_shapes_test DEPS mvf_shapes mvf_synth mvf_eval)

mvf_add_library(objects
  SRCS objects/object_model.cc objects/cuboid_pnp.cc objects/pose_fusion.cc objects/textured_model_detector.cc
       objects/dope_decoding.cc objects/dope_detector_options.cc objects/point_pair_features.cc
       objects/shape_detector.cc
  DEPS mvf_optim mvf_io mvf_render mvf_eval Ceres::ceres opencv_calib3d opencv_features2d opencv_flann opencv_imgproc TBB::tbb)
mvf_add_test(objects/pose_fusion_test DEPS mvf_objects)
mvf_add_test(objects/dope_decoding_test DEPS mvf_objects)
mvf_add_test(objects/textured_model_detector_test DEPS mvf_objects mvf_synth)
mvf_add_test(objects/shape_detector_test DEPS mvf_objects mvf_synth)
mvf_add_test(objects/point_pair_features_test DEPS mvf_objects)
if(MVF_WITH_DOPE)
  # The DOPE detector is a shared library that Level 3 loads (objects/detectors.cc) only when a run
  # chooses it: libtorch costs every process that links it about a second at start (its operator
  # registrations and most of the 170k symbol relocations), and most runs and every other command
  # never use it.
  add_library(mvf_dope SHARED objects/dope_network.cc objects/dope_detector.cc)
  target_compile_options(mvf_dope PRIVATE ${MVF_WARNINGS} -Wno-restrict)  # GCC 12: false positives in libtorch
  target_link_libraries(mvf_dope PUBLIC mvf_objects ${TORCH_LIBRARIES})
  # Its copies of the module libraries stay its own: the process's are not interposed on them.
  target_link_options(mvf_dope PRIVATE -Wl,-Bsymbolic)
  mvf_add_test(objects/dope_network_test DEPS mvf_dope)
  if(TARGET objects_dope_network_test)
    target_compile_definitions(objects_dope_network_test PRIVATE
      MVF_OBJECTS_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/objects/testdata")
  endif()
endif()
# The detector choice and the whole of Level 3.
mvf_add_library(object_poses SRCS objects/detectors.cc objects/object_poses.cc DEPS mvf_objects)
if(MVF_WITH_DOPE)
  # Loaded by its file name: every program of the build tree finds it through CMAKE_BUILD_RPATH
  # (CMakeLists.txt), installed ones through their install RPATH, a downstream program through
  # the link option below (cmake/install.cmake says where the plugin goes).
  target_compile_definitions(mvf_object_poses PRIVATE MVF_DOPE_LIBRARY="$<TARGET_FILE_NAME:mvf_dope>")
  target_link_libraries(mvf_object_poses PUBLIC ${CMAKE_DL_LIBS})
  target_link_options(mvf_object_poses INTERFACE
    "$<INSTALL_INTERFACE:LINKER:-rpath,$<INSTALL_PREFIX>/${MVF_PLUGIN_INSTALL_DIR}>")
  add_dependencies(mvf_object_poses mvf_dope)
endif()
mvf_add_test(objects/object_poses_test DEPS mvf_object_poses mvf_synth)

# Where the levels meet: known objects over primitives, the dense cloud's labels.
mvf_add_library(integration SRCS integration/integration.cc integration/cloud_labels.cc DEPS mvf_objects)
mvf_add_test(integration/integration_test DEPS mvf_integration)
mvf_add_test(integration/cloud_labels_test DEPS mvf_integration)

# Parallel-jaw grasps of the integrated scene, checked for collisions with FCL.
mvf_add_library(grasp SRCS grasp/gripper.cc grasp/collision_scene.cc grasp/grasp_planner.cc grasp/grasps_json.cc
  DEPS mvf_integration mvf_render fcl)
mvf_add_test(grasp/grasp_planner_test DEPS mvf_grasp)
# Grasps tried in MuJoCo, for the grasp benchmark and tests (the pipeline never simulates).
mvf_add_library(grasp_simulation SRCS grasp/grasp_simulation.cc DEPS mvf_grasp mujoco::mujoco)
mvf_add_test(grasp/grasp_simulation_test DEPS mvf_grasp_simulation)

# The viewer of OUT/index.html: report/viewer/viewer.js and three.js (from npm, versions pinned by
# package-lock.json) bundled by esbuild into one script, embedded in the binary.
find_program(NPM_PROGRAM npm REQUIRED)
set(VIEWER_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/report/viewer)
set(VIEWER_BUILD ${CMAKE_CURRENT_BINARY_DIR}/viewer)
add_custom_command(OUTPUT ${VIEWER_BUILD}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VIEWER_BUILD}
  COMMAND ${CMAKE_COMMAND} -E copy ${VIEWER_SOURCE}/package.json ${VIEWER_SOURCE}/package-lock.json ${VIEWER_BUILD}
  COMMAND ${NPM_PROGRAM} ci --no-audit --no-fund --loglevel=error --prefix ${VIEWER_BUILD}
  DEPENDS ${VIEWER_SOURCE}/package.json ${VIEWER_SOURCE}/package-lock.json
  COMMENT "Installing the viewer's npm packages (three.js, esbuild)")
add_custom_command(OUTPUT ${VIEWER_BUILD}/viewer_bundle.js
  COMMAND ${CMAKE_COMMAND} -E copy ${VIEWER_SOURCE}/viewer.js ${VIEWER_BUILD}/viewer.js
  COMMAND ${VIEWER_BUILD}/node_modules/.bin/esbuild ${VIEWER_BUILD}/viewer.js --bundle --minify --format=iife
          --log-level=warning --outfile=${VIEWER_BUILD}/viewer_bundle.js
  DEPENDS ${VIEWER_SOURCE}/viewer.js ${VIEWER_BUILD}/node_modules/.package-lock.json
  COMMENT "Bundling the viewer")
# The glTF export's browser check (export/gltf_export_test.cc): three.js's GLTFLoader in one script.
add_custom_command(OUTPUT ${VIEWER_BUILD}/gltf_check_bundle.js
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/export/testdata/gltf_check.js ${VIEWER_BUILD}/gltf_check.js
  COMMAND ${VIEWER_BUILD}/node_modules/.bin/esbuild ${VIEWER_BUILD}/gltf_check.js --bundle --minify --format=iife
          --log-level=warning --outfile=${VIEWER_BUILD}/gltf_check_bundle.js
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/export/testdata/gltf_check.js ${VIEWER_BUILD}/node_modules/.package-lock.json
  COMMENT "Bundling the glTF browser check")
add_custom_command(OUTPUT ${VIEWER_BUILD}/viewer_bundle.cc
  COMMAND ${CMAKE_COMMAND} -DINPUT=${VIEWER_BUILD}/viewer_bundle.js -DOUTPUT=${VIEWER_BUILD}/viewer_bundle.cc
          -DSYMBOL=kViewerScript -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${VIEWER_BUILD}/viewer_bundle.js ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake)

# The pages of a run: the viewer (index.html), the report (report.html), and the evaluation
# against the ground truth that `eval` adds to them.
mvf_add_library(report SRCS report/evaluation.cc report/pages.cc report/report.cc report/viewer.cc report/html.cc
  ${VIEWER_BUILD}/viewer_bundle.cc
  DEPS mvf_integration mvf_grasp mvf_render mvf_eval)
# The generated bundle is one large string: alone, so that a change of the viewer rebuilds only it.
set_source_files_properties(${VIEWER_BUILD}/viewer_bundle.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
mvf_add_test(report/pages_test DEPS mvf_report mvf_synth)

# The exports of a scene: planner files (MoveIt, URDF, OctoMap), glTF, MCAP, BOP. The only
# library that links ROS's writers, TinyGLTF and OctoMap.
mvf_add_library(export SRCS export/planner_exports.cc export/gltf_export.cc export/mcap_export.cc export/bop_export.cc
  DEPS mvf_integration mvf_grasp mvf_ros TinyGLTF::TinyGLTF octomap)
mvf_add_test(export/planner_exports_test DEPS mvf_export)
if(MVF_BUILD_TESTS)  # the URDF is read back by liburdfdom, the parser of ROS and Gazebo
  pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
  target_link_libraries(export_planner_exports_test PRIVATE PkgConfig::URDFDOM)
endif()
mvf_add_test(export/mcap_export_test DEPS mvf_export mvf_synth)
mvf_add_test(export/bop_export_test DEPS mvf_export mvf_synth)
mvf_add_test(export/gltf_export_test DEPS mvf_export)
if(MVF_BUILD_TESTS)  # read the exported files with @mcap/core and gltf-validator (the bag writers' npm packages)
  foreach(test export_mcap_export_test export_gltf_export_test)
    target_compile_definitions(${test} PRIVATE MVF_IMPORT_WRITERS="${BAG_WRITERS}")
    add_dependencies(${test} bag_writers)
  endforeach()
  add_custom_target(gltf_check DEPENDS ${VIEWER_BUILD}/gltf_check_bundle.js)
  add_dependencies(export_gltf_export_test gltf_check)
  target_compile_definitions(export_gltf_export_test PRIVATE MVF_GLTF_CHECK="${VIEWER_BUILD}/gltf_check_bundle.js")
endif()

# `mvfusion run`: the levels as stages, their caches, the integration and the outputs.
mvf_add_library(scene SRCS scene/pipeline_options.cc scene/pipeline.cc scene/level_stage.cc scene/level1_stage.cc
  scene/level2_stage.cc scene/level3_stage.cc scene/grasp_stage.cc scene/run_outputs.cc scene/run_result.cc
  scene/stage_cache.cc
  DEPS mvf_recon mvf_shapes mvf_object_poses mvf_report mvf_export mvf_grasp mvf_version)
mvf_add_test(scene/stage_cache_test DEPS mvf_scene)
mvf_add_test(scene/pipeline_options_test DEPS mvf_scene mvf_synth)
mvf_add_test(scene/backend_registration_test DEPS mvf_scene mvf_synth)
mvf_add_test(scene/pipeline_test END_TO_END DEPS mvf_scene mvf_synth mvf_eval)

add_executable(mvfusion
  cli/main.cc cli/common.cc cli/progress_display.cc cli/synth_command.cc cli/run_command.cc
  cli/eval_command.cc cli/demo_command.cc cli/colmap_commands.cc cli/import_commands.cc cli/export_commands.cc cli/options_command.cc)
target_compile_options(mvfusion PRIVATE ${MVF_WARNINGS})
target_link_libraries(mvfusion PRIVATE mvf_scene mvf_synth mvf_eval mvf_import CLI11::CLI11)
set_target_properties(mvfusion PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
  UNITY_BUILD ${MVF_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 6)
if(MVF_BUILD_TESTS)
  add_test(NAME cli/cli_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:mvfusion> ${BAG_WRITERS})
  set_tests_properties(cli/cli_test PROPERTIES LABELS end_to_end)
endif()

# `import mvfusion`: build/python/mvfusion*.so (PYTHONPATH=build/python), tested with pytest.
if(MVF_PYTHON)
  pybind11_add_module(mvfusion_python NO_EXTRAS python/mvfusion_module.cc)  # no LTO: it relinks every library serially
  set_target_properties(mvfusion_python PROPERTIES OUTPUT_NAME mvfusion LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_compile_options(mvfusion_python PRIVATE ${MVF_WARNINGS})
  target_link_libraries(mvfusion_python PRIVATE mvf_scene)
  if(MVF_BUILD_TESTS)
    add_test(NAME python/test_mvfusion
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/tests)
    set_tests_properties(python/test_mvfusion PROPERTIES TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MVFUSION_BINARY=$<TARGET_FILE:mvfusion>")
  endif()
endif()
