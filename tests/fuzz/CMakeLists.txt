# libFuzzer harnesses (tests/fuzz/fuzz_*.cpp), built with clang in their own tree (tools/fuzz builds
# build/fuzz). A separate project rather than an option of the top-level build: the gcc trees stay
# untouched, and the sanitized library is only the sources the harnesses need (the scenario parser and
# the TOML reader/writer; the reference planner, the controller and the check at load for the
# controller harness) plus the LCM headers
# generated from msgs/*.lcm.
cmake_minimum_required(VERSION 3.20)
project(mcbf_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzzers need clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
get_filename_component(MCBF_ROOT "${PROJECT_SOURCE_DIR}/../.." ABSOLUTE)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_program(MCBF_LCM_GEN NAMES lcm-gen PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MCBF_LCM_GEN)
  find_program(MCBF_LCM_GEN NAMES lcm-gen REQUIRED)
endif()

# -O1 -g: fast enough to fuzz, quick to build on 2 cores, readable stacks. Every sanitizer report
# aborts (no recovery), so libFuzzer stops and keeps the input.
set(MCBF_SAN -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(-O1 -g ${MCBF_SAN} -fsanitize=fuzzer-no-link)
add_link_options(${MCBF_SAN})

# The LCM message headers (C++ only; decoding needs lcm_coretypes.h, not liblcm).
file(GLOB MCBF_LCM_FILES CONFIGURE_DEPENDS ${MCBF_ROOT}/msgs/*.lcm)
set(MCBF_LCM_CPP_DIR ${PROJECT_BINARY_DIR}/lcmtypes/cpp)
set(_headers "")
foreach(lcm ${MCBF_LCM_FILES})
  get_filename_component(type ${lcm} NAME_WE)
  list(APPEND _headers ${MCBF_LCM_CPP_DIR}/mcbf/${type}.hpp)
endforeach()
add_custom_command(OUTPUT ${_headers}
  COMMAND ${MCBF_LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${MCBF_LCM_CPP_DIR} ${MCBF_LCM_FILES}
  DEPENDS ${MCBF_LCM_FILES} COMMENT "lcm-gen: msgs/*.lcm -> C++" VERBATIM)
add_custom_target(fuzz_lcm_generate DEPENDS ${_headers})

add_library(mcbf_fuzz_lib STATIC ${MCBF_ROOT}/cpp/src/scenario.cpp ${MCBF_ROOT}/cpp/src/scenario_search.cpp
  ${MCBF_ROOT}/cpp/src/toml_text.cpp ${MCBF_ROOT}/cpp/src/covering.cpp)
target_include_directories(mcbf_fuzz_lib PUBLIC ${MCBF_ROOT}/cpp/include ${MCBF_ROOT}/cpp/src)
target_link_libraries(mcbf_fuzz_lib PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus)

foreach(name fuzz_scenario fuzz_lcm_messages)
  add_executable(${name} ${PROJECT_SOURCE_DIR}/${name}.cpp ${PROJECT_SOURCE_DIR}/parser_only.cpp)
  target_link_libraries(${name} PRIVATE mcbf_fuzz_lib)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# The scenario harness with the controller steps: minutes of compiling (the controller's templates
# under the sanitizers), so not part of the default build; tools/fuzz --long builds it.
add_executable(fuzz_scenario_controller EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/fuzz_scenario.cpp
  ${MCBF_ROOT}/cpp/src/reference.cpp ${MCBF_ROOT}/cpp/src/scenario_check.cpp
  ${MCBF_ROOT}/cpp/src/instantiations_msttr.cpp ${MCBF_ROOT}/cpp/src/instantiations_ssttr.cpp)
target_compile_definitions(fuzz_scenario_controller PRIVATE MCBF_FUZZ_CONTROLLER)
target_link_libraries(fuzz_scenario_controller PRIVATE mcbf_fuzz_lib)
target_link_options(fuzz_scenario_controller PRIVATE -fsanitize=fuzzer)
target_include_directories(fuzz_lcm_messages PRIVATE ${MCBF_LCM_CPP_DIR})
add_dependencies(fuzz_lcm_messages fuzz_lcm_generate)
