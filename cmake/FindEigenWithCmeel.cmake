# Find Eigen 3.4: first wherever CMake normally looks (a system package such as Debian's
# libeigen3-dev), then under <prefix>/cmeel.prefix for each prefix of CMAKE_PREFIX_PATH, which is
# where the cmeel-eigen wheel puts it (scikit-build-core adds the build environment's site-packages
# to CMAKE_PREFIX_PATH).
find_package(Eigen3 3.4 CONFIG QUIET)
if(NOT Eigen3_FOUND)
  set(_cmlarm_cmeel_prefixes "")
  foreach(_prefix IN LISTS CMAKE_PREFIX_PATH)
    if(EXISTS "${_prefix}/cmeel.prefix")
      list(APPEND _cmlarm_cmeel_prefixes "${_prefix}/cmeel.prefix")
    endif()
  endforeach()
  list(PREPEND CMAKE_PREFIX_PATH ${_cmlarm_cmeel_prefixes})
  find_package(Eigen3 3.4 CONFIG REQUIRED)
  message(STATUS "cmlarm: Eigen ${Eigen3_VERSION} from cmeel (${Eigen3_DIR})")
else()
  message(STATUS "cmlarm: Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")
endif()
