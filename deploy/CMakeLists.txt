# deploy/: set-up, launchers, the `evolve` front door and its command-line helpers.
# Release builds at EVOLVE_ORCHESTRATION_OPT (see the top CMakeLists.txt).
add_compile_options($<$<CONFIG:Release>:${EVOLVE_ORCHESTRATION_OPT}>)
add_subdirectory(cli)
add_subdirectory(evolve)
# deploy/lcm-spy finds build/evolve_lcmtypes.jar itself (EVOLVE_TYPES_JAR overrides).

# deploy/lcm-spy --capture: a class beside lcm.jar's Spy that reads its window and screenshots it.
set(spy_classes ${CMAKE_CURRENT_BINARY_DIR}/spy_classes)
set(spy_jar ${CMAKE_BINARY_DIR}/evolve_spy_capture.jar)
add_custom_command(
  OUTPUT ${spy_jar}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${spy_classes}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -source 8 -target 8 -cp ${LCM_JAR} -d ${spy_classes}
          ${CMAKE_CURRENT_SOURCE_DIR}/spy/SpyCapture.java
  COMMAND ${Java_JAR_EXECUTABLE} cf ${spy_jar} -C ${spy_classes} .
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spy/SpyCapture.java
  COMMENT "evolve_spy_capture.jar")
add_custom_target(evolve_spy_capture ALL DEPENDS ${spy_jar})
