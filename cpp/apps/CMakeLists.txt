# The LCM apps: mcbf-controller (the safety layer as a daemon) and mcbf-plant (a scenario's vehicle):
# their mains and the command line they share; the LCM logic is the library's (mcbf::lcm).
if(NOT TARGET mcbf_lcm AND DEFINED SKBUILD)
  message(WARNING "liblcm-dev not found: mcbf-controller and mcbf-plant are not installed (tools/install-deps)")
  return()
endif()
if(NOT TARGET mcbf_lcm)
  message(FATAL_ERROR "MCBF_BUILD_APPS needs the LCM message types: install liblcm-dev, liblcm-bin and "
                      "libglib2.0-dev (tools/install-deps), or configure with -DMCBF_BUILD_APPS=OFF")
endif()

foreach(app controller plant)
  add_executable(mcbf-${app} mcbf_${app}.cpp)
  target_link_libraries(mcbf-${app} PRIVATE mcbf::lcm)
  target_compile_options(mcbf-${app} PRIVATE -Wall -Wextra)
endforeach()

if(DEFINED SKBUILD)
  # `pip install .` puts the two apps into the environment's bin, next to the `mcbf` command.
  install(TARGETS mcbf-controller mcbf-plant DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  # OPTIONAL: a tree where only the library was built still installs.
  install(TARGETS mcbf-controller mcbf-plant DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT apps OPTIONAL)
endif()
