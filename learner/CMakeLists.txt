# learner/: the policy, its network input, SFT, GRPO, the wire formats and the learner process; the network library is in nn/.
add_subdirectory(nn)
# The policy, the network input, GRPO advantages, loss and group update, and the rollout
# record: no simulator, so evolve-learner links neither MuJoCo nor EGL nor HDF5.
add_library(evolve_policy instruction_tokenizer.cc vision_language_encoder.cc observation.cc vla_policy.cc
  grpo.cc grpo_loss.cc grpo_update.cc demo_frames.cc demo_anchor.cc)
target_include_directories(evolve_policy PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_policy PUBLIC evolve_nn evolve_tasks)

# Supervised finetuning from HDF5 demonstrations (reads them through the benchmark layer).
add_library(evolve_sft sft_dataset.cc sft_trainer.cc sft_schedule.cc)
target_include_directories(evolve_sft PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_sft PUBLIC evolve_policy evolve_sim)

# What travels between learner and actors: rollouts (rollout_t) and weight broadcasts; and
# the run's rollout log (what the offline audit replays).
add_library(evolve_wire rollout_codec.cc weights_payload.cc rollout_log.cc)
target_include_directories(evolve_wire PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_wire PUBLIC evolve_policy evolve_lcmtypes)

# evolve-learner: the GRPO learner process of a distributed run.
add_library(evolve_learner learner_node.cc)
target_include_directories(evolve_learner PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_learner PUBLIC evolve_wire evolve_lcm)
add_executable(evolve-learner learner_main.cc)
target_link_libraries(evolve-learner PRIVATE evolve_cpu_check evolve_learner evolve_role)
set_target_properties(evolve-learner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# observation.cc (the frames' down-sampling, per pair in the critic) at -O3, as conv2d.cc:
# its loops vectorise and its values are those of -O2 to the bit.
set_source_files_properties(observation.cc PROPERTIES COMPILE_OPTIONS -O3)
