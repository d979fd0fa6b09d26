# Find Eigen 3.4, in this order:
#  1. wherever CMake normally looks (a system package such as Debian's libeigen3-dev, CMAKE_PREFIX_PATH);
#  2. under <prefix>/cmeel.prefix for each prefix of CMAKE_PREFIX_PATH, which is where the cmeel-eigen
#     wheel puts it (scikit-build-core adds the build environment's site-packages to CMAKE_PREFIX_PATH);
#  3. under the cmeel.prefix of the site-packages of the Python that Python_EXECUTABLE names, else of the
#     active virtual environment's (VIRTUAL_ENV, CONDA_PREFIX), else of the python3 on PATH (after
#     `python3 -m pip install cmeel-eigen`, a plain `cmake -S . -B build` finds it).
# Fails with the command that installs it when none of them has it.
find_package(Eigen3 3.4 CONFIG QUIET)
if(NOT Eigen3_FOUND)
  set(_cmlarm_eigen_prefixes ${CMAKE_PREFIX_PATH})
  if(Python_EXECUTABLE)
    set(_cmlarm_eigen_python "${Python_EXECUTABLE}")
  else()
    # An active virtual environment's Python first: a cmake launched through a shim (pyenv's) may see a PATH
    # that puts another Python ahead of the environment's.
    set(_cmlarm_python_hints "")
    if(DEFINED ENV{VIRTUAL_ENV})
      list(APPEND _cmlarm_python_hints "$ENV{VIRTUAL_ENV}/bin")
    endif()
    if(DEFINED ENV{CONDA_PREFIX})
      list(APPEND _cmlarm_python_hints "$ENV{CONDA_PREFIX}/bin")
    endif()
    find_program(CMLARM_EIGEN_PYTHON NAMES python3 python HINTS ${_cmlarm_python_hints}
                 DOC "The Python whose cmeel-eigen cmlarm's build may use")
    set(_cmlarm_eigen_python "${CMLARM_EIGEN_PYTHON}")
  endif()
  set(_cmlarm_eigen_site "")
  if(_cmlarm_eigen_python)
    execute_process(COMMAND "${_cmlarm_eigen_python}" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
                    OUTPUT_VARIABLE _cmlarm_eigen_site OUTPUT_STRIP_TRAILING_WHITESPACE
                    RESULT_VARIABLE _cmlarm_eigen_rc ERROR_QUIET)
    if(_cmlarm_eigen_rc EQUAL 0 AND _cmlarm_eigen_site)
      list(APPEND _cmlarm_eigen_prefixes "${_cmlarm_eigen_site}")
    endif()
  endif()
  set(_cmlarm_cmeel_prefixes "")
  foreach(_prefix IN LISTS _cmlarm_eigen_prefixes)
    if(EXISTS "${_prefix}/cmeel.prefix")
      list(APPEND _cmlarm_cmeel_prefixes "${_prefix}/cmeel.prefix")
    endif()
  endforeach()
  if(_cmlarm_cmeel_prefixes)
    find_package(Eigen3 3.4 CONFIG QUIET PATHS ${_cmlarm_cmeel_prefixes} NO_DEFAULT_PATH)
  endif()
  if(NOT Eigen3_FOUND)
    if(NOT _cmlarm_eigen_python)
      set(_cmlarm_eigen_python python3)
    endif()
    message(FATAL_ERROR
      "cmlarm needs Eigen 3.4 and found none: no system package, nothing under CMAKE_PREFIX_PATH "
      "(${CMAKE_PREFIX_PATH}), no cmeel-eigen in the site-packages of ${_cmlarm_eigen_python} "
      "(${_cmlarm_eigen_site}). Install it, then configure again:\n"
      "  ${_cmlarm_eigen_python} -m pip install cmeel-eigen\n"
      "(or, as root on Debian / Ubuntu: apt-get install libeigen3-dev; or -DPython_EXECUTABLE=<a Python "
      "that has cmeel-eigen>; or -DCMAKE_PREFIX_PATH=<the prefix of an Eigen 3.4>)")
  endif()
  message(STATUS "cmlarm: Eigen ${Eigen3_VERSION} from cmeel (${Eigen3_DIR})")
else()
  message(STATUS "cmlarm: Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")
endif()
