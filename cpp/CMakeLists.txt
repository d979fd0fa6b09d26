include(GNUInstallDirs)
add_library(cmlarm
  src/hypervector/hypervector.cpp
  src/hypervector/fpe.cpp
  src/cml/cml.cpp
  src/cml/cml_graphs.cpp
  src/cml/cml_builders.cpp
  src/cml/cml_learning.cpp
  src/factorize/codebooks.cpp
  src/factorize/factorize_config.cpp
  src/factorize/target.cpp
  src/factorize/method.cpp
  src/factorize/resonator.cpp
  src/factorize/hopfield.cpp
  src/factorize/engine.cpp
  src/factorize/round.cpp
  src/factorize/pair_ascent.cpp
  src/factorize/factorize.cpp
  src/factorize/batch.cpp
  src/factorize/solutions.cpp
  src/factorize/exhaustive.cpp
  src/arm/arm_spec.cpp
  src/arm/preset.cpp
  src/geometry/bounds.cpp
  src/factorize/local_search.cpp
  src/arm/arm.cpp
  src/geometry/rotating_base.cpp
  src/geometry/scene.cpp
  src/geometry/scene3d.cpp
  src/controller/reach_config.cpp
  src/controller/track_config.cpp
  src/controller/motion_result.cpp
  src/controller/controller.cpp
  src/controller/aim.cpp
  src/controller/motion.cpp
  src/controller/around.cpp
  src/controller/detour.cpp
  src/controller/least_change.cpp
  src/controller/reach.cpp
  src/controller/track.cpp
  src/common/interrupt.cpp
)
add_library(cmlarm::cmlarm ALIAS cmlarm)
target_include_directories(cmlarm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The sources include each other's internal headers by folder ("factorize/engine.hpp"); those are not installed.
target_include_directories(cmlarm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cmlarm PUBLIC Eigen3::Eigen Threads::Threads)
set_target_properties(cmlarm PROPERTIES POSITION_INDEPENDENT_CODE ON)
# A unity build (-DCMAKE_UNITY_BUILD=ON, which the Python module's build sets) compiles the sources in batches of
# 15 instead of one by one: Eigen's headers are read three times instead of 38 times. The pseudo-inverse's SVD
# (hypervector.cpp), the longest file to compile by far, stays alone, so that it builds beside the batches.
set_target_properties(cmlarm PROPERTIES UNITY_BUILD_BATCH_SIZE 15)
set_source_files_properties(src/hypervector/hypervector.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
if(NOT CMLARM_COMPLEX128)
  target_compile_definitions(cmlarm PUBLIC CMLARM_COMPLEX128=0)
endif()
if(CMLARM_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=native" CMLARM_HAS_MARCH_NATIVE)
  if(CMLARM_HAS_MARCH_NATIVE)
    target_compile_options(cmlarm PUBLIC -march=native)
  endif()
endif()
cmlarm_warnings(cmlarm)

# Installed as a CMake package, for controllers that find_package(cmlarm). Not part of the wheel.
if(NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  install(TARGETS cmlarm EXPORT cmlarmTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/cmlarm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT cmlarmTargets NAMESPACE cmlarm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmlarm)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cmlarmConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/cmlarmConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmlarm)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cmlarmConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cmlarmConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/cmlarmConfigVersion.cmake
                ${PROJECT_SOURCE_DIR}/cmake/FindEigenWithCmeel.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmlarm)
endif()
