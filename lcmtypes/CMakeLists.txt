# lcmtypes/: the message types (C++ from lcm-gen --cpp-std=c++11, and a Java jar for lcm-spy, from *.lcm) and LCM delivery (URLs, channels, chunking, retransmission, authentication).
file(GLOB lcm_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(cpp_out ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(java_out ${CMAKE_CURRENT_BINARY_DIR}/java)
set(hpps "")
set(javas "")
set(type_names "")
foreach(f ${lcm_files})
  get_filename_component(name ${f} NAME_WE)
  list(APPEND hpps ${cpp_out}/evolve/${name}.hpp)
  list(APPEND javas ${java_out}/evolve/${name}.java)
  list(APPEND type_names ${name})
endforeach()
set(EVOLVE_LCM_TYPES ${type_names} CACHE INTERNAL "lcm type names")

add_custom_command(
  OUTPUT ${hpps}
  COMMAND lcm-gen --cpp --cpp-std=c++11 --cpp-hpath ${cpp_out} ${lcm_files}
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/harden_decoders.sh ${hpps}
  DEPENDS ${lcm_files} ${CMAKE_CURRENT_SOURCE_DIR}/harden_decoders.sh
  COMMENT "lcm-gen C++")
add_custom_command(
  OUTPUT ${javas}
  COMMAND lcm-gen --java --jpath ${java_out} ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen Java")

set(LCM_JAR /usr/share/java/lcm.jar CACHE FILEPATH "Debian's lcm.jar")
set(types_jar ${CMAKE_BINARY_DIR}/evolve_lcmtypes.jar)
add_custom_command(
  OUTPUT ${types_jar}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/classes
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/classes
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -source 8 -target 8 -cp ${LCM_JAR}
          -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${javas}
  COMMAND ${Java_JAR_EXECUTABLE} cf ${types_jar} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
  DEPENDS ${javas}
  COMMENT "evolve_lcmtypes.jar")

add_custom_target(evolve_lcmtypes_gen DEPENDS ${hpps} ${types_jar})
add_library(evolve_lcmtypes INTERFACE)
add_dependencies(evolve_lcmtypes evolve_lcmtypes_gen)
target_include_directories(evolve_lcmtypes INTERFACE ${cpp_out})
target_link_libraries(evolve_lcmtypes INTERFACE PkgConfig::LCM)

# LCM naming (URL resolution, run-scoped channels) and delivery (chunking, retransmission,
# de-duplication): the one library every role uses to talk.
add_library(evolve_lcm lcm_names.cc chunking.cc retransmit_queue.cc heartbeat_publisher.cc digests.cc message_auth.cc replay_guard.cc role_keys.cc resend_coalescer.cc paced_sender.cc estop_listener.cc)
target_include_directories(evolve_lcm PUBLIC ${CMAKE_SOURCE_DIR})
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
target_link_libraries(evolve_lcm PUBLIC evolve_lcmtypes PkgConfig::SODIUM)
