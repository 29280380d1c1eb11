# One binary, one cmd_<name>.cc per subcommand (each registers itself).
file(GLOB COPLANAR_COMMAND_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(coplanar main.cc command.cc flag_names.cc option_file.cc
  track_flags.cc solve_flags.cc output_flags.cc result_folder.cc
  ${COPLANAR_COMMAND_SOURCES})
foreach(module IN LISTS COPLANAR_MODULES)
  if(TARGET coplanar_${module})
    target_link_libraries(coplanar PRIVATE coplanar_${module})
  endif()
endforeach()
target_include_directories(coplanar PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
