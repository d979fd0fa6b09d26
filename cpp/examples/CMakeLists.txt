# The example controller is built twice: here in the build tree (so it compiles with the library),
# and by ctest as an outside project against the *installed* package (install_test.cmake), which is
# what a controller that find_package(cmlarm)s sees.
add_executable(reach_example reach_example.cpp)
target_link_libraries(reach_example PRIVATE cmlarm::cmlarm)
cmlarm_warnings(reach_example)

add_test(NAME example_against_installed_package
  COMMAND ${CMAKE_COMMAND}
    -DCMLARM_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCMLARM_EXAMPLE_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}
    -DCMLARM_PREFIX_PATH=${CMAKE_PREFIX_PATH}
    -DCMLARM_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed-test
    -DCMLARM_CONFIG=$<CONFIG>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
