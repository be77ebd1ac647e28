# actor/sim/: the benchmark (task specs, suites, MJCF scenes, SimEnv, the oracle, EGL rendering, scripted experts, HDF5 demonstrations), below everything that uses it.
# The tasks as plain data (specs, suites, init-state seed ranges): no MuJoCo, so a process
# that only validates a configuration does not link the simulator.
add_library(evolve_tasks suites.cc)
target_include_directories(evolve_tasks PUBLIC ${CMAKE_SOURCE_DIR})

# The simulator, rendering, experts and demonstration files.
add_library(evolve_sim
  physics_options.cc mjcf_builder.cc sim_env.cc goal_oracle.cc scripted_expert.cc
  egl_context.cc scene_renderer.cc demo_dataset.cc expert_recorder.cc safety.cc hold_still.cc)
target_include_directories(evolve_sim PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(evolve_sim PUBLIC evolve_tasks mujoco::mujoco PkgConfig::EGL OpenGL::OpenGL ${HDF5_C_LIBRARIES})
