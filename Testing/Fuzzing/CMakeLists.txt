# libFuzzer targets for the module's file parsers (see README.md beside this file and .ci/fuzz.sh).
#
# A separate small project, configured with clang: the module's own parser sources are compiled straight
# into each fuzz executable with -fsanitize=fuzzer,address,undefined, so the fuzzer sees (and the
# sanitizers check) our code; Debian's ITK and VTK are linked as they are (not instrumented).
#   cmake -S Testing/Fuzzing -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
cmake_minimum_required(VERSION 3.16.3)
project(StableMassSpringModelsFuzzing LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g")

get_filename_component(SMSM_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKTransform ITKIOTransformBase ITKIOTransformInsightLegacy
  ITKIOTransformHDF5 ITKIOTransformMatlab ITKIOImageBase)
include(${ITK_USE_FILE})

# Debian's ITK 5.2 was configured with GCC only: its generated itk_compiler_detection.h stops clang with
# "Unsupported compiler". Build against a shadow include folder instead: symbolic links to every entry of
# ITK's include folder, except itk_compiler_detection.h, which is a copy that also accepts clang (every C++17
# feature the header asks about is there in clang 14). Quoted includes search the including file's folder
# first, so every ITK header found through the shadow folder keeps finding the patched copy.
set(_itk_include_dir "")
foreach(dir ${ITK_INCLUDE_DIRS})
  if(EXISTS ${dir}/itk_compiler_detection.h)
    set(_itk_include_dir ${dir})
  endif()
endforeach()
if(NOT _itk_include_dir)
  message(FATAL_ERROR "itk_compiler_detection.h not found in ITK_INCLUDE_DIRS (${ITK_INCLUDE_DIRS})")
endif()
set(SMSM_ITK_SHADOW_DIR ${CMAKE_CURRENT_BINARY_DIR}/itk-include-for-clang)
file(READ ${_itk_include_dir}/itk_compiler_detection.h _detection)
if(NOT _detection MATCHES "ITK_COMPILER_INFO_Clang_CXX")
  file(REMOVE_RECURSE ${SMSM_ITK_SHADOW_DIR})
  file(MAKE_DIRECTORY ${SMSM_ITK_SHADOW_DIR}/compilers-clang)
  file(GLOB _entries RELATIVE ${_itk_include_dir} ${_itk_include_dir}/*)
  foreach(entry ${_entries})
    if(NOT entry STREQUAL "itk_compiler_detection.h")
      file(CREATE_LINK ${_itk_include_dir}/${entry} ${SMSM_ITK_SHADOW_DIR}/${entry} SYMBOLIC)
    endif()
  endforeach()
  string(REPLACE "#  if ITK_COMPILER_IS_GNU\n\n#    include \"compilers/ITK_COMPILER_INFO_GNU_CXX.h\""
    "#  if ITK_COMPILER_IS_GNU\n\n#    include \"compilers/ITK_COMPILER_INFO_GNU_CXX.h\"\n\n#  elif ITK_COMPILER_IS_Clang\n\n#    include \"compilers-clang/ITK_COMPILER_INFO_Clang_CXX.h\""
    _patched "${_detection}")
  if(_patched STREQUAL _detection)
    message(FATAL_ERROR "Could not patch ${_itk_include_dir}/itk_compiler_detection.h for clang")
  endif()
  file(WRITE ${SMSM_ITK_SHADOW_DIR}/itk_compiler_detection.h "${_patched}")
  # The clang feature table: the GCC one with every version test true (C++ standard tests kept).
  file(READ ${_itk_include_dir}/compilers/ITK_COMPILER_INFO_GNU_CXX.h _gnu)
  string(REGEX REPLACE "\\(__GNUC__ \\* 100 \\+ __GNUC_MINOR__\\) >= [0-9]+" "1" _clang "${_gnu}")
  string(REPLACE "(__GNUC__)" "(__clang_major__)" _clang "${_clang}")
  string(REPLACE "(__GNUG__)" "(__clang_major__)" _clang "${_clang}")
  string(REPLACE "(__GNUC_MINOR__)" "(__clang_minor__)" _clang "${_clang}")
  string(REPLACE "(__GNUC_PATCHLEVEL__)" "(__clang_patchlevel__)" _clang "${_clang}")
  file(WRITE ${SMSM_ITK_SHADOW_DIR}/compilers-clang/ITK_COMPILER_INFO_Clang_CXX.h "${_clang}")
  include_directories(BEFORE SYSTEM ${SMSM_ITK_SHADOW_DIR})
endif()
include_directories(SYSTEM ${ITK_INCLUDE_DIRS})
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel IOXML IOGeometry IOPLY)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)

set(SMSM_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)

# The module's parser code, instrumented for coverage (fuzzer-no-link) and checked by the sanitizers: the Core
# sources, the model file reader, the landmark file parser and the image input checks.
file(GLOB SMSM_FUZZ_CORE_SOURCES CONFIGURE_DEPENDS ${SMSM_SOURCE_DIR}/Modules/Core/src/*.cxx)
set(SMSM_FUZZ_SOURCES ${SMSM_FUZZ_CORE_SOURCES} ${SMSM_SOURCE_DIR}/Modules/IO/src/itkStableMassSpringModelFileIO.cxx
  ${SMSM_SOURCE_DIR}/Modules/IO/src/itkSMSMLandmarkFile.cxx ${SMSM_SOURCE_DIR}/Modules/Application/src/itkSMSMImageInputCheck.cxx
  ${SMSM_SOURCE_DIR}/Modules/IO/src/itkSMSMFileWrite.cxx)

add_library(smsm_fuzz_code STATIC ${SMSM_FUZZ_SOURCES})
foreach(part Core IO Application)
  target_include_directories(smsm_fuzz_code PUBLIC ${SMSM_SOURCE_DIR}/Modules/${part}/include)
endforeach()
target_compile_options(smsm_fuzz_code PUBLIC ${SMSM_FUZZ_SANITIZERS} PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(smsm_fuzz_code PUBLIC ${ITK_LIBRARIES} ${VTK_LIBRARIES} Eigen3::Eigen ZLIB::ZLIB)
target_link_options(smsm_fuzz_code PUBLIC ${SMSM_FUZZ_SANITIZERS})

set(_targets smsmModelFileFuzzer smsmTransformFileFuzzer smsmLandmarkFileFuzzer smsmImageHeaderFuzzer)
foreach(target ${_targets})
  add_executable(${target} ${target}.cxx)
  target_link_libraries(${target} PRIVATE smsm_fuzz_code)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# Writes the seed corpus for the model-file fuzzer: real model files written by the library.
add_executable(smsmFuzzSeeds smsmFuzzSeeds.cxx)
target_link_libraries(smsmFuzzSeeds PRIVATE smsm_fuzz_code)
# Writes the seed corpus for the image input fuzzer (NIfTI headers and files, gzip, NRRD, MetaImage).
add_executable(smsmImageFuzzSeeds smsmImageFuzzSeeds.cxx)
target_link_libraries(smsmImageFuzzSeeds PRIVATE smsm_fuzz_code)
vtk_module_autoinit(TARGETS smsmFuzzSeeds smsmImageFuzzSeeds ${_targets} MODULES ${VTK_LIBRARIES})
