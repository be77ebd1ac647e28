# critic/: progress estimation (pure logic), the progress critic model and its training, and the critic worker pool over LCM.
add_library(evolve_progress progress_estimator.cc detection_metrics.cc critic_ensemble.cc predicate_progress.cc)
target_include_directories(evolve_progress PUBLIC ${CMAKE_SOURCE_DIR})

# The critic model: no simulator (evolve-critic links neither MuJoCo nor EGL nor HDF5).
add_library(evolve_critic progress_critic.cc encoding_cache.cc pair_scorer.cc ensemble_scorer.cc critic_checkpoints.cc)
target_include_directories(evolve_critic PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_critic PUBLIC evolve_policy evolve_progress)

# Training the critic from demonstration files.
add_library(evolve_critic_train critic_trainer.cc)
target_include_directories(evolve_critic_train PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_critic_train PUBLIC evolve_critic evolve_sft)

# The critic pool over LCM: worker, client, and the evolve-critic process.
add_library(evolve_critic_pool critic_worker.cc critic_client.cc)
target_include_directories(evolve_critic_pool PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_critic_pool PUBLIC evolve_critic evolve_lcm)
add_executable(evolve-critic critic_main.cc)
target_link_libraries(evolve-critic PRIVATE evolve_cpu_check evolve_critic_pool evolve_cli evolve_run_config)
set_target_properties(evolve-critic PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
