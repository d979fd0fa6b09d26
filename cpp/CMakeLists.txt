include(GNUInstallDirs)
add_library(cmlarm
  src/hypervector.cpp
  src/fpe.cpp
  src/cml.cpp
  src/cml_graphs.cpp
  src/cml_builders.cpp
  src/cml_learning.cpp
  src/codebooks.cpp
  src/factorize_config.cpp
  src/target.cpp
  src/method.cpp
  src/resonator.cpp
  src/hopfield.cpp
  src/engine.cpp
  src/round.cpp
  src/pair_ascent.cpp
  src/factorize.cpp
  src/batch.cpp
  src/solutions.cpp
  src/exhaustive.cpp
  src/arm_spec.cpp
  src/preset.cpp
  src/bounds.cpp
  src/local_search.cpp
  src/arm.cpp
  src/reach_config.cpp
  src/track_config.cpp
  src/reach_result.cpp
  src/controller.cpp
  src/track.cpp
  src/interrupt.cpp
)
add_library(cmlarm::cmlarm ALIAS cmlarm)
target_include_directories(cmlarm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cmlarm PUBLIC Eigen3::Eigen Threads::Threads)
set_target_properties(cmlarm PROPERTIES POSITION_INDEPENDENT_CODE ON)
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
