find_package(GTest REQUIRED)
include(GoogleTest)

function(amflat_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE amflat_sim GTest::gtest_main amflat_warnings)
  target_compile_definitions(${name} PRIVATE
    AMFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AMFLAT_BINARY_DIR="${PROJECT_BINARY_DIR}"
    AMFLAT_EXECUTABLE="$<TARGET_FILE:amflat>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

amflat_test(test_scene_loader test_scene_loader.cpp)
amflat_test(test_dynamics_agreement test_dynamics_agreement.cpp)
amflat_test(test_joint_placement test_joint_placement.cpp)
amflat_test(test_urdf test_urdf.cpp)
target_link_libraries(test_urdf PRIVATE amflat_plan)
amflat_test(test_urdf_shapes test_urdf_shapes.cpp)
target_link_libraries(test_urdf_shapes PRIVATE amflat_plan amflat_collision fcl ccd)
add_dependencies(test_urdf_shapes amflat)
amflat_test(test_simulation test_simulation.cpp)
amflat_test(test_io test_io.cpp)
amflat_test(test_cli test_cli.cpp)
add_dependencies(test_cli amflat)
target_compile_definitions(test_cli PRIVATE AMFLAT_TEST_VERSION="${PROJECT_VERSION}")

# The installed package works for a downstream CMake project.
add_test(NAME install_consumer COMMAND ${CMAKE_COMMAND}
  -DBINARY_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
amflat_test(test_flatness_map test_flatness_map.cpp)
amflat_test(test_flatness_inverse test_flatness_inverse.cpp)
amflat_test(test_care test_care.cpp)
amflat_test(test_rotation test_rotation.cpp)

# The QP solver is checked against ALGLIB (Debian's libalglib-dev), a test-only dependency.
find_library(ALGLIB_LIBRARY alglib REQUIRED)
find_path(ALGLIB_INCLUDE_DIR optimization.h PATH_SUFFIXES libalglib REQUIRED)
amflat_test(test_dense_qp test_dense_qp.cpp)
target_include_directories(test_dense_qp SYSTEM PRIVATE ${ALGLIB_INCLUDE_DIR})
target_link_libraries(test_dense_qp PRIVATE ${ALGLIB_LIBRARY})
amflat_test(test_rotor_actuation test_rotor_actuation.cpp)
target_include_directories(test_rotor_actuation SYSTEM PRIVATE ${ALGLIB_INCLUDE_DIR})
target_link_libraries(test_rotor_actuation PRIVATE ${ALGLIB_LIBRARY})
amflat_test(test_clf test_clf.cpp)
amflat_test(test_tracking test_tracking.cpp)
amflat_test(test_robustness test_robustness.cpp)
target_link_libraries(test_robustness PRIVATE amflat_plan)
amflat_test(test_flat_trajectory test_flat_trajectory.cpp)
amflat_test(test_clf_qp test_clf_qp.cpp)

# The SVG output is checked with an XML parser (Debian's libtinyxml2-dev), a test-only dependency.
find_package(tinyxml2 REQUIRED CONFIG)
amflat_test(test_svg_plot test_svg_plot.cpp)
target_link_libraries(test_svg_plot PRIVATE amflat_report tinyxml2::tinyxml2)
amflat_test(test_scene_view test_scene_view.cpp)
target_link_libraries(test_scene_view PRIVATE amflat_report tinyxml2::tinyxml2)
amflat_test(test_scene_3d test_scene_3d.cpp)
target_link_libraries(test_scene_3d PRIVATE amflat_report nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
amflat_test(test_cli_track test_cli_track.cpp)
add_dependencies(test_cli_track amflat)
target_link_libraries(test_cli_track PRIVATE nlohmann_json::nlohmann_json)
amflat_test(test_collision test_collision.cpp)
target_link_libraries(test_collision PRIVATE amflat_collision fcl ccd)
amflat_test(test_waypoints test_waypoints.cpp)
target_link_libraries(test_waypoints PRIVATE amflat_planning)
amflat_test(test_cli_waypoints test_cli_waypoints.cpp)
add_dependencies(test_cli_waypoints amflat)
amflat_test(test_collision_pairs test_collision_pairs.cpp)
target_link_libraries(test_collision_pairs PRIVATE amflat_collision)
amflat_test(test_piecewise_polynomial test_piecewise_polynomial.cpp)
amflat_test(test_cli_bad_input test_cli_bad_input.cpp)
add_dependencies(test_cli_bad_input amflat)
amflat_test(test_cli_bad_input_plan test_cli_bad_input_plan.cpp)
add_dependencies(test_cli_bad_input_plan amflat)
target_link_libraries(test_cli_bad_input_plan PRIVATE nlohmann_json::nlohmann_json)
amflat_test(test_trajectory_audit test_trajectory_audit.cpp)
target_link_libraries(test_trajectory_audit PRIVATE amflat_verification)
target_include_directories(test_trajectory_audit PRIVATE ${PROJECT_SOURCE_DIR}/src/verification)
amflat_test(test_limit_set test_limit_set.cpp)
target_link_libraries(test_limit_set PRIVATE amflat_verification)
amflat_test(test_trajectory_optimizer test_trajectory_optimizer.cpp)
target_include_directories(test_trajectory_optimizer PRIVATE ${PROJECT_SOURCE_DIR}/src/optimization)
target_link_libraries(test_trajectory_optimizer PRIVATE amflat_optimization)
amflat_test(test_cli_plan test_cli_plan.cpp)
add_dependencies(test_cli_plan amflat)
target_link_libraries(test_cli_plan PRIVATE nlohmann_json::nlohmann_json)
amflat_test(test_cli_batch test_cli_batch.cpp)
add_dependencies(test_cli_batch amflat)
amflat_test(test_plan test_plan.cpp)
target_link_libraries(test_plan PRIVATE amflat_plan)
amflat_test(test_plan_edge_cases test_plan_edge_cases.cpp)
target_link_libraries(test_plan_edge_cases PRIVATE amflat_plan)
target_include_directories(test_plan_edge_cases PRIVATE ${PROJECT_SOURCE_DIR}/src/plan)
# One violated limit named alike by every stage; rotor columns in verify; rotors in the closed loop.
amflat_test(test_limit_stages test_limit_stages.cpp)
add_dependencies(test_limit_stages amflat)
target_link_libraries(test_limit_stages PRIVATE amflat_plan amflat_verification nlohmann_json::nlohmann_json)
amflat_test(test_plan_html test_plan_html.cpp)
add_dependencies(test_plan_html amflat)
target_link_libraries(test_plan_html PRIVATE amflat_report nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
# report.html rendered by Debian's Chromium (installed by tools/install-deps --test; skipped without it).
amflat_test(test_report_browser test_report_browser.cpp)
add_dependencies(test_report_browser amflat)
target_link_libraries(test_report_browser PRIVATE amflat_io nlohmann_json::nlohmann_json)

# Fuzz targets: libFuzzer binaries with AMFLAT_FUZZ, otherwise replays of their saved inputs.
add_subdirectory(fuzz)

amflat_test(test_motion_clearance test_motion_clearance.cpp)
target_include_directories(test_motion_clearance PRIVATE ${PROJECT_SOURCE_DIR}/src/optimization)
target_link_libraries(test_motion_clearance PRIVATE amflat_optimization amflat_collision)
amflat_test(test_plan_motion_clearance test_plan_motion_clearance.cpp)
target_link_libraries(test_plan_motion_clearance PRIVATE amflat_plan)

amflat_test(test_sqp_solver test_sqp_solver.cpp)
target_include_directories(test_sqp_solver PRIVATE ${PROJECT_SOURCE_DIR}/src/optimization)
pkg_check_modules(TEST_IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_link_libraries(test_sqp_solver PRIVATE amflat_plan PkgConfig::TEST_IPOPT)

# Exports to flight stacks and to OMPL's benchmark log.
amflat_test(test_exports test_exports.cpp)
target_link_libraries(test_exports PRIVATE amflat_exports)
amflat_test(test_cli_export test_cli_export.cpp)
add_dependencies(test_cli_export amflat)
target_link_libraries(test_cli_export PRIVATE amflat_io yaml-cpp nlohmann_json::nlohmann_json)
# Runs Debian's ompl_benchmark_statistics (ompl-demos, installed by tools/install-deps --test).
amflat_test(test_cli_ompl_log test_cli_ompl_log.cpp)
add_dependencies(test_cli_ompl_log amflat)
amflat_test(test_cli_batch_merge test_cli_batch_merge.cpp)
add_dependencies(test_cli_batch_merge amflat)

# The README's GNU parallel lines as written (tools/test-parallel), on four fast scenes, merged
# and checked (tools/check-merged-batch); skipped where Debian's parallel is missing.
add_test(NAME readme_gnu_parallel COMMAND ${PROJECT_SOURCE_DIR}/tools/test-parallel --no-install
  --amflat $<TARGET_FILE:amflat>
  --scenes ${PROJECT_SOURCE_DIR}/scenes/infeasible_torque.yaml --scenes ${PROJECT_SOURCE_DIR}/scenes/overload.yaml
  --scenes ${PROJECT_SOURCE_DIR}/scenes/quad_k0.yaml --scenes ${PROJECT_SOURCE_DIR}/scenes/window_fold.yaml)
set_tests_properties(readme_gnu_parallel PROPERTIES SKIP_RETURN_CODE 77)
# Occupancy maps: readers (against numpy-written clouds and octomap-written trees), and the
# collision queries against them (brute force over every occupied voxel).
amflat_test(test_occupancy_map test_occupancy_map.cpp)
add_dependencies(test_occupancy_map amflat)
target_link_libraries(test_occupancy_map PRIVATE octomap octomath)
amflat_test(test_occupancy_collision test_occupancy_collision.cpp)
target_link_libraries(test_occupancy_collision PRIVATE amflat_collision fcl ccd)
target_include_directories(test_occupancy_collision PRIVATE ${PROJECT_SOURCE_DIR}/src/collision)
amflat_test(test_occupancy_box_tree test_occupancy_box_tree.cpp)
target_link_libraries(test_occupancy_box_tree PRIVATE amflat_collision fcl ccd)
target_include_directories(test_occupancy_box_tree PRIVATE ${PROJECT_SOURCE_DIR}/src/collision)
# GJK on exact support maps for the checker's primitive pairs (src/collision/convex_gjk.hpp).
amflat_test(test_convex_gjk test_convex_gjk.cpp)
target_link_libraries(test_convex_gjk PRIVATE fcl ccd)
target_include_directories(test_convex_gjk PRIVATE ${PROJECT_SOURCE_DIR}/src/collision)
amflat_test(test_occupancy_plan test_occupancy_plan.cpp)
add_dependencies(test_occupancy_plan amflat)
target_link_libraries(test_occupancy_plan PRIVATE amflat_collision)
# Separations measured where they can matter: the bounds, the sweep, the motion check and the audit.
amflat_test(test_separation_sweep test_separation_sweep.cpp)
target_link_libraries(test_separation_sweep PRIVATE amflat_plan)
target_include_directories(test_separation_sweep PRIVATE ${PROJECT_SOURCE_DIR}/src/plan)

# parallel_for as the libraries compile it (with OpenMP where found).
amflat_test(test_parallel_for test_parallel_for.cpp)
target_link_libraries(test_parallel_for PRIVATE ${AMFLAT_THREADS})
