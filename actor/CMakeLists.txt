# actor/: the simulator, the benchmark scenes, rendering, experts and demonstration files.
add_library(evolve_sim
  mjcf_builder.cc suites.cc sim_env.cc goal_oracle.cc scripted_expert.cc
  egl_context.cc scene_renderer.cc demo_dataset.cc expert_recorder.cc)
target_include_directories(evolve_sim PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(evolve_sim PUBLIC mujoco::mujoco PkgConfig::EGL OpenGL::OpenGL ${HDF5_C_LIBRARIES})
