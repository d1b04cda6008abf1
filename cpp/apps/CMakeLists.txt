# The LCM apps: mcbf-controller (the safety layer as a daemon) and mcbf-plant (a scenario's vehicle).
# They need the generated message types (cmake/lcm_messages.cmake) and liblcm-dev.
if(NOT TARGET mcbf_lcm_messages AND DEFINED SKBUILD)
  message(WARNING "liblcm-dev not found: mcbf-controller and mcbf-plant are not installed (tools/install-deps)")
  return()
endif()
if(NOT TARGET mcbf_lcm_messages)
  message(FATAL_ERROR "MCBF_BUILD_APPS needs the LCM message types: install liblcm-dev, liblcm-bin and "
                      "libglib2.0-dev (tools/install-deps), or configure with -DMCBF_BUILD_APPS=OFF")
endif()

add_library(mcbf_apps INTERFACE)
target_include_directories(mcbf_apps INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mcbf_apps INTERFACE mcbf::mcbf mcbf_lcm_messages)

foreach(app controller plant)
  add_executable(mcbf-${app} mcbf_${app}.cpp)
  target_link_libraries(mcbf-${app} PRIVATE mcbf_apps)
  target_compile_options(mcbf-${app} PRIVATE -Wall -Wextra)
endforeach()

if(DEFINED SKBUILD)
  # `pip install .` puts the two apps into the environment's bin, next to the `mcbf` command.
  install(TARGETS mcbf-controller mcbf-plant DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  install(TARGETS mcbf-controller mcbf-plant DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
