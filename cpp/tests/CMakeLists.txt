find_package(GTest CONFIG REQUIRED)
include(GoogleTest)
set(CMLARM_TESTS
  test_hypervector
  test_fpe
  test_cml
  test_codebooks
  test_factorize
  test_batch
  test_solutions
  test_exhaustive
  test_preset
  test_bounds
  test_local_search
  test_arm
  test_controller
  test_track
  test_rotating_base
  test_scene
  test_scene3d
)
foreach(t IN LISTS CMLARM_TESTS)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE cmlarm::cmlarm GTest::gtest GTest::gtest_main)
  cmlarm_warnings(${t})
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60)
endforeach()
