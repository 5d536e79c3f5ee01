# Module declaration, read by ITK when this repository is built as a remote module inside an ITK
# source tree, and by CMake/SMSMStandalone.cmake when it is built against an installed ITK.
get_filename_component(_smsm_dir "${CMAKE_CURRENT_LIST_FILE}" PATH)
file(READ "${_smsm_dir}/README.md" _smsm_readme)
string(REGEX MATCH "<!-- description -->\n[^\n]*" _smsm_description "${_smsm_readme}")
string(REPLACE "<!-- description -->" "" _smsm_description "${_smsm_description}")
string(STRIP "${_smsm_description}" _smsm_description)

itk_module(StableMassSpringModels
  ENABLE_SHARED
  DEPENDS
    ITKCommon
    ITKIOImageBase
    ITKIONIFTI
    ITKIONRRD
    ITKIOMeta
    ITKIOGDCM
    ITKIOTransformBase
    ITKIOTransformInsightLegacy
    ITKIOTransformHDF5
    ITKIOTransformMatlab
    ITKImageGrid
    ITKImageIntensity
    ITKImageGradient
    ITKImageStatistics
    ITKImageFunction
    ITKSmoothing
    ITKThresholding
    ITKTransform
    ITKDistanceMap
    ITKImageFilterBase
    ITKConnectedComponents
    ITKStatistics
    ITKImageLabel
    ITKIOPNG
    ITKRegistrationMethodsv4
    ITKMetricsv4
    ITKOptimizersv4
    ITKSpatialObjects
  PRIVATE_DEPENDS
    # GDCM itself: the DICOM series checks read the pixel data element and transfer syntax of each file.
    ITKGDCM
  TEST_DEPENDS
    ITKTestKernel
    ITKDeformableMesh
    ITKLevelSets
    ITKMesh
  EXCLUDE_FROM_DEFAULT
  DESCRIPTION "${_smsm_description}"
)
