# deploy/: set-up, launchers, the `evolve` front door and its command-line helpers.
add_subdirectory(cli)
add_subdirectory(evolve)
configure_file(lcm-spy.in ${CMAKE_BINARY_DIR}/lcm-spy @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
