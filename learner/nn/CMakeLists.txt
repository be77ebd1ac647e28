# learner/nn/: the neural-network library (layers with hand-written backward passes over one flat parameter vector); owned by learner/, the critic depends on it.
add_library(evolve_nn atomic_file.cc linear.cc conv2d.cc layer_norm.cc embedding.cc film.cc spatial_softmax.cc
  categorical.cc adam.cc checkpoint.cc sharded_gradient.cc parallel_chunks.cc)
target_include_directories(evolve_nn PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_nn PUBLIC Eigen3::Eigen Threads::Threads)
# The network library and what uses it contract a * b + c into FMA (as when it alone was
# built for x86-64-v3); the rest of the build does not (see the top CMakeLists.txt).
target_compile_options(evolve_nn PUBLIC -ffp-contract=fast)
# conv2d.cc (im2col, the bias) at -O3: its loops vectorise, and its results are those of
# -O2 to the bit (checked on the weights of a short TTT, SFT and critic training). The whole
# library at -O3 was faster still but changed those weights in the last bits, so it is not.
set_source_files_properties(conv2d.cc PROPERTIES COMPILE_OPTIONS -O3)
