cmake_minimum_required(VERSION 3.22)
project(amflat VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(AMFLAT_BUILD_TESTS "Build the test suite" ON)
option(AMFLAT_BUILD_BENCH "Build the benchmarks" ON)
set(AMFLAT_PYTHON AUTO CACHE STRING "Build the Python module: AUTO (when pybind11 is found), ON (required), OFF")
set_property(CACHE AMFLAT_PYTHON PROPERTY STRINGS AUTO ON OFF)
# libFuzzer build of tests/fuzz (clang only; tools/fuzz configures it in build-fuzz/). Without
# it the same fuzz targets are built with a replay main() that runs their saved inputs.
option(AMFLAT_FUZZ "Build the fuzz targets with libFuzzer, ASan and UBSan (clang)" OFF)
if(AMFLAT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AMFLAT_FUZZ needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Every library the targets link is instrumented too: coverage guides the fuzzer through the
  # loader, and ASan/UBSan (fatal, not just printed) check it. Assertions stay on.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g -U_FORTIFY_SOURCE -UNDEBUG -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies (Debian 12 packages; see tools/install-deps).
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED)          # target `yaml-cpp` in 0.7
find_package(CLI11 REQUIRED)             # CLI11::CLI11
find_package(nlohmann_json 3 REQUIRED)   # nlohmann_json::nlohmann_json (header-only)
find_package(fcl 0.7 REQUIRED)           # target `fcl`; use the double types only (see shared notes)
find_package(ccd REQUIRED)
find_package(assimp REQUIRED)            # assimp::assimp: mesh files for mesh obstacles
find_package(urdfdom REQUIRED)           # urdfdom::urdfdom_model: arms from URDF (no version file: no version here)
find_package(octomap 1.9 REQUIRED)       # targets `octomap`, `octomath`: OctoMap files and voxelized point clouds

add_library(amflat_warnings INTERFACE)
target_compile_options(amflat_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)

# The pipeline, one library per stage; dependencies point one way:
# scene -> model -> sim, io is shared plain data.
# Reading and writing whole text files (bounded reads, atomic writes): below every stage.
add_library(amflat_files src/io/text_file.cpp)
target_include_directories(amflat_files PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(amflat_files PRIVATE $<BUILD_INTERFACE:amflat_warnings>)

add_library(amflat_scene
  src/scene/rigid_body_inertia.cpp
  src/scene/rotor_layout.cpp
  src/scene/occupancy_fields.cpp
  src/scene/occupancy_map.cpp
  src/scene/point_cloud_reader.cpp
  src/scene/scene_loader.cpp
  src/scene/scene_validation.cpp
  src/scene/urdf_reader.cpp
  src/scene/yaml_reader.cpp
  src/collision/triangle_mesh.cpp)  # the URDF reader bounds mesh links by their vertices
target_include_directories(amflat_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(amflat_scene PUBLIC Eigen3::Eigen PRIVATE amflat_files yaml-cpp urdfdom::urdfdom_model assimp::assimp
  octomap octomath $<BUILD_INTERFACE:amflat_warnings>)

add_library(amflat_model
  src/model/rotation.cpp
  src/model/control_input.cpp
  src/model/model.cpp
  src/model/reduced_dynamics.cpp
  src/model/rigid_body_dynamics.cpp
  src/model/hover.cpp
  src/model/state_conversion.cpp
  src/model/rotor_actuation.cpp)
target_link_libraries(amflat_model PUBLIC amflat_scene PRIVATE $<BUILD_INTERFACE:amflat_warnings>)

add_library(amflat_io
  src/io/csv.cpp
  src/io/trajectory_file.cpp
  src/io/trajectory_state.cpp)
target_include_directories(amflat_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(amflat_io PUBLIC Eigen3::Eigen amflat_model amflat_files PRIVATE $<BUILD_INTERFACE:amflat_warnings>)

add_library(amflat_flatness
  src/flatness/flatness_map.cpp
  src/flatness/inverse_map.cpp
  src/flatness/dynamic_extension.cpp
  src/flatness/flat_output_file.cpp
  src/flatness/flat_trajectory.cpp
  src/flatness/piecewise_polynomial.cpp)
target_link_libraries(amflat_flatness PUBLIC amflat_model amflat_io PRIVATE $<BUILD_INTERFACE:amflat_warnings>)

# The robot's limits as one named set (every stage evaluates them from here).
add_library(amflat_limits src/limits/limit_set.cpp)
target_link_libraries(amflat_limits PUBLIC amflat_flatness PRIVATE $<BUILD_INTERFACE:amflat_warnings>)

add_library(amflat_control
  src/control/care.cpp
  src/control/dense_qp.cpp
  src/control/clf.cpp
  src/control/clf_qp.cpp)
target_link_libraries(amflat_control PUBLIC amflat_flatness amflat_limits PRIVATE $<BUILD_INTERFACE:amflat_warnings>)

add_library(amflat_sim
  src/sim/input_schedule.cpp
  src/sim/plant.cpp
  src/sim/simulate.cpp
  src/sim/closed_loop.cpp
  src/sim/tracking_summary.cpp
  src/sim/robustness.cpp)
find_package(Threads REQUIRED)  # the robustness trials run in parallel
# parallel_for's team of threads (GCC's libgomp, which comes with g++): the dense checks and
# the optimizer's rows run on it. Without it (clang without libomp-dev, as tools/fuzz builds)
# parallel_for starts threads of its own.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  set(AMFLAT_THREADS OpenMP::OpenMP_CXX)
  set(AMFLAT_FIND_OPENMP "find_dependency(OpenMP COMPONENTS CXX)")
else()
  set(AMFLAT_THREADS Threads::Threads)
  set(AMFLAT_FIND_OPENMP "")
endif()
target_link_libraries(amflat_sim PUBLIC amflat_model amflat_flatness amflat_control amflat_io Threads::Threads
  PRIVATE $<BUILD_INTERFACE:amflat_warnings>)

# Collision queries (FCL stays inside src/collision: its headers are slow to compile).
add_library(amflat_collision
  src/collision/collision_checker.cpp
  src/collision/occupancy_box_tree.cpp
  src/collision/occupancy_distance_field.cpp
  src/collision/occupancy_object.cpp)
target_link_libraries(amflat_collision PUBLIC amflat_model PRIVATE fcl ccd assimp::assimp octomap octomath $<BUILD_INTERFACE:amflat_warnings>)

# Audit of a trajectory file against a scene (limits, clearance, consistency): what
# `amflat verify` reports and `amflat plan` certifies its output with.
add_library(amflat_verification
  src/verification/trajectory_audit.cpp
  src/verification/dynamics_consistency.cpp)
target_link_libraries(amflat_verification PUBLIC amflat_collision amflat_io amflat_model amflat_limits
  PRIVATE ${AMFLAT_THREADS} $<BUILD_INTERFACE:amflat_warnings>)

# Trajectory optimization with Ipopt (its headers stay in src/optimization).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)   # Debian's Ipopt 3.11 has no CMake config
add_library(amflat_optimization
  src/optimization/hermite_basis.cpp
  src/optimization/flat_segments.cpp
  src/optimization/knot_derivatives.cpp
  src/optimization/trajectory_program.cpp
  src/optimization/ipopt_program.cpp
  src/optimization/sqp_solver.cpp
  src/optimization/clearance_rows.cpp
  src/optimization/trajectory_optimizer.cpp)
target_link_libraries(amflat_optimization PUBLIC amflat_flatness amflat_limits amflat_collision PRIVATE amflat_control PkgConfig::IPOPT ${AMFLAT_THREADS} $<BUILD_INTERFACE:amflat_warnings>)

# Waypoint planning with OMPL (planners/ holds the OMPL side; its headers stay there).
find_package(ompl 1.5 REQUIRED)          # variables only; link libompl.so alone (see shared notes)
list(GET OMPL_LIBRARIES 0 OMPL_MAIN_LIBRARY)
add_library(amflat_planning
  planners/configuration_space.cpp
  planners/waypoint_planner.cpp
  planners/passage_sampler.cpp)
target_include_directories(amflat_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(amflat_planning PUBLIC amflat_collision PRIVATE ${OMPL_MAIN_LIBRARY} $<BUILD_INTERFACE:amflat_warnings>)

# The whole pipeline as one call (`amflat plan`): waypoints, optimization, collision refinement,
# audit and tracking.
add_library(amflat_plan src/plan/plan.cpp src/plan/knots.cpp src/plan/motion.cpp src/plan/verdicts.cpp)
target_link_libraries(amflat_plan PUBLIC amflat_planning amflat_optimization amflat_verification amflat_sim
  PRIVATE ${AMFLAT_THREADS} $<BUILD_INTERFACE:amflat_warnings>)

# Output files for people and checkers: plots (svg_plot uses the standard library only), scene
# pictures (scene_view: the robot's geometry from amflat_collision) and the JSON and CSV files
# of each stage.
add_library(amflat_report
  src/report/svg_format.cpp
  src/report/svg_plot.cpp
  src/report/scene_view.cpp
  src/report/map_footprint.cpp
  src/report/tracking_report.cpp
  src/report/robustness_report.cpp
  src/report/plan_report.cpp
  src/report/scene_3d.cpp
  src/report/scene_3d_script.cpp
  src/report/plan_html.cpp)
target_include_directories(amflat_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(amflat_report PUBLIC amflat_sim amflat_io amflat_collision amflat_plan
  PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:amflat_warnings>)

# Exports of a plan to flight stacks (PX4 setpoints, ROS 2 trajectory messages) and of batch
# results to OMPL's benchmark log.
add_library(amflat_exports
  src/exports/exact_samples.cpp
  src/exports/frames.cpp
  src/exports/export_paths.cpp
  src/exports/px4_setpoints.cpp
  src/exports/ros_trajectory.cpp
  src/exports/ompl_benchmark_log.cpp
  src/exports/ompl_benchmark_log_reader.cpp)
target_link_libraries(amflat_exports PUBLIC amflat_flatness amflat_io PRIVATE $<BUILD_INTERFACE:amflat_warnings>)
# Debian's libompl has an empty OMPL_VERSION; omplConfig.cmake has the real one.
target_compile_definitions(amflat_exports PRIVATE AMFLAT_OMPL_VERSION="${OMPL_VERSION}")

# Namespaced names, the same in the build tree and after installation.
foreach(stage files scene model flatness limits control io sim collision optimization planning verification plan report exports)
  add_library(amflat::${stage} ALIAS amflat_${stage})
  set_target_properties(amflat_${stage} PROPERTIES EXPORT_NAME ${stage})
endforeach()

# The command-line tool: one binary, CLI11 kept to main.cpp (it is slow to compile).
add_executable(amflat
  tools/cli/main.cpp
  tools/cli/cmd_check_scene.cpp
  tools/cli/cmd_simulate.cpp
  tools/cli/cmd_flatmap.cpp
  tools/cli/cmd_track.cpp
  tools/cli/cmd_waypoints.cpp
  tools/cli/cmd_plan.cpp
  tools/cli/cmd_verify.cpp
  tools/cli/cmd_report.cpp
  tools/cli/cmd_batch.cpp
  tools/cli/cmd_batch_merge.cpp
  tools/cli/batch_summary.cpp
  tools/cli/cmd_export.cpp
  tools/cli/input_errors.cpp
  tools/cli/output_dir.cpp
  tools/cli/limit_warnings.cpp)
target_link_libraries(amflat PRIVATE amflat_sim amflat_report amflat_planning amflat_exports CLI11::CLI11 nlohmann_json::nlohmann_json
  amflat_warnings)
set_target_properties(amflat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_definitions(amflat PRIVATE AMFLAT_VERSION="${PROJECT_VERSION}")

# Scene pictures (tools/scene-pictures): plain argv, no CLI11.
add_executable(amflat-scene-view tools/scene_view/main.cpp)
target_link_libraries(amflat-scene-view PRIVATE amflat_report amflat_io amflat_warnings)
set_target_properties(amflat-scene-view PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Synthetic scans of primitive scenes (point clouds, OctoMap files): plain argv.
add_executable(amflat-scan tools/scan/main.cpp)
target_link_libraries(amflat-scan PRIVATE amflat_model amflat_warnings)
set_target_properties(amflat-scan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS amflat_files amflat_scene amflat_model amflat_flatness amflat_limits amflat_control amflat_io amflat_sim amflat_collision
  amflat_optimization amflat_planning amflat_verification amflat_plan amflat_report amflat_exports EXPORT amflatTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS amflat RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/amflat DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT amflatTargets NAMESPACE amflat:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/amflat)
configure_package_config_file(cmake/amflatConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/amflatConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/amflat)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/amflatConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/amflatConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/amflatConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/amflat)

if(AMFLAT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NOT AMFLAT_PYTHON STREQUAL "OFF")
  add_subdirectory(python)
endif()
if(AMFLAT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
