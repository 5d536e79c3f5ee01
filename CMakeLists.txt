cmake_minimum_required(VERSION 3.16.3)
project(StableMassSpringModels VERSION 0.1.0 LANGUAGES C CXX)

# Stable Mass-Spring Models: automatic model generation from one sample segmentation, and
# model-based segmentation by letting the model adapt to a new image.
#
# Two ways to build:
#  - standalone, against an installed ITK (Debian's libinsighttoolkit5-dev has no
#    ITKModuleExternal.cmake, so CMake/SMSMStandalone.cmake provides the small part of it we need);
#  - as a remote module inside an ITK source tree (ITK_SOURCE_DIR is set), through itk_module_impl().

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(SMSM_BUILD_TESTING "Build the tests" ON)
option(SMSM_BUILD_EXAMPLES "Build the example programs (run as tests)" ON)
option(SMSM_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(SMSM_BENCHMARK_MESH3 "Build the CGAL Mesh_3 peer benchmark (needs about 3 GB of compiler memory)" OFF)
option(SMSM_BUILD_PYTHON "Build the Python package smsm (when Python 3 and pybind11 are found)" ON)
option(SMSM_WARNINGS_AS_ERRORS "Treat compiler warnings in the module's own code as errors" OFF)
option(SMSM_NIIVUE "Fetch NiiVue (npm) for the interactive viewer of smsm report" ON)

if(NOT ITK_SOURCE_DIR)
  include(CMake/SMSMStandalone.cmake)
else()
  # Remote-module build inside ITK: ITK's macros create the module target from Modules/.
  set(StableMassSpringModels_NO_SRC 1)
  itk_module_impl()
  add_subdirectory(Modules)
  # ITK looks for wrapping descriptors in a lower-case wrapping/ folder; ours are in Wrapping/ (one folder, so
  # that checkouts on case-insensitive file systems work).
  if(ITK_WRAPPING)
    add_subdirectory(Wrapping)
  endif()
endif()
