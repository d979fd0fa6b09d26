find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core MODULE
  module.cpp
  common.cpp
  settings.cpp
  hypervector.cpp
  fpe.cpp
  cml.cpp
  factorize.cpp
  arm.cpp
)
target_link_libraries(_core PRIVATE cmlarm::cmlarm)
# The one version number is the CMake project's; pyproject reads it from CMakeLists.txt.
target_compile_definitions(_core PRIVATE CMLARM_VERSION="${PROJECT_VERSION}")
cmlarm_warnings(_core)
install(TARGETS _core LIBRARY DESTINATION cmlarm)
