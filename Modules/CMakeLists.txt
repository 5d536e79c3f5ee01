# The module's parts. Each part is a folder with include/ (headers, .hxx template bodies), src/
# (compiled sources; CGAL and VTK live only here) and test/ (GoogleTest files, one executable each).
# SMSMParts.cmake names them and what each one uses; the ITK module library is made of SMSM_MODULE_PARTS, the
# application library (SMSMApplication) of SMSM_APPLICATION_PARTS.
include(${CMAKE_CURRENT_SOURCE_DIR}/SMSMParts.cmake)
set(SMSM_PARTS ${SMSM_MODULE_PARTS} ${SMSM_APPLICATION_PARTS})

# include/ is the installed API; include/detail/ holds what the installed templates need but users do not call
# (installed with them, not API); src/ holds private headers of the compiled code (not installed; tests see them).
set(SMSM_SOURCES)
set(SMSM_INCLUDE_DIRS)
set(SMSM_PRIVATE_INCLUDE_DIRS)
foreach(part ${SMSM_PARTS})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/src/*.cxx)
  list(APPEND SMSM_SOURCES ${_src})
  list(APPEND SMSM_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/include)
  list(APPEND SMSM_PRIVATE_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/src)
endforeach()

if(ITK_SOURCE_DIR)
  # Inside an ITK build tree: let ITK's macros create, export and install the library. There the parts stay one
  # library (ITK's module macros make one per module); the standalone build below checks their boundaries.
  include_directories(${SMSM_INCLUDE_DIRS} ${SMSM_PRIVATE_INCLUDE_DIRS})
  itk_module_add_library(StableMassSpringModels ${SMSM_SOURCES})
  target_link_libraries(StableMassSpringModels PRIVATE ${VTK_LIBRARIES} CGAL::CGAL Eigen3::Eigen ${CMAKE_DL_LIBS})
  # The image reading program (itk::SMSMReadImageIsolated), beside the library.
  add_executable(smsm-image-reader ${CMAKE_CURRENT_SOURCE_DIR}/Application/reader/smsmImageReader.cxx
                 ${CMAKE_CURRENT_SOURCE_DIR}/Application/src/itkSMSMImageInputCheck.cxx
                 ${CMAKE_CURRENT_SOURCE_DIR}/Application/src/itkSMSMDicomSeriesCheck.cxx
                 ${CMAKE_CURRENT_SOURCE_DIR}/Application/src/itkSMSMIsolatedImageRead.cxx
                 ${CMAKE_CURRENT_SOURCE_DIR}/Core/src/itkSMSMMessage.cxx)
  target_link_libraries(smsm-image-reader PRIVATE ${ITK_LIBRARIES} ${CMAKE_DL_LIBS})
  set_target_properties(smsm-image-reader PROPERTIES RUNTIME_OUTPUT_DIRECTORY $<TARGET_FILE_DIR:StableMassSpringModels>)
  return()
endif()

# Installed programs find the module's library relative to themselves (RUNPATH $ORIGIN/..), so an install works
# from any prefix and after the prefix is moved; libraries outside the system folders (an ITK in /opt) are added
# by their absolute paths. The Python extension sets its own (Python/CMakeLists.txt), the reader below.
file(RELATIVE_PATH _smsm_bin_to_lib ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/${_smsm_bin_to_lib}")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

# One object library per part (SMSMCorePart, SMSMIOPart, ...): it compiles with its own include/ and src/ and the
# include/ of the parts it uses (SMSMParts.cmake), so an include in another direction fails to build. Third-party
# libraries are given to the parts that use them.
function(smsm_add_part part)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/src/*.cxx)
  add_library(SMSM${part}Part OBJECT ${_src})
  target_include_directories(SMSM${part}Part PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${part}/include>
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${part}/src)
  set(_uses)
  foreach(dependency ${SMSM_PART_DEPENDS_${part}})
    list(APPEND _uses SMSM${dependency}Part)
  endforeach()
  target_link_libraries(SMSM${part}Part PUBLIC ${_uses} ${ITK_LIBRARIES} PRIVATE ${ARGN})
  set_target_properties(SMSM${part}Part PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(SMSM${part}Part PRIVATE ${SMSM_WARNING_FLAGS})
  if(ARGN MATCHES "VTK::")
    vtk_module_autoinit(TARGETS SMSM${part}Part MODULES ${VTK_LIBRARIES})
  endif()
endfunction()
smsm_add_part(Core)
smsm_add_part(IO ${VTK_LIBRARIES})
smsm_add_part(Generation ${VTK_LIBRARIES} CGAL::CGAL Eigen3::Eigen)
smsm_add_part(Registration Eigen3::Eigen)
smsm_add_part(Application)
smsm_add_part(Rendering ${VTK_LIBRARIES})
smsm_add_part(Phantoms)

# A shared library made of the object libraries of `parts`, with their include/ folders as its interface.
function(smsm_add_library name)
  cmake_parse_arguments(_lib "" "EXPORT_NAME" "PARTS" ${ARGN})
  add_library(${name} SHARED)
  add_library(SMSM::${_lib_EXPORT_NAME} ALIAS ${name})
  set_target_properties(${name} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                        EXPORT_NAME ${_lib_EXPORT_NAME})
  foreach(part ${_lib_PARTS})
    target_sources(${name} PRIVATE $<TARGET_OBJECTS:SMSM${part}Part>)
    target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${part}/include>)
  endforeach()
  target_include_directories(${name} PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/StableMassSpringModels>)
  install(TARGETS ${name} EXPORT StableMassSpringModelsTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  foreach(part ${_lib_PARTS})
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${part}/include/
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/StableMassSpringModels FILES_MATCHING PATTERN "*.h" PATTERN "*.hxx")
  endforeach()
endfunction()

# The ITK module library (SMSM::StableMassSpringModels): portable C++17, no process control.
smsm_add_library(StableMassSpringModels EXPORT_NAME StableMassSpringModels PARTS ${SMSM_MODULE_PARTS})
target_link_libraries(StableMassSpringModels PUBLIC ${ITK_LIBRARIES}
  PRIVATE ${VTK_LIBRARIES} CGAL::CGAL Eigen3::Eigen)
# The application library (SMSM::Application): checked image input through the isolated reader (POSIX),
# rendering, phantoms. The command line and the Python package link it.
smsm_add_library(SMSMApplication EXPORT_NAME Application PARTS ${SMSM_APPLICATION_PARTS})
target_link_libraries(SMSMApplication PUBLIC StableMassSpringModels PRIVATE ${VTK_LIBRARIES} ${CMAKE_DL_LIBS})
# The image reading program (itk::SMSMReadImageIsolated runs it for every image read): beside the libraries in the
# build tree, in libexec when installed; the application library finds it there relative to its own folder.
file(RELATIVE_PATH _smsm_lib_to_libexec ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBEXECDIR})
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/Application/src/itkSMSMIsolatedImageRead.cxx PROPERTIES
  COMPILE_DEFINITIONS SMSM_IMAGE_READER_FROM_LIBRARY="${_smsm_lib_to_libexec}")
# It holds the image input code itself and links ITK alone: a reader starts for every image, and loading VTK and
# CGAL would cost more than the read of a small image.
add_executable(smsm-image-reader Application/reader/smsmImageReader.cxx Application/src/itkSMSMImageInputCheck.cxx
               Application/src/itkSMSMDicomSeriesCheck.cxx Application/src/itkSMSMIsolatedImageRead.cxx
               Core/src/itkSMSMMessage.cxx)
target_include_directories(smsm-image-reader PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/Application/include
                           ${CMAKE_CURRENT_SOURCE_DIR}/IO/include ${CMAKE_CURRENT_SOURCE_DIR}/Core/include)
target_link_libraries(smsm-image-reader PRIVATE ${ITK_LIBRARIES} ${CMAKE_DL_LIBS})
target_compile_options(smsm-image-reader PRIVATE ${SMSM_WARNING_FLAGS})
file(RELATIVE_PATH _smsm_libexec_to_lib ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBEXECDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(smsm-image-reader PROPERTIES INSTALL_RPATH "$ORIGIN/${_smsm_libexec_to_lib}")
install(TARGETS smsm-image-reader RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR})

# The command-line program.
file(GLOB SMSM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/CommandLine/src/*.cxx)
add_executable(smsm ${SMSM_CLI_SOURCES})
target_link_libraries(smsm PRIVATE SMSMApplication CLI11::CLI11 ${VTK_LIBRARIES})
target_compile_options(smsm PRIVATE ${SMSM_WARNING_FLAGS})
target_compile_definitions(smsm PRIVATE SMSM_VERSION="${PROJECT_VERSION}")
add_dependencies(smsm smsm-image-reader)
vtk_module_autoinit(TARGETS smsm MODULES ${VTK_LIBRARIES})

# The interactive viewer of `smsm report` embeds NiiVue's browser bundle (BSD-2-Clause), an optional dependency:
# with SMSM_NIIVUE on, configure fetches the pinned npm package once into the build tree (npm pack, no install
# scripts run); without npm, or offline, reports have static pictures only. SMSM_NIIVUE_BUNDLE names a local
# niivue.umd.js instead.
set(SMSM_NIIVUE_VERSION "0.69.0")
set(SMSM_NIIVUE_BUNDLE "" CACHE FILEPATH "NiiVue's dist/niivue.umd.js for smsm report (empty: fetch it with npm)")
if(SMSM_NIIVUE AND NOT SMSM_NIIVUE_BUNDLE)
  set(_niivue_dir ${CMAKE_BINARY_DIR}/niivue-${SMSM_NIIVUE_VERSION})
  if(NOT EXISTS ${_niivue_dir}/package/dist/niivue.umd.js)
    find_program(SMSM_NPM npm)
    if(SMSM_NPM)
      file(MAKE_DIRECTORY ${_niivue_dir})
      execute_process(COMMAND ${SMSM_NPM} pack --silent @niivue/niivue@${SMSM_NIIVUE_VERSION}
                      WORKING_DIRECTORY ${_niivue_dir} RESULT_VARIABLE _npm_result OUTPUT_VARIABLE _npm_tarball
                      ERROR_QUIET TIMEOUT 180 OUTPUT_STRIP_TRAILING_WHITESPACE)
      if(_npm_result EQUAL 0 AND EXISTS ${_niivue_dir}/${_npm_tarball})
        file(ARCHIVE_EXTRACT INPUT ${_niivue_dir}/${_npm_tarball} DESTINATION ${_niivue_dir}
             PATTERNS package/dist/niivue.umd.js)
      endif()
    endif()
  endif()
  if(EXISTS ${_niivue_dir}/package/dist/niivue.umd.js)
    set(SMSM_NIIVUE_BUNDLE ${_niivue_dir}/package/dist/niivue.umd.js CACHE FILEPATH "" FORCE)
  else()
    message(STATUS "NiiVue ${SMSM_NIIVUE_VERSION} could not be fetched with npm: smsm report writes static "
                   "pictures only (set SMSM_NIIVUE_BUNDLE to a niivue.umd.js)")
  endif()
endif()
if(SMSM_NIIVUE_BUNDLE)
  target_compile_definitions(smsm PRIVATE SMSM_NIIVUE_BUILD_BUNDLE="${SMSM_NIIVUE_BUNDLE}")
  install(FILES ${SMSM_NIIVUE_BUNDLE} DESTINATION ${CMAKE_INSTALL_DATADIR}/StableMassSpringModels)
endif()
install(TARGETS smsm EXPORT StableMassSpringModelsTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(SMSM_BUILD_TESTING)
  # Every test/*GTest.cxx is one test executable; its tests are registered one by one with CTest.
  foreach(part ${SMSM_PARTS} CommandLine)
    file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/test/*GTest.cxx)
    foreach(test_source ${_tests})
      get_filename_component(test_name ${test_source} NAME_WE)
      add_executable(${test_name} ${test_source})
      target_include_directories(${test_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/Core/test ${SMSM_PRIVATE_INCLUDE_DIRS})
      target_link_libraries(${test_name} PRIVATE SMSMApplication GTest::gtest GTest::gtest_main)
      if(test_name STREQUAL "itkSMSMSurfaceFileGTest")
        # Reads the exported surfaces back with VTK's own readers.
        target_link_libraries(${test_name} PRIVATE ${VTK_LIBRARIES})
      endif()
      target_compile_options(${test_name} PRIVATE ${SMSM_WARNING_FLAGS})
      target_compile_definitions(${test_name} PRIVATE SMSM_EXECUTABLE="$<TARGET_FILE:smsm>"
                                 SMSM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/${part}/test/Input")
      add_dependencies(${test_name} smsm smsm-image-reader)
      gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900
                           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    endforeach()
  endforeach()
endif()

if(SMSM_BUILD_TESTING)
  # The parts' boundaries: every #include of Modules/*/include, src and reader against SMSMParts.cmake (and no POSIX
  # call in the module library), and the check itself on small trees with each kind of wrong include.
  add_test(NAME smsmPartsCheck COMMAND ${CMAKE_COMMAND} -DSMSM_MODULES_DIR=${CMAKE_CURRENT_SOURCE_DIR}
           -P ${PROJECT_SOURCE_DIR}/CMake/SMSMCheckParts.cmake)
  add_test(NAME smsmPartsCheckVariants COMMAND ${CMAKE_COMMAND} -DSMSM_MODULES_DIR=${CMAKE_CURRENT_SOURCE_DIR}
           -DSMSM_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/parts-check-test
           -P ${PROJECT_SOURCE_DIR}/CMake/SMSMCheckPartsTest.cmake)
  set_tests_properties(smsmPartsCheck smsmPartsCheckVariants PROPERTIES TIMEOUT 120 LABELS parts)
  # The built module library imports no process function of the C library (ELF shared libraries: nm -D).
  if(CMAKE_NM AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
    add_test(NAME smsmModuleLibraryProcessFree COMMAND ${CMAKE_COMMAND} -DSMSM_NM=${CMAKE_NM}
             -DSMSM_MODULE_LIBRARY=$<TARGET_FILE:StableMassSpringModels>
             -DSMSM_APPLICATION_LIBRARY=$<TARGET_FILE:SMSMApplication>
             -P ${PROJECT_SOURCE_DIR}/CMake/SMSMCheckLibrarySymbols.cmake)
    set_tests_properties(smsmModuleLibraryProcessFree PROPERTIES TIMEOUT 60 LABELS parts)
  endif()
  # The build refuses an include in another direction: a probe source that includes one header is compiled with the
  # include folders a part gives to what uses it (its own include/ and those of the parts it uses). Including a
  # header of a part it does not use must fail for the missing file; one of a part it uses must compile.
  set(_smsm_probes Generation:Registration:itkSMSMRegistrationFilter.h
      Registration:Generation:itkRegionMarkingFilter.h Core:IO:itkStableMassSpringModelFileReader.h
      IO:Application:itkSMSMImageIO.h Registration:Application:itkSMSMIsolatedImageRead.h
      Application:Rendering:itkSMSMRendering.h
      Generation:Core:itkSMSMModelFidelity.h Phantoms:IO:itkSMSMFileWrite.h)
  foreach(probe ${_smsm_probes})
    string(REPLACE ":" ";" probe ${probe})
    list(GET probe 0 part)
    list(GET probe 1 other)
    list(GET probe 2 header)
    set(_target smsmProbe${part}Uses${other})
    set(_source ${CMAKE_CURRENT_BINARY_DIR}/part-probes/${_target}.cxx)
    file(WRITE ${_source} "#include \"${header}\"\n")
    add_library(${_target} OBJECT EXCLUDE_FROM_ALL ${_source})
    target_link_libraries(${_target} PRIVATE SMSM${part}Part)
    add_test(NAME smsmPartBoundary.${part}.${other}
             COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${_target})
    set_tests_properties(smsmPartBoundary.${part}.${other} PROPERTIES TIMEOUT 300 LABELS parts
                         RESOURCE_LOCK smsm_build_tree)
    smsm_part_uses(${part} _uses)
    if(NOT other IN_LIST _uses)
      set_tests_properties(smsmPartBoundary.${part}.${other} PROPERTIES
                           PASS_REGULAR_EXPRESSION "${header}: No such file or directory")
    endif()
  endforeach()
endif()

if(SMSM_BUILD_TESTING)
  find_program(SMSM_PYTHON3 python3 HINTS /usr/bin)
  if(SMSM_PYTHON3)
    # Long functions (issue 25): the production functions over 80 lines are listed; one over 150 lines fails unless
    # Utilities/long-functions-allowed.txt holds it (then it may not grow). The second test checks the script.
    add_test(NAME smsmLongFunctions
             COMMAND ${SMSM_PYTHON3} ${PROJECT_SOURCE_DIR}/Utilities/long-functions.py --limit 150 --allowed
                     ${PROJECT_SOURCE_DIR}/Utilities/long-functions-allowed.txt)
    add_test(NAME smsmLongFunctionsCheck COMMAND ${SMSM_PYTHON3} ${PROJECT_SOURCE_DIR}/Utilities/long-functions-test.py)
    set_tests_properties(smsmLongFunctions smsmLongFunctionsCheck PROPERTIES TIMEOUT 120 LABELS parts)
    # The real-MRI check (issue 16): two structures of the INIA19 mirror protocol (Utilities/real-mri.py --test,
    # thresholds at the top of that script). Skipped (exit 77) without mricron-data, numpy or nibabel.
    add_test(NAME smsmRealMRI
             COMMAND ${SMSM_PYTHON3} ${PROJECT_SOURCE_DIR}/Utilities/real-mri.py --test --smsm $<TARGET_FILE:smsm>
                     --work ${CMAKE_CURRENT_BINARY_DIR}/real-mri-test)
    set_tests_properties(smsmRealMRI PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS real)
    # The report in a real browser (issue 27): headless chromium loads `smsm report`'s page offline, checks that it
    # has no JavaScript errors, that the viewer draws the outlines and that nothing is loaded from elsewhere.
    # Skipped (exit 77) without chromium.
    if(SMSM_NIIVUE_BUNDLE)
      set(_report_mode "")
    else()
      set(_report_mode "--static-only")
    endif()
    add_test(NAME smsmReportInBrowser
             COMMAND ${SMSM_PYTHON3} ${PROJECT_SOURCE_DIR}/Utilities/test-report.py --smsm $<TARGET_FILE:smsm>
                     --work ${CMAKE_CURRENT_BINARY_DIR}/report-test ${_report_mode})
    set_tests_properties(smsmReportInBrowser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS report)
    # The broad benchmark's check (issue 24): three labels, one of them small (109, 102 mm^3), with the defaults
    # (automatic placement); each result is good or flagged for review.
    add_test(NAME smsmRealMRIBroad
             COMMAND ${SMSM_PYTHON3} ${PROJECT_SOURCE_DIR}/Utilities/real-mri-broad.py --test --smsm
                     $<TARGET_FILE:smsm> --work ${CMAKE_CURRENT_BINARY_DIR}/real-mri-broad-test)
    set_tests_properties(smsmRealMRIBroad PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS real)
  endif()
endif()

# The Python package (smsm), when Python 3 and pybind11 are found.
if(SMSM_BUILD_PYTHON)
  add_subdirectory(Python)
endif()

if(SMSM_BUILD_TESTING)
  # The install runs from any prefix: installed into a temporary prefix that is then moved, the program, its image
  # reader and the Python package (when built) work from there alone (a few seconds).
  set(_smsm_install_test_python "")
  if(TARGET smsm_python_core)
    set(_smsm_install_test_python ${SMSM_PYTHON3})
  endif()
  add_test(NAME smsmInstall
           COMMAND bash ${PROJECT_SOURCE_DIR}/Testing/Install/smsm-install-test.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/install-test ${_smsm_install_test_python})
  set_tests_properties(smsmInstall PROPERTIES TIMEOUT 300)
endif()
