# Standalone build against an installed ITK 5.2 (the Debian packages), VTK 9.1, CGAL 5.5, Eigen 3.4.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Read the module declaration once, so the ITK module list lives only in itk-module.cmake.
macro(itk_module _name)
  cmake_parse_arguments(_smsm_module "ENABLE_SHARED;EXCLUDE_FROM_DEFAULT" "DESCRIPTION"
                        "DEPENDS;COMPILE_DEPENDS;TEST_DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  set(SMSM_ITK_DEPENDS ${_smsm_module_DEPENDS} ${_smsm_module_PRIVATE_DEPENDS} ${_smsm_module_COMPILE_DEPENDS})
  set(SMSM_ITK_TEST_DEPENDS ${_smsm_module_TEST_DEPENDS})
  set(SMSM_DESCRIPTION "${_smsm_module_DESCRIPTION}")
endmacro()
include(${PROJECT_SOURCE_DIR}/itk-module.cmake)

find_package(ITK 5.2 REQUIRED COMPONENTS ${SMSM_ITK_DEPENDS} ${SMSM_ITK_TEST_DEPENDS})
include(${ITK_USE_FILE})
# ITK's headers are not ours: keep -Wall -Wextra for our code only (GCC ignores -I for a dir given as -isystem).
include_directories(SYSTEM ${ITK_INCLUDE_DIRS})

find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel IOXML IOImage IOGeometry IOPLY FiltersCore FiltersGeneral FiltersModeling
  FiltersSources ImagingCore ImagingGeneral RenderingCore RenderingOpenGL2 RenderingFreeType InteractionStyle
  RenderingAnnotation)
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)

set(SMSM_WARNING_FLAGS -Wall -Wextra)
if(SMSM_WARNINGS_AS_ERRORS)
  list(APPEND SMSM_WARNING_FLAGS -Werror)
endif()

if(SMSM_BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(Modules)
if(SMSM_BUILD_EXAMPLES)
  add_subdirectory(Examples)
endif()
if(SMSM_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(EXISTS ${PROJECT_SOURCE_DIR}/Testing/Benchmarks/CMakeLists.txt)
    add_subdirectory(Testing/Benchmarks)
  endif()
endif()

# Package configuration for downstream projects: find_package(StableMassSpringModels).
set(SMSM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/StableMassSpringModels)
install(EXPORT StableMassSpringModelsTargets NAMESPACE SMSM:: DESTINATION ${SMSM_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/CMake/StableMassSpringModelsConfig.cmake.in
  ${PROJECT_BINARY_DIR}/StableMassSpringModelsConfig.cmake INSTALL_DESTINATION ${SMSM_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/StableMassSpringModelsConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/StableMassSpringModelsConfig.cmake
  ${PROJECT_BINARY_DIR}/StableMassSpringModelsConfigVersion.cmake DESTINATION ${SMSM_INSTALL_CMAKEDIR})
