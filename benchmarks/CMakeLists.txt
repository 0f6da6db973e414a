mvf_add_benchmark(synth_benchmark SRCS synth_benchmark.cc DEPS mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(render_benchmark SRCS render_benchmark.cc DEPS mvf_render benchmark::benchmark)
mvf_add_benchmark(pose_benchmark SRCS pose_benchmark.cc generated_scene.cc DEPS mvf_recon mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(dense_benchmark SRCS dense_benchmark.cc generated_scene.cc DEPS mvf_scene mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(primitive_benchmark SRCS primitive_benchmark.cc DEPS mvf_scene mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(object_benchmark SRCS object_benchmark.cc DEPS mvf_scene mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(e2e_benchmark SRCS e2e_benchmark.cc DEPS mvf_scene mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(grasp_benchmark SRCS grasp_benchmark.cc DEPS mvf_scene mvf_grasp_simulation mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(import_benchmark SRCS import_benchmark.cc DEPS mvf_import mvf_synth CLI11::CLI11)
target_compile_definitions(import_benchmark PRIVATE MVF_IMPORT_TESTDATA="${PROJECT_SOURCE_DIR}/src/mvf/import/testdata"
  MVF_IMPORT_WRITERS="${PROJECT_BINARY_DIR}/src/mvf/bag_writers")
if(TARGET bag_writers)  # the npm writers come with the tests
  add_dependencies(import_benchmark bag_writers)
endif()
# compare.py, the A/B tool of docs/benchmarks.md, tested on small result files.
if(MVF_BUILD_TESTS AND Python_EXECUTABLE)
  add_test(NAME benchmarks/compare_test
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/compare_test.py)
endif()
