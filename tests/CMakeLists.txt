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
amflat_test(test_simulation test_simulation.cpp)
amflat_test(test_io test_io.cpp)
amflat_test(test_cli test_cli.cpp)
add_dependencies(test_cli amflat)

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
amflat_test(test_clf test_clf.cpp)
amflat_test(test_tracking test_tracking.cpp)
amflat_test(test_flat_trajectory test_flat_trajectory.cpp)
amflat_test(test_clf_qp test_clf_qp.cpp)

# The SVG output is checked with an XML parser (Debian's libtinyxml2-dev), a test-only dependency.
find_package(tinyxml2 REQUIRED CONFIG)
amflat_test(test_svg_plot test_svg_plot.cpp)
target_link_libraries(test_svg_plot PRIVATE amflat_report tinyxml2::tinyxml2)
amflat_test(test_scene_view test_scene_view.cpp)
target_link_libraries(test_scene_view PRIVATE amflat_report tinyxml2::tinyxml2)
amflat_test(test_cli_track test_cli_track.cpp)
add_dependencies(test_cli_track amflat)
target_link_libraries(test_cli_track PRIVATE nlohmann_json::nlohmann_json)
amflat_test(test_collision test_collision.cpp)
target_link_libraries(test_collision PRIVATE amflat_collision)
amflat_test(test_waypoints test_waypoints.cpp)
target_link_libraries(test_waypoints PRIVATE amflat_planning)
amflat_test(test_cli_waypoints test_cli_waypoints.cpp)
add_dependencies(test_cli_waypoints amflat)
amflat_test(test_collision_pairs test_collision_pairs.cpp)
target_link_libraries(test_collision_pairs PRIVATE amflat_collision)
amflat_test(test_piecewise_polynomial test_piecewise_polynomial.cpp)
amflat_test(test_cli_bad_input test_cli_bad_input.cpp)
add_dependencies(test_cli_bad_input amflat)
amflat_test(test_trajectory_audit test_trajectory_audit.cpp)
target_link_libraries(test_trajectory_audit PRIVATE amflat_verification)
