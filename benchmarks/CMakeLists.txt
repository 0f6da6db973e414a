mvf_add_benchmark(synth_benchmark SRCS synth_benchmark.cc DEPS mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(render_benchmark SRCS render_benchmark.cc DEPS mvf_render benchmark::benchmark)
mvf_add_benchmark(pose_benchmark SRCS pose_benchmark.cc DEPS mvf_recon mvf_synth mvf_eval CLI11::CLI11)
mvf_add_benchmark(dense_benchmark SRCS dense_benchmark.cc DEPS mvf_scene mvf_synth mvf_eval CLI11::CLI11)
