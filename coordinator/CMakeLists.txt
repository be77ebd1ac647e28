# coordinator/: the run's plan (horizon stages) and the single-process TTT loop.
add_library(evolve_ttt local_ttt.cc)
target_include_directories(evolve_ttt PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_ttt PUBLIC evolve_critic evolve_policy evolve_sim)
