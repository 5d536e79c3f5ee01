# The Python package `smsm`: a compiled pybind11 extension (smsm._core, src/) and a pure-Python layer (smsm/)
# that converts nibabel images and NumPy arrays. Built into ${PROJECT_BINARY_DIR}/python, so that
# `PYTHONPATH=build/python python3 -c "import smsm"` works from the build tree, and installed into the prefix's
# Python site-packages (SMSM_PYTHON_INSTALL_DIR). Built only when Python 3 (with its headers) and pybind11 are
# found; the package needs NumPy and nibabel at run time, the tests pytest.

# Debian's Python: the first python3 on PATH may be another installation (pyenv) without NumPy or nibabel.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  # pybind11 uses the Python3 found here (its own lookup could find another interpreter).
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "smsm Python package: not built (needs python3-dev and pybind11-dev; found Python3 "
                 "'${Python3_FOUND}', pybind11 '${pybind11_FOUND}')")
  return()
endif()
message(STATUS "smsm Python package: Python ${Python3_VERSION} (${Python3_EXECUTABLE}), pybind11 ${pybind11_VERSION}")

set(SMSM_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python)
# Debian's Python reads <prefix>/lib/pythonX.Y/dist-packages for the prefixes /usr and /usr/local; other Pythons
# <prefix>/lib/pythonX.Y/site-packages.
if(Python3_SITEARCH MATCHES "/dist-packages$")
  set(_smsm_python_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
else()
  set(_smsm_python_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(SMSM_PYTHON_INSTALL_DIR ${_smsm_python_dir} CACHE STRING
    "Where `cmake --install` puts the smsm Python package, relative to the install prefix")

# NO_EXTRAS: no link-time optimisation (minutes of linking for nothing a user waits for).
pybind11_add_module(smsm_python_core MODULE NO_EXTRAS src/smsmPythonModule.cxx)
set_target_properties(smsm_python_core PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${SMSM_PYTHON_BUILD_DIR}/smsm)
target_link_libraries(smsm_python_core PRIVATE SMSMApplication)
add_dependencies(smsm_python_core smsm-image-reader) # reads every image
target_compile_options(smsm_python_core PRIVATE ${SMSM_WARNING_FLAGS})
target_compile_definitions(smsm_python_core PRIVATE SMSM_VERSION="${PROJECT_VERSION}")
# Installed, the extension finds the module's library relative to itself.
file(RELATIVE_PATH _smsm_python_to_lib ${CMAKE_INSTALL_PREFIX}/${SMSM_PYTHON_INSTALL_DIR}/smsm
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(smsm_python_core PROPERTIES INSTALL_RPATH "$ORIGIN/${_smsm_python_to_lib}")

# The pure-Python files, copied next to the extension (a change re-runs the copy).
set(SMSM_PYTHON_FILES smsm/__init__.py smsm/_structures.py smsm/__init__.pyi smsm/_core.pyi smsm/py.typed)
foreach(file ${SMSM_PYTHON_FILES})
  configure_file(${file} ${SMSM_PYTHON_BUILD_DIR}/${file} COPYONLY)
endforeach()

install(TARGETS smsm_python_core LIBRARY DESTINATION ${SMSM_PYTHON_INSTALL_DIR}/smsm)
install(FILES ${SMSM_PYTHON_FILES} DESTINATION ${SMSM_PYTHON_INSTALL_DIR}/smsm)

if(SMSM_BUILD_TESTING)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy, nibabel"
                  RESULT_VARIABLE _smsm_python_test_modules OUTPUT_QUIET ERROR_QUIET)
  if(NOT _smsm_python_test_modules EQUAL 0)
    message(STATUS "smsm Python tests: not registered (needs python3-pytest, python3-numpy, python3-nibabel)")
    return()
  endif()
  # One CTest test per pytest file, so that `ctest -j` runs them side by side.
  file(GLOB _smsm_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/test_*.py)
  foreach(test_file ${_smsm_python_tests})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME smsmPython.${test_name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(smsmPython.${test_name} PROPERTIES TIMEOUT 300 LABELS python
      ENVIRONMENT "PYTHONPATH=${SMSM_PYTHON_BUILD_DIR};SMSM_EXECUTABLE=$<TARGET_FILE:smsm>;SMSM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
