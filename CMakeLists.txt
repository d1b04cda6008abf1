cmake_minimum_required(VERSION 3.20)
project(mcbf VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Under scikit-build-core (`pip install .`) only the Python module is built.
if(DEFINED SKBUILD)
  set(_mcbf_default_cpp OFF)
  set(_mcbf_default_python ON)
else()
  set(_mcbf_default_cpp ON)
  set(_mcbf_default_python OFF)
endif()
option(MCBF_BUILD_TESTS "Build the GoogleTest tests" ${_mcbf_default_cpp})
option(MCBF_BUILD_APPS "Build the LCM apps (mcbf-controller, mcbf-plant)" ${_mcbf_default_cpp})
option(MCBF_BUILD_BENCHMARKS "Build bench_step and soak, the executables of `mcbf bench` and `mcbf soak`" ${_mcbf_default_cpp})
option(MCBF_BUILD_MICROBENCHMARKS "Build the Google Benchmark micro-benchmarks of tools/bench (libbenchmark-dev)" OFF)
option(MCBF_BUILD_PYTHON "Build the pybind11 module mcbf._core" ${_mcbf_default_python})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Scenario files (TOML): Debian's libtomlplusplus-dev. PUBLIC: mcbf/toml_text.hpp includes it.
find_package(tomlplusplus REQUIRED)

# ---- the library: header-first, with the non-template parts in cpp/src ----
file(GLOB MCBF_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(mcbf STATIC ${MCBF_SOURCES})
add_library(mcbf::mcbf ALIAS mcbf)
target_include_directories(mcbf PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mcbf PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus)
target_compile_features(mcbf PUBLIC cxx_std_17)
target_compile_options(mcbf PRIVATE -Wall -Wextra)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# Where mcbf::find_scenario looks for shipped scenarios besides $MCBF_SCENARIO_PATH and the running
# executable's ../share/mcbf/scenarios: this source tree (binaries of a build tree) and, for a plain
# `cmake --install`, the prefix's share/mcbf/scenarios (a wheel's prefix is a staging folder: unused).
set_property(SOURCE ${PROJECT_SOURCE_DIR}/cpp/src/scenario_search.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  MCBF_SOURCE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
if(NOT DEFINED SKBUILD)
  set_property(SOURCE ${PROJECT_SOURCE_DIR}/cpp/src/scenario_search.cpp APPEND PROPERTY COMPILE_DEFINITIONS
    MCBF_INSTALL_SCENARIO_DIR="${CMAKE_INSTALL_FULL_DATADIR}/mcbf/scenarios")
  install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mcbf/scenarios
    FILES_MATCHING PATTERN "*.toml" PATTERN "*.md")
endif()
install(TARGETS mcbf EXPORT mcbfTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY cpp/include/mcbf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mcbfTargets NAMESPACE mcbf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcbf)
configure_package_config_file(cmake/mcbfConfig.cmake.in ${PROJECT_BINARY_DIR}/mcbfConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcbf)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mcbfConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mcbfConfig.cmake ${PROJECT_BINARY_DIR}/mcbfConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcbf)

# ---- LCM message types (generated at build time, never committed) ----
include(cmake/lcm_messages.cmake)

# ---- apps ----
if(MCBF_BUILD_APPS AND EXISTS ${PROJECT_SOURCE_DIR}/cpp/apps/CMakeLists.txt)
  add_subdirectory(cpp/apps)
endif()

# ---- tests: every tests/cpp/test_*.cpp is one GoogleTest executable ----
if(MCBF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB MCBF_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/cpp/test_*.cpp)
  foreach(src ${MCBF_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)
    target_link_libraries(${name} PRIVATE mcbf::mcbf GTest::gtest GTest::gtest_main)
    # Tests check correctness, not speed: -O1 cuts their compile time (CI budget on 2 cores).
    target_compile_options(${name} PRIVATE -O1)
    if(TARGET mcbf_lcm_messages)
      target_link_libraries(${name} PRIVATE mcbf_lcm_messages)
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endforeach()
endif()

# ---- benchmarks: bench_step and soak (plain executables, timed loops with their own allocation
# counter), and the Google Benchmark micro-benchmarks for finding hot spots ----
if(MCBF_BUILD_BENCHMARKS)
  foreach(name bench_step soak)
    add_executable(${name} tools/bench/${name}.cpp)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)
    target_link_libraries(${name} PRIVATE mcbf::mcbf)
  endforeach()
endif()
if(MCBF_BUILD_MICROBENCHMARKS)
  find_package(benchmark REQUIRED)
  foreach(name bench_models bench_safety_filter)
    add_executable(${name} tools/bench/${name}.cpp)
    target_link_libraries(${name} PRIVATE mcbf::mcbf benchmark::benchmark)
  endforeach()
endif()

# ---- Python module ----
if(MCBF_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
    OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_package(pybind11 2.12 CONFIG REQUIRED)
  file(GLOB MCBF_BINDING_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/bindings/*.cpp)
  # NO_EXTRAS: no link-time optimisation of the whole module (minutes of linking on 2 cores for
  # nothing measurable: the control-step code is templates compiled inside each binding TU).
  pybind11_add_module(_core NO_EXTRAS ${MCBF_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE mcbf::mcbf)
  target_include_directories(_core PRIVATE ${PROJECT_SOURCE_DIR}/cpp/bindings)
  install(TARGETS _core DESTINATION mcbf)
  # The shipped scenarios travel inside the wheel, so `mcbf run turn90` works from anywhere.
  install(DIRECTORY scenarios/ DESTINATION mcbf/scenarios FILES_MATCHING PATTERN "*.toml" PATTERN "*.md")
  # ... and into the environment's share/mcbf/scenarios, where the apps in its bin find them by name.
  install(DIRECTORY scenarios/ DESTINATION ${SKBUILD_DATA_DIR}/share/mcbf/scenarios
    FILES_MATCHING PATTERN "*.toml" PATTERN "*.md")
endif()
