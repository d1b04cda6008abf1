# The C++ examples, as a project of their own that uses an installed mcbf:
#   cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH=<mcbf's install prefix>
#   cmake --build build/examples && build/examples/01_safety_filter
cmake_minimum_required(VERSION 3.20)
project(mcbf_examples LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# mcbf::mcbf brings C++17, Eigen and toml++; the lcm component (mcbf::lcm) the LCM layer, the
# message types and liblcm, where mcbf was built with them.
find_package(mcbf 0.1 REQUIRED OPTIONAL_COMPONENTS lcm)

foreach(example 01_safety_filter 02_controller_loop 03_scenario_overrides 05_own_vehicle)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE mcbf::mcbf)
endforeach()

if(mcbf_lcm_FOUND)
  add_executable(04_lcm_client 04_lcm_client.cpp)
  target_link_libraries(04_lcm_client PRIVATE mcbf::lcm)
else()
  message(STATUS "mcbf has no LCM layer here (built without liblcm, or liblcm missing): 04_lcm_client is not built")
endif()
