# actor/: the simulator, the benchmark scenes, rendering, experts and demonstration files.
add_library(evolve_sim
  mjcf_builder.cc suites.cc sim_env.cc goal_oracle.cc scripted_expert.cc
  egl_context.cc scene_renderer.cc demo_dataset.cc expert_recorder.cc)
target_include_directories(evolve_sim PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(evolve_sim PUBLIC mujoco::mujoco PkgConfig::EGL OpenGL::OpenGL ${HDF5_C_LIBRARIES})

# One test-time rollout scored by accumulative progress estimation (the actor's job and the
# single-process loop's inner step).
add_library(evolve_rollout scored_rollout.cc)
target_include_directories(evolve_rollout PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_rollout PUBLIC evolve_policy evolve_progress)

# evolve-actor: the actor process of a distributed run.
add_library(evolve_actor actor_node.cc)
target_include_directories(evolve_actor PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_actor PUBLIC evolve_rollout evolve_critic_pool evolve_wire evolve_lcm)
add_executable(evolve-actor actor_main.cc)
target_link_libraries(evolve-actor PRIVATE evolve_actor evolve_role)
set_target_properties(evolve-actor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
