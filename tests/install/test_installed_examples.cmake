# The ctest installed_examples: what a C++ user of an installed mcbf does, end to end.
#   1. `cmake --install` this build tree (whatever subset of it was built) into a staging folder, then
#      move that folder: the package must not depend on where it was installed;
#   2. configure examples/ against the moved prefix (find_package(mcbf), nothing from this tree),
#      build every example (-O1: they check results, not speed) and run each; an example exits
#      non-zero when its result is wrong;
#   3. the examples that load "turn90" by name must have found it in the moved prefix's
#      share/mcbf/scenarios (they print the file they loaded).
# Run by ctest as: cmake -D MCBF_BUILD_DIR=... -D EXAMPLES_DIR=... -D WORK_DIR=... -D GENERATOR=...
#   -D MAKE_PROGRAM=... -D CXX_COMPILER=... -D NM=... -D WITH_LCM=ON|OFF [-D SANITIZE=address,...] -D JOBS=2
#   -P test_installed_examples.cmake
cmake_minimum_required(VERSION 3.20)

foreach(var MCBF_BUILD_DIR EXAMPLES_DIR WORK_DIR GENERATOR CXX_COMPILER WITH_LCM)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "installed_examples: -D ${var}=... is required")
  endif()
endforeach()
if(NOT DEFINED JOBS)
  set(JOBS 2)
endif()

string(TIMESTAMP _start "%s")
set(_phase_start ${_start})
# Seconds since the previous call, for the summary line.
macro(phase_took name)
  string(TIMESTAMP _now "%s")
  math(EXPR _took "${_now} - ${_phase_start}")
  string(APPEND _times " ${name} ${_took} s,")
  set(_phase_start ${_now})
endmacro()

# Runs a command; fails the test with its output unless it exits 0. The output is in `run_output`.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  set(run_output "${out}" PARENT_SCOPE)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " command "${ARGN}")
    message(FATAL_ERROR "installed_examples: ${what} failed (exit ${rc}):\n  ${command}\n${out}")
  endif()
endfunction()

# A user's environment must not lead the examples to the scenarios by another way.
unset(ENV{MCBF_SCENARIO_PATH})

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(staging "${WORK_DIR}/staging")
set(prefix "${WORK_DIR}/moved/prefix")
run("cmake --install" "${CMAKE_COMMAND}" --install "${MCBF_BUILD_DIR}" --prefix "${staging}")
file(MAKE_DIRECTORY "${WORK_DIR}/moved")
file(RENAME "${staging}" "${prefix}")
file(REAL_PATH "${prefix}" prefix)
foreach(expected include/mcbf/mcbf.hpp share/mcbf/scenarios/turn90.toml share/mcbf/scenarios/cluttered.toml)
  if(NOT EXISTS "${prefix}/${expected}")
    message(FATAL_ERROR "installed_examples: the install has no ${expected}")
  endif()
endforeach()
if(WITH_LCM AND NOT EXISTS "${prefix}/include/mcbf/state_t.hpp")
  message(FATAL_ERROR "installed_examples: the install has mcbf::lcm but not its message headers (mcbf/state_t.hpp)")
endif()
# The inline functions of mcbf/scenario/search.hpp read the user's MCBF_INSTALLED_SCENARIO_DIR: a copy
# compiled into the library (a call from cpp/src) would be one without it, and could be the one linked.
if(NM)
  execute_process(COMMAND "${NM}" -C "${prefix}/lib/libmcbf.a" OUTPUT_VARIABLE symbols ERROR_QUIET)
  foreach(function load_scenario find_scenario shipped_scenarios scenario_dirs installed_scenario_dir)
    string(FIND "${symbols}" "mcbf::${function}(" at)
    if(at GREATER -1)
      message(FATAL_ERROR "installed_examples: libmcbf.a defines the inline mcbf::${function}: cpp/src must call "
                          "mcbf::detail::${function} instead")
    endif()
  endforeach()
endif()
phase_took(install)

set(build "${WORK_DIR}/examples")
set(configure_args -S "${EXAMPLES_DIR}" -B "${build}" -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_CXX_FLAGS_RELEASE=-O1")
if(SANITIZE)  # an instrumented library links only into instrumented executables
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS=-fsanitize=${SANITIZE}" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SANITIZE}")
  # 04_lcm_client against the instrumented library stops in lcm-cpp's dispatch of its member-function
  # callback (UndefinedBehaviorSanitizer: "does not point to an object of type LCMMHUntypedSubscription",
  # then a fault), whether the example itself is instrumented or not, and runs clean with the plain
  # library under AddressSanitizer. Not resolved yet; the daemon it embeds runs under both sanitizers
  # in tests/cpp/lcm (memq and UDP). Here it is left out; a plain tree (MCBF_SANITIZE=) runs it.
  set(WITH_LCM OFF)
endif()
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
run("configuring examples/" "${CMAKE_COMMAND}" ${configure_args})
file(STRINGS "${build}/CMakeCache.txt" mcbf_dir REGEX "^mcbf_DIR:")
string(FIND "${mcbf_dir}" "${prefix}/" at)
if(NOT at GREATER -1)
  message(FATAL_ERROR "installed_examples: examples/ found another mcbf (${mcbf_dir}), not the one in ${prefix}")
endif()
phase_took(configure)
run("building examples/" "${CMAKE_COMMAND}" --build "${build}" -j ${JOBS})
phase_took(build)

set(examples 01_safety_filter 02_controller_loop 03_scenario_overrides 05_own_vehicle)
if(WITH_LCM)
  list(APPEND examples 04_lcm_client)
endif()
foreach(example ${examples})
  run("${example}" "${build}/${example}")
  message(STATUS "${example}:\n${run_output}")
  if(NOT example MATCHES "^(01_safety_filter|05_own_vehicle)$")  # the two that load no scenario by name
    string(FIND "${run_output}" "scenario: ${prefix}/share/mcbf/scenarios/turn90.toml" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "installed_examples: ${example} did not load turn90 from the installed ${prefix}")
    endif()
  endif()
endforeach()
phase_took(run)
message(STATUS "installed_examples:${_times} in ${build}")
