# actor/: the actor process and what steps scenes with a policy (rollouts, scored rollouts, the critic's validation rollouts); the benchmark itself is in sim/.
add_subdirectory(sim)
# The policy stepping a scene (evaluation and test-time rollouts) and one test-time rollout
# scored by accumulative progress estimation (the actor's job and the single-process loop's
# inner step); and the offline replay of a logged rollout (the audit).
add_library(evolve_rollout policy_rollout.cc scored_rollout.cc lockstep_rollouts.cc rollout_replay.cc rollout_audit.cc replay_cache.cc)
target_include_directories(evolve_rollout PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_rollout PUBLIC evolve_policy evolve_sim evolve_progress)

# The critic's validation set: expert, perturbed-expert and weak-policy rollouts labelled
# by the oracle (offline only); and the critic's training failures (perturbed experts with
# per-frame progress labels, from their own init states); and recovery demonstrations (the
# expert taking over from where the policy left a scene).
add_library(evolve_validation validation_set.cc critic_failures.cc policy_critic_rollouts.cc takeover_recorder.cc)
target_include_directories(evolve_validation PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_validation PUBLIC evolve_rollout)

# evolve-actor: the actor process of a distributed run.
add_library(evolve_actor actor_node.cc job_check.cc frame_publisher.cc)
target_include_directories(evolve_actor PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_actor PUBLIC evolve_rollout evolve_critic_pool evolve_wire evolve_lcm PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(evolve_actor PRIVATE ${OpenCV_INCLUDE_DIRS})
add_executable(evolve-actor actor_main.cc)
target_link_libraries(evolve-actor PRIVATE evolve_cpu_check evolve_actor evolve_role)
set_target_properties(evolve-actor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
