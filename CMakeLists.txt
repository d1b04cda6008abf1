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
option(MCBF_BUILD_BENCHMARKS "Build mcbf-bench-step and mcbf-soak, the timed loops of `mcbf bench` and `mcbf soak`" ${_mcbf_default_cpp})
option(MCBF_BUILD_MICROBENCHMARKS "Build the Google Benchmark micro-benchmarks of tools/bench (libbenchmark-dev)" OFF)
option(MCBF_BUILD_PYTHON "Build the pybind11 module mcbf._core" ${_mcbf_default_python})

# Sanitizers for every target of this tree: tools/build's C++ test tree (build/cpp) is built with
# address,undefined, tools/sanitize's build/tsan with thread. Empty: none (the package, a user's build).
set(MCBF_SANITIZE "" CACHE STRING "Sanitizers for every target of this tree (-fsanitize=...), e.g. address,undefined")
# -O1 -g1 whatever the build type: instrumented code at -O3 compiles several times slower and finds
# nothing more; -g1 gives the reports their source lines. Of UndefinedBehaviorSanitizer's checks, those
# AddressSanitizer makes already (null, object-size, pointer-overflow: what is dereferenced is checked
# against its object; a misaligned Eigen access faults, which it reports) and vptr (nothing of the
# library dispatches virtually) are left out: together they cost as much compile time as all the
# others (signed overflow, shifts, bool and enum loads, float casts, bounds, return, unreachable...).
if(MCBF_SANITIZE)
  set(_mcbf_sanitize_options -fsanitize=${MCBF_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g1)
  if(MCBF_SANITIZE MATCHES "undefined" AND MCBF_SANITIZE MATCHES "address")
    list(APPEND _mcbf_sanitize_options -fno-sanitize=vptr,alignment,null,object-size,pointer-overflow)
  endif()
  add_compile_options(${_mcbf_sanitize_options})
  add_link_options(-fsanitize=${MCBF_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Scenario files (TOML): Debian's libtomlplusplus-dev, private to cpp/src (no installed header needs it).
find_package(tomlplusplus REQUIRED)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- mcbf::mcbf: header-first, with the non-template parts in cpp/src ----
file(GLOB MCBF_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(mcbf STATIC ${MCBF_SOURCES})
add_library(mcbf::mcbf ALIAS mcbf)
target_include_directories(mcbf PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mcbf PUBLIC Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus)
target_compile_features(mcbf PUBLIC cxx_std_17)
target_compile_options(mcbf PRIVATE -Wall -Wextra)
# Where mcbf::find_scenario looks for shipped scenarios besides $MCBF_SCENARIO_PATH and the running
# executable's ../share/mcbf/scenarios: this source tree (binaries of a build tree) and, for a plain
# `cmake --install`, the prefix's share/mcbf/scenarios (a wheel's prefix is a staging folder: unused).
set_property(SOURCE ${PROJECT_SOURCE_DIR}/cpp/src/scenario_search.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  MCBF_SOURCE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
if(NOT DEFINED SKBUILD)
  set_property(SOURCE ${PROJECT_SOURCE_DIR}/cpp/src/scenario_search.cpp APPEND PROPERTY COMPILE_DEFINITIONS
    MCBF_INSTALL_SCENARIO_DIR="${CMAKE_INSTALL_FULL_DATADIR}/mcbf/scenarios")
endif()
# ... and, for the users of an installed package, the share/mcbf/scenarios of the prefix their
# find_package(mcbf) found, wherever it was installed or moved to: their own code passes it to the
# library (installed_scenario_dir() in mcbf/scenario/search.hpp).
if(IS_ABSOLUTE "${CMAKE_INSTALL_DATADIR}")
  set(_mcbf_installed_scenarios "${CMAKE_INSTALL_DATADIR}/mcbf/scenarios")
else()
  set(_mcbf_installed_scenarios "$<INSTALL_PREFIX>/${CMAKE_INSTALL_DATADIR}/mcbf/scenarios")
endif()
target_compile_definitions(mcbf INTERFACE
  "$<INSTALL_INTERFACE:MCBF_INSTALLED_SCENARIO_DIR=\"${_mcbf_installed_scenarios}\">")

# In-tree users of what cpp/src keeps private (the TOML reader/writer: bindings, tests, fuzzers).
add_library(mcbf_internal INTERFACE)
target_include_directories(mcbf_internal INTERFACE ${PROJECT_SOURCE_DIR}/cpp/src)
target_link_libraries(mcbf_internal INTERFACE mcbf::mcbf tomlplusplus::tomlplusplus)
# The heap-allocation counter of the tests and benchmarks (it replaces the process's allocator).
add_library(mcbf_testing INTERFACE)
target_include_directories(mcbf_testing INTERFACE ${PROJECT_SOURCE_DIR}/cpp/testing)

# ---- mcbf::lcm: the LCM layer (mcbf/lcm/: wire checks, daemon, watchdog) and the message types
# generated from msgs/*.lcm (never committed); needs liblcm-dev ----
include(cmake/lcm_messages.cmake)

# ---- install: the library, its headers, the LCM layer and messages when built, the shipped
# scenarios. Each rule installs what was built: `cmake --build --target mcbf` then `cmake --install`
# works (the apps' and the LCM rules are OPTIONAL or absent). ----
if(NOT DEFINED SKBUILD)
  install(TARGETS mcbf EXPORT mcbfTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT library)
  install(DIRECTORY cpp/include/mcbf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT library)
  install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mcbf/scenarios COMPONENT library
    FILES_MATCHING PATTERN "*.toml" PATTERN "*.md")
  if(TARGET mcbf_lcm)
    # Building the library generates the message headers too: the install of a tree where only
    # `--target mcbf` was built is then as complete as its mcbfTargets says.
    add_dependencies(mcbf mcbf_lcm_generate)
    install(TARGETS mcbf_lcm EXPORT mcbfTargets COMPONENT library)
    install(DIRECTORY ${MCBF_LCM_CPP_DIR}/mcbf/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mcbf COMPONENT library
      OPTIONAL FILES_MATCHING PATTERN "*_t.hpp")
  endif()
  install(EXPORT mcbfTargets NAMESPACE mcbf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcbf COMPONENT library)
  if(TARGET mcbf_lcm)
    set(MCBF_CONFIG_WITH_LCM ON)
  else()
    set(MCBF_CONFIG_WITH_LCM OFF)
  endif()
  configure_package_config_file(cmake/mcbfConfig.cmake.in ${PROJECT_BINARY_DIR}/mcbfConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcbf)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/mcbfConfigVersion.cmake COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/mcbfConfig.cmake ${PROJECT_BINARY_DIR}/mcbfConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcbf COMPONENT library)
endif()

# ---- apps: mcbf-controller (the LCM daemon), mcbf-plant (the LCM plant simulator) ----
if(MCBF_BUILD_APPS)
  add_subdirectory(cpp/apps)
endif()

# ---- tests: every tests/cpp/<folder>/test_*.cpp is one GoogleTest executable ----
if(MCBF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB_RECURSE MCBF_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/cpp/test_*.cpp)
  foreach(src ${MCBF_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE mcbf_internal mcbf_testing GTest::gtest GTest::gtest_main)
    # Tests check correctness, not speed: -O1 cuts their compile time (CI budget on 2 cores).
    target_compile_options(${name} PRIVATE -O1)
    if(src MATCHES "/tests/cpp/lcm/")
      if(NOT TARGET mcbf_lcm)
        message(FATAL_ERROR "${name} needs the LCM layer: install liblcm-dev (tools/install-deps)")
      endif()
      target_link_libraries(${name} PRIVATE mcbf::lcm)
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endforeach()
  # The install as a C++ user meets it: this tree installed and moved, examples/ built against it with
  # find_package(mcbf) and run (tests/install/test_installed_examples.cmake).
  if(NOT DEFINED SKBUILD)
    if(TARGET mcbf_lcm)
      set(_mcbf_with_lcm ON)
    else()
      set(_mcbf_with_lcm OFF)
    endif()
    add_test(NAME installed_examples COMMAND ${CMAKE_COMMAND}
      -D MCBF_BUILD_DIR=${PROJECT_BINARY_DIR} -D EXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples
      -D WORK_DIR=${PROJECT_BINARY_DIR}/installed_examples -D GENERATOR=${CMAKE_GENERATOR}
      -D MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM} -D CXX_COMPILER=${CMAKE_CXX_COMPILER} -D NM=${CMAKE_NM}
      -D WITH_LCM=${_mcbf_with_lcm} -D SANITIZE=${MCBF_SANITIZE} -D JOBS=2 -P ${PROJECT_SOURCE_DIR}/tests/install/test_installed_examples.cmake)
    # It compiles (two jobs): ctest -j counts it as two tests' worth of cores.
    set_tests_properties(installed_examples PROPERTIES PROCESSORS 2 TIMEOUT 1200 LABELS install)
  endif()
endif()

# ---- benchmarks: mcbf-bench-step and mcbf-soak (the timed loops of `mcbf bench` and `mcbf soak`,
# with their own allocation counter; installed like the apps, so that the commands work from an
# installed package), and the Google Benchmark micro-benchmarks for finding hot spots ----
if(MCBF_BUILD_BENCHMARKS)
  # One benchmark executable from tools/bench/SOURCE.cpp, installed beside the package's scripts.
  function(mcbf_add_benchmark name source)
    add_executable(${name} tools/bench/${source}.cpp)
    target_link_libraries(${name} PRIVATE ${ARGN})
    if(DEFINED SKBUILD)
      install(TARGETS ${name} DESTINATION ${SKBUILD_SCRIPTS_DIR})
    else()
      install(TARGETS ${name} DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT benchmarks OPTIONAL)
    endif()
  endfunction()
  mcbf_add_benchmark(mcbf-bench-step bench_step mcbf::mcbf mcbf_testing)
  mcbf_add_benchmark(mcbf-soak soak mcbf::mcbf mcbf_testing)
  # The vehicle's side of an LCM round trip to a deployed mcbf-controller (`mcbf bench`'s latency),
  # and the floor under it: the same transport answered without control work.
  if(TARGET mcbf_lcm)
    mcbf_add_benchmark(mcbf-latency-probe latency_probe mcbf::lcm)
    mcbf_add_benchmark(mcbf-echo echo_responder mcbf::lcm)
    target_compile_options(mcbf-latency-probe PRIVATE -Wall -Wextra)
    target_compile_options(mcbf-echo PRIVATE -Wall -Wextra)
  endif()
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
  target_link_libraries(_core PRIVATE mcbf_internal)
  if(TARGET mcbf_lcm)
    # The LCM wire checks for the log reader (bind_lcm_wire.cpp): the generated headers and
    # lcm_coretypes.h only; the module does not link liblcm.
    add_dependencies(_core mcbf_lcm_generate)
    target_include_directories(_core PRIVATE ${MCBF_LCM_CPP_DIR} ${LCM_INCLUDE_DIRS})
    target_compile_definitions(_core PRIVATE MCBF_WITH_LCM)
  endif()
  target_include_directories(_core PRIVATE ${PROJECT_SOURCE_DIR}/cpp/bindings)
  # Installed by scikit-build-core only: a C++ tree's module is used where it was built
  # (tools/dev-build), and its `cmake --install` is the C++ package's.
  if(DEFINED SKBUILD)
    install(TARGETS _core DESTINATION mcbf)
    # The shipped scenarios travel inside the wheel, so `mcbf run turn90` works from anywhere.
    install(DIRECTORY scenarios/ DESTINATION mcbf/scenarios FILES_MATCHING PATTERN "*.toml" PATTERN "*.md")
    # ... and into the environment's share/mcbf/scenarios, where the apps in its bin find them by name.
    install(DIRECTORY scenarios/ DESTINATION ${SKBUILD_DATA_DIR}/share/mcbf/scenarios
      FILES_MATCHING PATTERN "*.toml" PATTERN "*.md")
  endif()
endif()
