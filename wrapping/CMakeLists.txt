# Python wrapping of StableMassSpringModels, for a build inside an ITK source tree with ITK_WRAP_PYTHON=ON
# (see README.md beside this file). ITK looks for <module>/wrapping/CMakeLists.txt (lower case): the file
# of that name at the top of this repository has exactly this content, so on a case-insensitive file system,
# where the two folders are one, checking out either leaves a working file.
itk_wrap_module(StableMassSpringModels)

# The .wrap files are in Wrapping/ whichever of the two folders ITK entered.
set(WRAPPER_LIBRARY_SOURCE_DIR "${CMAKE_CURRENT_LIST_DIR}/../Wrapping")

# Data object and file IO first, then the generation filters in pipeline order, then registration.
set(WRAPPER_SUBMODULE_ORDER
  itkStableMassSpringModel
  itkStableMassSpringModelFileReader
  itkStableMassSpringModelFileWriter
  itkRegionMarkingFilter
  itkSensorCentroidThinningFilter
  itkDelaunaySpringFilter
  itkSurfaceSensorMeshFilter
  itkModelAssemblyFilter
  itkStableMassSpringModelGenerator
  itkSMSMRegistrationFilter
)
itk_auto_load_and_end_wrap_submodules()
