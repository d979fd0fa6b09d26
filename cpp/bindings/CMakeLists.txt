find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
# No link-time optimization (pybind11 adds -flto unless told): the bindings are conversion only, and LTO's link
# ran after every other step, alone, for 18 CPU seconds of the build (docs/guide/cpp.md: build time).
if(NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()
# In this order so that a unity build's batches of four (4, 4 and 3 files) take about as long each (arm.cpp and
# factorize.cpp are the longest files, the module, common and settings the shortest).
pybind11_add_module(_core MODULE
  module.cpp
  arm.cpp
  common.cpp
  factorize.cpp
  settings.cpp
  cml.cpp
  hypervector.cpp
  fpe.cpp
  rotating_base.cpp
  scene.cpp
  scene3d.cpp
)
target_link_libraries(_core PRIVATE cmlarm::cmlarm)
# With -DCMAKE_UNITY_BUILD=ON (the wheel's build): batches of four files (three), which build side by side.
set_target_properties(_core PROPERTIES UNITY_BUILD_BATCH_SIZE 4)
# The one version number is the CMake project's; pyproject reads it from CMakeLists.txt.
target_compile_definitions(_core PRIVATE CMLARM_VERSION="${PROJECT_VERSION}")
cmlarm_warnings(_core)
install(TARGETS _core LIBRARY DESTINATION cmlarm)
