# tests/: the tests, in folders that mirror the source folders.
include(GoogleTest)

function(evolve_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE evolve_cpu_check GTest::gtest GTest::gtest_main)
  # A GTEST_SKIP shows as skipped in ctest (not as passed), so .ci/run can count it.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

evolve_test(sim_test actor/sim/physics_options_test.cc actor/sim/scenes_test.cc actor/sim/goal_oracle_test.cc actor/sim/sim_env_test.cc
  actor/sim/expert_test.cc actor/sim/init_states_test.cc actor/sim/safety_test.cc)
target_link_libraries(sim_test PRIVATE evolve_sim)

evolve_test(render_test actor/sim/scene_renderer_test.cc)
target_link_libraries(render_test PRIVATE evolve_sim)

evolve_test(dataset_test actor/sim/demo_dataset_test.cc)
target_link_libraries(dataset_test PRIVATE evolve_sim)

evolve_test(lcmtypes_test lcmtypes/lcmtypes_test.cc)
target_link_libraries(lcmtypes_test PRIVATE evolve_lcm)
list(LENGTH EVOLVE_LCM_TYPES num_lcm_types)
target_compile_definitions(lcmtypes_test PRIVATE EVOLVE_NUM_LCM_TYPES=${num_lcm_types})

evolve_test(cli_test deploy/flag_parser_test.cc deploy/progress_bar_test.cc deploy/run_main_test.cc deploy/eval_execution_test.cc)
target_link_libraries(cli_test PRIVATE evolve_cli evolve_eval_execution)

evolve_test(run_monitor_test deploy/run_monitor_test.cc)
target_link_libraries(run_monitor_test PRIVATE evolve_run_monitor)

# The front door's error paths and outputs, through the real binary.
set(EVOLVE_BIN $<TARGET_FILE:evolve>)
add_test(NAME evolve_cli.commands COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/evolve_cli_test.sh ${EVOLVE_BIN} ${CMAKE_SOURCE_DIR}/deploy/lcm-spy)
add_test(NAME evolve_experiment.resumes_after_a_kill COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/experiment_test.sh ${EVOLVE_BIN})
set_tests_properties(evolve_experiment.resumes_after_a_kill PROPERTIES TIMEOUT 600)
add_test(NAME golden.published_numbers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/golden_weights.sh ${EVOLVE_BIN} ${EVOLVE_ARCH})
set_tests_properties(golden.published_numbers PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
add_test(NAME deploy.setup_refuses_an_unknown_option COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/setup_options_test.sh ${CMAKE_SOURCE_DIR}/deploy/setup.sh)
set_tests_properties(evolve_cli.commands PROPERTIES TIMEOUT 600
  ENVIRONMENT EVOLVE_TYPES_JAR=${CMAKE_BINARY_DIR}/evolve_lcmtypes.jar)

evolve_test(nn_test learner/nn_test.cc learner/sharded_gradient_test.cc learner/parallel_chunks_test.cc)
target_link_libraries(nn_test PRIVATE evolve_nn)

evolve_test(policy_test learner/policy_test.cc)
target_link_libraries(policy_test PRIVATE evolve_sft)

evolve_test(rollout_test actor/policy_rollout_test.cc actor/lockstep_rollouts_test.cc actor/rollout_replay_test.cc actor/rollout_audit_test.cc
  actor/replay_cache_test.cc)
target_link_libraries(rollout_test PRIVATE evolve_rollout)

evolve_test(critic_failures_test actor/critic_failures_test.cc actor/policy_critic_rollouts_test.cc actor/validation_set_test.cc
  actor/takeover_recorder_test.cc)
target_link_libraries(critic_failures_test PRIVATE evolve_validation)

evolve_test(progress_test critic/progress_estimator_test.cc critic/detection_metrics_test.cc critic/critic_ensemble_test.cc critic/predicate_progress_test.cc)
target_link_libraries(progress_test PRIVATE evolve_progress)

evolve_test(critic_test critic/progress_critic_test.cc critic/pair_scorer_test.cc)
target_link_libraries(critic_test PRIVATE evolve_critic_train)

evolve_test(grpo_test learner/grpo_test.cc)
target_link_libraries(grpo_test PRIVATE evolve_policy)
evolve_test(demo_anchor_test learner/demo_anchor_test.cc)
target_link_libraries(demo_anchor_test PRIVATE evolve_policy)

evolve_test(ttt_test coordinator/local_ttt_test.cc)
target_link_libraries(ttt_test PRIVATE evolve_ttt)

evolve_test(lcm_names_test lcmtypes/lcm_names_test.cc)
target_link_libraries(lcm_names_test PRIVATE evolve_lcm)

evolve_test(critic_pool_test critic/critic_pool_test.cc)
target_link_libraries(critic_pool_test PRIVATE evolve_critic_pool)
target_compile_definitions(critic_pool_test PRIVATE EVOLVE_CRITIC_BIN="$<TARGET_FILE:evolve-critic>")
add_dependencies(critic_pool_test evolve-critic)

evolve_test(delivery_test lcmtypes/delivery_test.cc)
target_link_libraries(delivery_test PRIVATE evolve_lcm)

evolve_test(ttt_config_test coordinator/ttt_config_test.cc)
target_link_libraries(ttt_config_test PRIVATE evolve_run_config)

evolve_test(wire_test learner/wire_test.cc learner/rollout_log_test.cc)
target_link_libraries(wire_test PRIVATE evolve_wire)

# The distributed system through `evolve ttt`: real processes over udpm://.
evolve_test(distributed_test coordinator/distributed_test.cc)
target_link_libraries(distributed_test PRIVATE evolve_cli evolve_critic evolve_policy evolve_lcm evolve_wire nlohmann_json::nlohmann_json)
target_compile_definitions(distributed_test PRIVATE EVOLVE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  EVOLVE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(distributed_test evolve evolve-critic evolve-actor evolve-learner evolve-coordinator)

# A Java subscriber that decodes a live run with Debian's lcm.jar and the types jar.
set(decode_run_classes ${CMAKE_CURRENT_BINARY_DIR}/java)
add_custom_command(
  OUTPUT ${decode_run_classes}/DecodeRun.class
  COMMAND ${CMAKE_COMMAND} -E make_directory ${decode_run_classes}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -source 8 -target 8 -cp ${LCM_JAR}:${CMAKE_BINARY_DIR}/evolve_lcmtypes.jar
          -d ${decode_run_classes} ${CMAKE_CURRENT_SOURCE_DIR}/java/DecodeRun.java
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/java/DecodeRun.java evolve_lcmtypes_gen
  COMMENT "DecodeRun.class")
add_custom_target(decode_run_java ALL DEPENDS ${decode_run_classes}/DecodeRun.class)
add_dependencies(distributed_test decode_run_java)
target_compile_definitions(distributed_test PRIVATE
  EVOLVE_JAVA_CLASSPATH="${LCM_JAR}:${CMAKE_BINARY_DIR}/evolve_lcmtypes.jar:${decode_run_classes}"
  EVOLVE_JAVA="${Java_JAVA_EXECUTABLE}"
  EVOLVE_LCM_SPY="${CMAKE_SOURCE_DIR}/deploy/lcm-spy"
  EVOLVE_BUILD_DIR="${CMAKE_BINARY_DIR}"
  EVOLVE_FIGURES_OUT="${CMAKE_CURRENT_BINARY_DIR}/figures")
add_dependencies(distributed_test evolve_spy_capture)

# The lcmtypes decoders under libFuzzer (clang) for a bounded time.
find_program(CLANGXX clang++)
if(CLANGXX)
  add_test(NAME fuzz.lcm_decoders COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${CMAKE_SOURCE_DIR}
           ${CMAKE_BINARY_DIR}/lcmtypes/cpp 20)
  set_tests_properties(fuzz.lcm_decoders PROPERTIES TIMEOUT 300)
endif()

evolve_test(auth_test lcmtypes/auth_test.cc)
target_link_libraries(auth_test PRIVATE evolve_lcm)

# The folder layers (DESIGN.md section 7): no folder includes one above it.
add_test(NAME layout.include_order COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_include_order.sh ${CMAKE_SOURCE_DIR})
add_test(NAME layout.include_order_catches_an_upward_include
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_include_order.sh --self-test ${CMAKE_SOURCE_DIR})
add_test(NAME layout.learner_and_critic_link_no_simulator
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_no_simulator_links.sh ${CMAKE_BINARY_DIR})

evolve_test(atomic_file_test learner/atomic_file_test.cc)
target_link_libraries(atomic_file_test PRIVATE evolve_nn)

evolve_test(resend_test lcmtypes/resend_coalescer_test.cc)
target_link_libraries(resend_test PRIVATE evolve_learner)

evolve_test(run_plan_test coordinator/run_plan_test.cc)
target_link_libraries(run_plan_test PRIVATE evolve_plan)

evolve_test(experiment_spec_test coordinator/experiment_spec_test.cc)
target_link_libraries(experiment_spec_test PRIVATE evolve_experiment_spec)
