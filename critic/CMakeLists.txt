# critic/: progress estimation (a pure library), the progress critic model and its training.
add_library(evolve_progress progress_estimator.cc)
target_include_directories(evolve_progress PUBLIC ${CMAKE_SOURCE_DIR})

add_library(evolve_critic progress_critic.cc critic_trainer.cc validation_set.cc)
target_include_directories(evolve_critic PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_critic PUBLIC evolve_policy evolve_progress)
