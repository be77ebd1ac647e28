# coordinator/: the run's plan (horizon stages, jobs, liveness), its configuration, the coordinator process and the single-process TTT loop.
# Release builds at EVOLVE_ORCHESTRATION_OPT (see the top CMakeLists.txt).
add_compile_options($<$<CONFIG:Release>:${EVOLVE_ORCHESTRATION_OPT}>)
add_library(evolve_ttt local_ttt.cc)
target_include_directories(evolve_ttt PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_ttt PUBLIC evolve_critic evolve_rollout evolve_run_config)

# The run's configuration (read by every process of a distributed run).
add_library(evolve_run_config ttt_config.cc)
target_include_directories(evolve_run_config PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_run_config PUBLIC evolve_tasks evolve_progress)

# The paper's experiments as plain data (evolve experiment runs them).
add_library(evolve_experiment_spec experiment_spec.cc)
target_include_directories(evolve_experiment_spec PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_experiment_spec PUBLIC nlohmann_json::nlohmann_json)

# The plan as pure logic (no LCM transport, an explicit clock) and its persistence.
add_library(evolve_plan run_plan.cc coordinator_state.cc)
target_include_directories(evolve_plan PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_plan PUBLIC evolve_run_config evolve_lcmtypes evolve_nn nlohmann_json::nlohmann_json)

# evolve-coordinator: the LCM wiring of the plan.
add_library(evolve_coordinator coordinator_node.cc)
target_include_directories(evolve_coordinator PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_coordinator PUBLIC evolve_plan evolve_lcm)
add_executable(evolve-coordinator coordinator_main.cc)
target_link_libraries(evolve-coordinator PRIVATE evolve_cpu_check evolve_coordinator evolve_role)
set_target_properties(evolve-coordinator PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
