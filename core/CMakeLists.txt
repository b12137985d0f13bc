# core: the robot model, dynamics, gait problem and solver. Pure computation: no files,
# sockets, JSON, threads or global state.
add_library(gaitopt_core
  model/model.cpp
  model/urdf_parser.cpp
  dynamics/workspace.cpp
  dynamics/kinematics.cpp
  dynamics/contact_kinematics.cpp
  dynamics/contact_solve.cpp
  dynamics/rnea.cpp
  dynamics/rnea_derivatives.cpp
  dynamics/crba.cpp
  dynamics/inertia_factorization.cpp
  dynamics/flight_dynamics.cpp
  dynamics/support_dynamics.cpp
  dynamics/hybrid_dynamics.cpp
  dynamics/impact_map.cpp
  dynamics/energy.cpp
  problem/gait_problem.cpp
  problem/control_nodes.cpp
  problem/landing_state.cpp
  problem/bolza_dynamics.cpp
  problem/takeoff_continuity.cpp
  problem/running_cost.cpp
  problem/physical_penalty.cpp
  solver/sundials_handles.cpp
  solver/sundials_vector_ops.cpp
  solver/adjoint_gradient.cpp
  solver/adjoint_callbacks.cpp
  solver/adjoint_forward.cpp
  solver/adjoint_backward.cpp
  solver/minimizer.cpp
  solver/gait_objective.cpp
  solver/continuity_restoration.cpp
  solver/periodic_objective.cpp
  solver/initial_guess.cpp
  solver/gait_solver.cpp
  result/step_sampler.cpp
  result/step_validity.cpp
)
target_include_directories(gaitopt_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(SUNDIALS 6.4 REQUIRED)
target_link_libraries(gaitopt_core PUBLIC Eigen3::Eigen PRIVATE urdfdom::urdfdom_model SUNDIALS::cvodes)
target_compile_options(gaitopt_core PRIVATE -O3)


if(GAITOPT_BUILD_TESTS)
  # Unit tests beside the algorithms they check.
  foreach(test
      model/urdf_parser_test
      dynamics/crba_test
      dynamics/inertia_factorization_test
      dynamics/contact_kinematics_test
      dynamics/rnea_derivatives_test
      dynamics/flight_dynamics_test
      dynamics/support_dynamics_test
      dynamics/hybrid_dynamics_test
      dynamics/impact_map_test
      dynamics/energy_test
      problem/gait_problem_test
      problem/physical_penalty_test
      solver/sundials_vector_ops_test
      solver/adjoint_gradient_test
      solver/minimizer_test
      solver/gait_objective_test
      solver/gait_solver_test
      result/step_sampler_test)
    get_filename_component(name ${test} NAME)
    gaitopt_add_test(${name} SOURCES ${test}.cpp LIBS gaitopt_test_support)
  endforeach()
endif()
