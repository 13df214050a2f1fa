cmake_minimum_required(VERSION 3.18)
project(jacomp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(BUILD_SHARED_LIBS "Build libjacomp as a shared library" ON)
option(JACOMP_BUILD_PYTHON "Build the nanobind module jacomp_core._core" OFF)
option(JACOMP_BUILD_TESTS "Build the C++ tests (ctest)" ON)
option(JACOMP_BUILD_BENCHMARKS "Build the C++ benchmark (jacomp_bench_step)" ON)

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
include(cmake/jacomp-pinocchio-wheel.cmake)

# Built by scikit-build-core (pip install ./cpp), the C++ package is installed inside the Python
# package, as nanobind and pybind11 do: site-packages/jacomp_core/{lib,include,lib/cmake/jacomp}
# (jacomp_core.cmake_dir() tells where). Built by CMake alone, under CMAKE_INSTALL_PREFIX.
if(SKBUILD)
  set(root jacomp_core/)
  set(rpath "$ORIGIN/../../cmeel.prefix/lib;${JACOMP_CMEEL_LIBDIR}")
else()
  set(root "")
  set(rpath "${JACOMP_CMEEL_LIBDIR}")
endif()

# One translation unit for the Pinocchio-dependent sources (each costs its headers once) and the
# serialization apart (boost.serialization is the slowest header set).
add_library(jacomp
  src/compensator.cpp
  src/inverses.cpp
  src/limits.cpp
  src/stack.cpp
  src/tasks.cpp
  src/model-io.cpp)
set_source_files_properties(src/model-io.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_library(jacomp::jacomp ALIAS jacomp)
set_target_properties(jacomp PROPERTIES
  UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0
  POSITION_INDEPENDENT_CODE ON EXPORT_NAME jacomp
  INSTALL_RPATH "${rpath}")
target_include_directories(jacomp PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${root}include>)
target_link_libraries(jacomp PUBLIC jacomp::pinocchio)
target_compile_options(jacomp PRIVATE -Wall -Wextra -Wno-deprecated-declarations)

include(CMakePackageConfigHelpers)
install(TARGETS jacomp EXPORT jacompTargets LIBRARY DESTINATION ${root}lib ARCHIVE DESTINATION ${root}lib)
install(DIRECTORY include/jacomp DESTINATION ${root}include)
set(config_dir ${root}lib/cmake/jacomp)
install(EXPORT jacompTargets NAMESPACE jacomp:: DESTINATION ${config_dir})
configure_package_config_file(cmake/jacompConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/jacompConfig.cmake
  INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/jacompConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/jacompConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/jacompConfigVersion.cmake
  cmake/jacomp-pinocchio-wheel.cmake DESTINATION ${config_dir})

if(JACOMP_BUILD_PYTHON)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
    OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
  find_package(nanobind CONFIG REQUIRED)
  nanobind_add_module(_core NB_STATIC bindings/jacomp_core.cpp)
  target_link_libraries(_core PRIVATE jacomp)
  target_compile_options(_core PRIVATE -Wno-deprecated-declarations)
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/lib;${rpath}")
  install(TARGETS _core LIBRARY DESTINATION jacomp_core)
  # The module's type stubs, generated from the built module at each build so that they cannot go
  # stale (imported as `_core` from the build tree: the package is not installed yet). The
  # patterns give the types of what the bindings return as nb::object; py.typed is in python/.
  nanobind_add_stub(_core_stub MODULE _core OUTPUT _core.pyi PYTHON_PATH $<TARGET_FILE_DIR:_core>
    PATTERN_FILE ${CMAKE_CURRENT_SOURCE_DIR}/bindings/jacomp_core.stubgen-patterns DEPENDS _core)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_core.pyi DESTINATION jacomp_core)
endif()

if(JACOMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(SKBUILD)
    # the example against the installed package (find_package(jacomp)), on a walk jacomp writes:
    # these run after `pip install ./cpp` has installed it into this Python's site-packages
    set(example ${CMAKE_CURRENT_BINARY_DIR}/example)
    add_test(NAME example_inputs COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/examples/write_inputs.py" "${example}/inputs")
    add_test(NAME example_build COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test "${CMAKE_CURRENT_SOURCE_DIR}/examples" "${example}"
      --build-generator "${CMAKE_GENERATOR}" --build-makeprogram "${CMAKE_MAKE_PROGRAM}"
      --build-options "-Djacomp_DIR=${Python_SITEARCH}/jacomp_core/lib/cmake/jacomp" -DCMAKE_BUILD_TYPE=Release)
    set_tests_properties(example_inputs example_build PROPERTIES FIXTURES_SETUP example)
    add_test(NAME example_loop_1khz COMMAND "${example}/jacomp_loop_1khz" inputs/biped17.txt inputs/biped17-forward-2cm.csv
      --support left_sole --hold right_sole --com xy --seconds 2
      WORKING_DIRECTORY "${example}")
    set_tests_properties(example_loop_1khz PROPERTIES FIXTURES_REQUIRED example)
  endif()
endif()
if(JACOMP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
