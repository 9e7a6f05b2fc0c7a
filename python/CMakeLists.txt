# The Python module `amflat` (pybind11): the library's calls on numpy arrays and dicts.
# AMFLAT_PYTHON: AUTO builds it when pybind11-dev, python3-dev and python3-numpy are found,
# ON requires them (tools/build), OFF skips it.

# Debian's interpreter by default: python3-numpy and python3-pytest belong to it, while a
# pyenv or other python3 first on PATH usually has neither (FindPython3 would pick that one).
if(NOT DEFINED Python3_EXECUTABLE AND NOT DEFINED Python3_ROOT_DIR AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The interpreter the Python module is built for")
endif()
if(AMFLAT_PYTHON STREQUAL "ON")
  set(required REQUIRED)
endif()
# Python3 first: pybind11's config then uses the interpreter found here.
find_package(Python3 3.11 ${required} COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 2.10 ${required} CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "amflat: the Python module is not built (needs pybind11-dev, python3-dev, python3-numpy)")
  return()
endif()

# NO_EXTRAS: no -flto or strip (Debian's toolchain warns from lto-wrapper with them).
pybind11_add_module(amflat_python MODULE NO_EXTRAS
  src/module.cpp
  src/convert.cpp
  src/tables.cpp
  src/keywords.cpp
  src/errors.cpp
  src/scene_binding.cpp
  src/plan_options.cpp
  src/plan_binding.cpp
  src/flatness_binding.cpp
  src/verify_binding.cpp
  src/track_options.cpp
  src/track_binding.cpp)
set_target_properties(amflat_python PROPERTIES OUTPUT_NAME amflat LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(amflat_python PRIVATE amflat_report amflat_plan amflat_sim nlohmann_json::nlohmann_json amflat_warnings)
target_compile_definitions(amflat_python PRIVATE AMFLAT_VERSION="${PROJECT_VERSION}")

# lib/python3.11/dist-packages is on Debian's sys.path under both /usr/local (the default
# prefix) and /usr; Python3_SITEARCH would ignore the prefix and belongs to dpkg.
set(AMFLAT_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where the Python module is installed, relative to the prefix")
install(TARGETS amflat_python LIBRARY DESTINATION ${AMFLAT_PYTHON_INSTALL_DIR})

if(AMFLAT_BUILD_TESTS)
  # One ctest test per file, so that ctest --parallel runs them side by side.
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${python_tests})
    get_filename_component(name ${test_file} NAME_WE)
    add_test(NAME python_${name}
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python_${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=$<TARGET_FILE_DIR:amflat_python>;PYTHONDONTWRITEBYTECODE=1;AMFLAT_EXECUTABLE=$<TARGET_FILE:amflat>;AMFLAT_SOURCE_DIR=${PROJECT_SOURCE_DIR};AMFLAT_BINARY_DIR=${PROJECT_BINARY_DIR};AMFLAT_PYTHON_INSTALL_DIR=${AMFLAT_PYTHON_INSTALL_DIR}")
  endforeach()
endif()
