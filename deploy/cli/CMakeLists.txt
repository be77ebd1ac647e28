# deploy/cli/: the command-line helpers every process main shares (flags, progress bar, stop signals, process groups and summaries).
add_library(evolve_cli flag_parser.cc progress_bar.cc run_main.cc stop_signal.cc process_summary.cc process_group.cc)
target_include_directories(evolve_cli PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_cli PUBLIC evolve_nn)  # process summaries are written with nn::AtomicWriteFile

# The flags and set-up shared by the mains of a distributed run's processes.
add_library(evolve_role role_flags.cc)
target_include_directories(evolve_role PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(evolve_role PUBLIC evolve_cli evolve_run_config evolve_lcm)

# The start-up CPU check, linked into every executable (an object library, so the linker
# keeps its constructor), compiled for the x86-64 baseline whatever EVOLVE_ARCH is.
add_library(evolve_cpu_check OBJECT cpu_check.cc)
target_include_directories(evolve_cpu_check PRIVATE ${CMAKE_BINARY_DIR})
target_compile_options(evolve_cpu_check PRIVATE -march=x86-64)
