# Leaf library of command-line helpers shared by every process main.
add_library(evolve_cli flag_parser.cc progress_bar.cc)
target_include_directories(evolve_cli PUBLIC ${CMAKE_SOURCE_DIR})
