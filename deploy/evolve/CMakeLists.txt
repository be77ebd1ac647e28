# deploy/evolve/: the `evolve` front door (offline jobs and the local launcher of a distributed run).
# cpp-httplib (Debian's libcpp-httplib-dev, a compiled library): `evolve monitor --http`.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# How evolve eval executes a policy by default (eval_execution.h), a library so cli_test links it.
add_library(evolve_eval_execution STATIC eval_execution.cc)
target_include_directories(evolve_eval_execution PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_eval_execution PUBLIC nlohmann_json::nlohmann_json)
# What `evolve monitor` shows, built from a run's traffic, a library so its unit test links it.
add_library(evolve_run_monitor STATIC run_monitor.cc)
target_include_directories(evolve_run_monitor PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_run_monitor PUBLIC evolve_lcm nlohmann_json::nlohmann_json)
add_executable(evolve main.cc cli_common.cc cmd_suites.cc cmd_render.cc cmd_demos.cc cmd_replay.cc cmd_bench.cc cmd_sft.cc cmd_eval.cc cmd_critic_train.cc cmd_critic_eval.cc cmd_ttt_local.cc cmd_ttt.cc ttt_launch.cc cmd_bench_ttt.cc cmd_monitor.cc cmd_stop.cc cmd_netcheck.cc dashboard_server.cc cmd_keys.cc cmd_bench_auth.cc cmd_bench_learner.cc cmd_audit.cc gnuplot.cc cmd_doctor.cc cmd_experiment.cc experiment_runner.cc experiment_report.cc)
target_link_libraries(evolve PRIVATE evolve_cpu_check evolve_eval_execution evolve_run_monitor evolve_experiment_spec evolve_ttt evolve_run_config evolve_wire evolve_lcm evolve_critic_pool evolve_critic_train evolve_critic evolve_validation evolve_rollout evolve_sft evolve_policy evolve_sim evolve_cli nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio PkgConfig::HTTPLIB)
target_include_directories(evolve PRIVATE ${OpenCV_INCLUDE_DIRS} ${CMAKE_BINARY_DIR})  # evolve_cpu_features.h for evolve doctor
set_target_properties(evolve PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# cmd_bench.cc times the large-GEMM reference the critic's rate is compared with: compiled on
# its own, as the network library's code is (see EVOLVE_UNITY_BUILD), and at -O2 whatever
# EVOLVE_ORCHESTRATION_OPT says.
set_source_files_properties(cmd_bench.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON COMPILE_OPTIONS -O2)
add_dependencies(evolve evolve-critic evolve-actor evolve-learner evolve-coordinator)
