# DDS end to end: gaitoptd, gaitopt-listen, gaitopt-play and the two helper programs
# below in separate processes, driven by dds_test.py. Added from the top level after server/
# and clients/, since it uses their targets and api/dds's fastddsgen function.
if(GAITOPT_BUILD_TESTS)
  find_package(nlohmann_json 3.11 REQUIRED)
  # The ROS 2 subscriber is built from an IDL of its own (not gaitopt's).
  set(ros2_generated)
  gaitopt_generate_dds_types(ros2_generated ros2_trajectory_msgs.idl)
  set_source_files_properties(${ros2_generated} PROPERTIES COMPILE_OPTIONS "-w")
  add_executable(ros2_listener ros2_listener.cpp ${ros2_generated})
  target_include_directories(ros2_listener PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_link_libraries(ros2_listener PRIVATE fastrtps fastcdr nlohmann_json::nlohmann_json)

  add_executable(publish_large_trajectory publish_large_trajectory.cpp)
  target_link_libraries(publish_large_trajectory PRIVATE gaitopt_server)

  add_test(NAME gaitopt_dds
           COMMAND ${GAITOPT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/dds_test.py)
  # A guard against a hang: about a minute here, 12 to 15 minutes under ThreadSanitizer.
  set_tests_properties(gaitopt_dds PROPERTIES TIMEOUT 1800 ENVIRONMENT
      "GAITOPTD=$<TARGET_FILE:gaitoptd>;GAITOPT=$<TARGET_FILE:gaitopt>;GAITOPT_LISTEN=$<TARGET_FILE:gaitopt-listen>;GAITOPT_PLAY=$<TARGET_FILE:gaitopt-play>;ROS2_LISTENER=$<TARGET_FILE:ros2_listener>;PUBLISH_LARGE=$<TARGET_FILE:publish_large_trajectory>;WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/work;GAITOPT_MODELS_DIR=${GAITOPT_MODELS_DIR};SERVICE_TESTS=${PROJECT_SOURCE_DIR}/tests/service")
endif()
