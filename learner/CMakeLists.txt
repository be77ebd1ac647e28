# learner/: the network library, the policy, SFT and (later) GRPO.
add_subdirectory(nn)
