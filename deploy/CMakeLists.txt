# deploy/: set-up, launchers, the `evolve` front door and its command-line helpers.
add_subdirectory(cli)
add_subdirectory(evolve)
# deploy/lcm-spy finds build/evolve_lcmtypes.jar itself (EVOLVE_TYPES_JAR overrides).
