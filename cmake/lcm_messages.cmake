# LCM message types in msgs/*.lcm: C++ headers and Python modules generated at build time with
# Debian's lcm-gen (by path: the PyPI lcm wheel ships another lcm-gen that may come first on PATH).
#   target mcbf_lcm (mcbf::lcm)  the LCM layer: mcbf/lcm/*.hpp with the generated <mcbf/state_t.hpp> ...,
#                                linked with liblcm (pkg-config)
#   ${MCBF_LCM_PYTHON_DIR}       the generated Python package (installed as mcbf.lcmtypes)
find_program(MCBF_LCM_GEN NAMES lcm-gen PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MCBF_LCM_GEN)
  find_program(MCBF_LCM_GEN NAMES lcm-gen)
endif()
if(NOT MCBF_LCM_GEN)
  message(WARNING "lcm-gen not found: the LCM message types are not built (install liblcm-bin)")
  return()
endif()

file(GLOB MCBF_LCM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/msgs/*.lcm)
set(MCBF_LCM_CPP_DIR ${PROJECT_BINARY_DIR}/lcmtypes/cpp)
set(MCBF_LCM_PYTHON_DIR ${PROJECT_BINARY_DIR}/lcmtypes/python/mcbf)
set(_headers "")
set(_modules "")
foreach(lcm ${MCBF_LCM_FILES})
  get_filename_component(type ${lcm} NAME_WE)
  list(APPEND _headers ${MCBF_LCM_CPP_DIR}/mcbf/${type}.hpp)
  list(APPEND _modules ${MCBF_LCM_PYTHON_DIR}/${type}.py)
endforeach()
add_custom_command(
  OUTPUT ${_headers} ${_modules} ${MCBF_LCM_PYTHON_DIR}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${PROJECT_BINARY_DIR}/lcmtypes
  COMMAND ${MCBF_LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${MCBF_LCM_CPP_DIR} ${MCBF_LCM_FILES}
  COMMAND ${MCBF_LCM_GEN} -p --ppath ${PROJECT_BINARY_DIR}/lcmtypes/python ${MCBF_LCM_FILES}
  DEPENDS ${MCBF_LCM_FILES}
  COMMENT "lcm-gen: msgs/*.lcm -> C++ and Python"
  VERBATIM)
add_custom_target(mcbf_lcm_generate ALL DEPENDS ${_headers} ${_modules})

# The C++ side (liblcm): for the C++ tree, and under scikit-build-core when the apps are built
# (`pip install .` then installs mcbf-controller and mcbf-plant; without liblcm-dev it skips them).
if(NOT DEFINED SKBUILD OR MCBF_BUILD_APPS)
  find_package(PkgConfig REQUIRED)
  if(DEFINED SKBUILD)
    pkg_check_modules(LCM IMPORTED_TARGET lcm)
  else()
    pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
  endif()
  if(LCM_FOUND)
    add_library(mcbf_lcm INTERFACE)
    add_library(mcbf::lcm ALIAS mcbf_lcm)
    set_target_properties(mcbf_lcm PROPERTIES EXPORT_NAME lcm)
    add_dependencies(mcbf_lcm mcbf_lcm_generate)
    target_include_directories(mcbf_lcm INTERFACE $<BUILD_INTERFACE:${MCBF_LCM_CPP_DIR}>)
    target_link_libraries(mcbf_lcm INTERFACE mcbf::mcbf PkgConfig::LCM)
  endif()
endif()
if(MCBF_BUILD_PYTHON AND DEFINED SKBUILD)
  install(DIRECTORY ${MCBF_LCM_PYTHON_DIR}/ DESTINATION mcbf/lcmtypes FILES_MATCHING PATTERN "*.py")
endif()
