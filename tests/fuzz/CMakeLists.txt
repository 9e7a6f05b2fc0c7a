# Fuzz targets (see tools/fuzz). One source per target; its inputs are the shipped scenes
# (scenes/, read in place), corpus/ (small edge cases) and regressions/ (every finding,
# minimized).
#
# AMFLAT_FUZZ=ON (clang): NAME_fuzzer, the libFuzzer binary; its ctest runs each saved input once.
# Default (g++, CI): NAME_replay, the same target source with replay_main.cpp.
function(amflat_fuzz_target name)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzzer.cpp)
  set(inputs ${PROJECT_SOURCE_DIR}/scenes ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
  if(AMFLAT_FUZZ)
    set(target ${name}_fuzzer)
    add_executable(${target} ${source})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    add_test(NAME ${name}_fuzz_replay COMMAND ${target} -runs=0 ${inputs})
  else()
    set(target ${name}_replay)
    add_executable(${target} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    add_test(NAME ${name}_fuzz_replay COMMAND ${target} ${inputs})
  endif()
  target_link_libraries(${target} PRIVATE ${ARGN} amflat_warnings)
  target_compile_definitions(${target} PRIVATE AMFLAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_tests_properties(${name}_fuzz_replay PROPERTIES TIMEOUT 60)
endfunction()

amflat_fuzz_target(scene_loader amflat_model)
