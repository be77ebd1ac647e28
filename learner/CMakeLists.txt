# learner/: the network library, the policy, SFT and (later) GRPO.
add_subdirectory(nn)
add_library(evolve_policy instruction_tokenizer.cc vision_language_encoder.cc vla_policy.cc sft_dataset.cc sft_trainer.cc policy_rollout.cc grpo.cc grpo_loss.cc)
target_include_directories(evolve_policy PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_policy PUBLIC evolve_nn evolve_sim)
