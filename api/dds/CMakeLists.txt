# The DDS types, generated from their IDL at build time by fastddsgen (the IDL is the source of
# truth), and what server and clients share about DDS: the participant and QoS settings and the
# samples made from a result. Depends on api.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# gaitopt_generate_dds_types(VAR IDL...): runs fastddsgen on each IDL into the binary folder and
# appends the generated sources to VAR. Used here and by the tests' independent ROS 2 IDL.
function(gaitopt_generate_dds_types var)
  set(sources ${${var}})
  foreach(idl ${ARGN})
    get_filename_component(name ${idl} NAME_WE)
    get_filename_component(idl_abs ${idl} ABSOLUTE)
    set(out ${CMAKE_CURRENT_BINARY_DIR}/generated)
    set(generated ${out}/${name}.cxx ${out}/${name}.h ${out}/${name}PubSubTypes.cxx
                  ${out}/${name}PubSubTypes.h)
    add_custom_command(
      OUTPUT ${generated}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
      COMMAND ${FASTDDSGEN} -replace -d ${out} ${idl_abs}
      DEPENDS ${idl_abs}
      COMMENT "fastddsgen ${name}.idl"
      VERBATIM)
    list(APPEND sources ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx)
  endforeach()
  set(${var} ${sources} PARENT_SCOPE)
endfunction()

set(GAITOPT_DDS_GENERATED)
gaitopt_generate_dds_types(GAITOPT_DDS_GENERATED gaitopt.idl ros2_joint_trajectory.idl)
# Generated code is not ours to fix: no warnings from it.
set_source_files_properties(${GAITOPT_DDS_GENERATED} PROPERTIES COMPILE_OPTIONS "-w")
add_library(gaitopt_dds ${GAITOPT_DDS_GENERATED} dds_settings.cpp trajectory_samples.cpp)
target_include_directories(gaitopt_dds PUBLIC ${PROJECT_SOURCE_DIR}
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(gaitopt_dds PUBLIC gaitopt_api fastrtps fastcdr)

if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(trajectory_samples_test SOURCES trajectory_samples_test.cpp LIBS gaitopt_dds)
endif()
