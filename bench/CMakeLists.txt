find_package(benchmark REQUIRED)

add_executable(bench_dynamics bench_dynamics.cpp)
target_include_directories(bench_dynamics PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_dynamics PRIVATE amflat_sim benchmark::benchmark amflat_warnings)

add_executable(bench_flatness bench_flatness.cpp)
target_include_directories(bench_flatness PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_flatness PRIVATE amflat_sim benchmark::benchmark amflat_warnings)

add_executable(bench_control bench_control.cpp)
target_link_libraries(bench_control PRIVATE amflat_sim benchmark::benchmark amflat_warnings)
target_compile_definitions(bench_control PRIVATE AMFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_planning bench_planning.cpp)
target_link_libraries(bench_planning PRIVATE amflat_planning benchmark::benchmark amflat_warnings)
target_compile_definitions(bench_planning PRIVATE AMFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_optimization bench_optimization.cpp)
target_link_libraries(bench_optimization PRIVATE amflat_plan benchmark::benchmark amflat_warnings)
target_compile_definitions(bench_optimization PRIVATE AMFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_rotor_actuation bench_rotor_actuation.cpp)
target_link_libraries(bench_rotor_actuation PRIVATE amflat_limits benchmark::benchmark amflat_warnings)
target_compile_definitions(bench_rotor_actuation PRIVATE AMFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_robustness bench_robustness.cpp)
target_link_libraries(bench_robustness PRIVATE amflat_plan benchmark::benchmark amflat_warnings)
target_compile_definitions(bench_robustness PRIVATE AMFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_occupancy bench_occupancy.cpp)
target_link_libraries(bench_occupancy PRIVATE amflat_collision benchmark::benchmark amflat_warnings)
target_compile_definitions(bench_occupancy PRIVATE AMFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One primitive-pair separation: FCL's libccd GJK against src/collision/convex_gjk.hpp.
add_executable(bench_collision bench_collision.cpp)
target_include_directories(bench_collision PRIVATE ${PROJECT_SOURCE_DIR}/src/collision)
target_link_libraries(bench_collision PRIVATE fcl ccd benchmark::benchmark amflat_warnings)
