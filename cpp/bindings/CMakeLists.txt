find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core MODULE
  module.cpp
  common.cpp
  hypervector.cpp
  fpe.cpp
  cml.cpp
  factorize.cpp
  arm.cpp
)
target_link_libraries(_core PRIVATE cmlarm::cmlarm)
cmlarm_warnings(_core)
install(TARGETS _core LIBRARY DESTINATION cmlarm)
