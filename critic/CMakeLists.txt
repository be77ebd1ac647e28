# critic/: progress estimation (a pure library), and later the critic model and workers.
add_library(evolve_progress progress_estimator.cc)
target_include_directories(evolve_progress PUBLIC ${CMAKE_SOURCE_DIR})
