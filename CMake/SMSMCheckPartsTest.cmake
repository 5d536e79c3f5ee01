# Runs CMake/SMSMCheckParts.cmake on small Modules/ trees built here, with the real table of parts
# (Modules/SMSMParts.cmake): a clean tree passes, and each kind of include against the parts fails with a message
# that names the file and the rule.
# Usage: cmake -DSMSM_MODULES_DIR=<source>/Modules -DSMSM_WORK_DIR=<folder> -P SMSMCheckPartsTest.cmake
cmake_minimum_required(VERSION 3.16)
set(_check "${CMAKE_CURRENT_LIST_DIR}/SMSMCheckParts.cmake")
set(_failures 0)

# A tree with one header per part, and each part's source including what its table allows.
function(_smsm_write_clean_tree root)
  file(REMOVE_RECURSE "${root}")
  file(COPY "${SMSM_MODULES_DIR}/SMSMParts.cmake" DESTINATION "${root}")
  file(WRITE "${root}/Core/include/itkSMSMCoreThing.h" "#include <vector>\n")
  file(WRITE "${root}/Core/include/detail/itkSMSMCoreDetail.h" "#include \"itkSMSMCoreThing.h\"\n")
  file(WRITE "${root}/Core/src/itkSMSMCorePrivate.h" "#include <cmath>\n")
  file(WRITE "${root}/Core/src/itkSMSMCoreThing.cxx"
       "#include \"itkSMSMCorePrivate.h\"\n#include \"detail/itkSMSMCoreDetail.h\"\n#include <cstdio>\n")
  file(WRITE "${root}/IO/include/itkSMSMIOThing.h" "#include \"itkSMSMCoreThing.h\"\n")
  file(WRITE "${root}/Generation/include/itkSMSMGenerationThing.h" "#include \"detail/itkSMSMCoreDetail.h\"\n")
  file(WRITE "${root}/Registration/include/detail/itkSMSMRegistrationDetail.h" "#include \"itkSMSMCoreThing.h\"\n")
  file(WRITE "${root}/Registration/src/itkSMSMRegistrationThing.cxx"
       "#include \"detail/itkSMSMRegistrationDetail.h\"\n  #  include <csignal>\n// calls fork() in a comment\n")
  file(WRITE "${root}/Application/include/itkSMSMApplicationThing.h" "#include \"itkSMSMIOThing.h\"\n")
  file(WRITE "${root}/Application/src/itkSMSMApplicationThing.cxx"
       "#include \"itkSMSMApplicationThing.h\"\n#include <unistd.h>\n#include <sys/wait.h>\nint f() { return ::fork(); }\n")
  file(WRITE "${root}/Rendering/include/itkSMSMRenderingThing.h" "#include \"itkSMSMCoreThing.h\"\n")
  file(WRITE "${root}/Rendering/src/itkSMSMRenderingThing.cxx" "#include \"itkSMSMRenderingThing.h\"\n")
  file(WRITE "${root}/Phantoms/src/itkSMSMPhantomThing.cxx" "#include \"itkSMSMApplicationThing.h\"\n")
  file(WRITE "${root}/CommandLine/src/smsmThing.h" "#include \"itkSMSMGenerationThing.h\"\n")
  file(WRITE "${root}/CommandLine/src/smsm.cxx" "#include \"smsmThing.h\"\n#include \"itkSMSMApplicationThing.h\"\n"
       "#include \"detail/itkSMSMRegistrationDetail.h\"\n#include <sys/stat.h>\n")
endfunction()

# Builds the clean tree, applies the change (a file and its text), runs the check and compares.
function(_smsm_case name expect_pass file text expected)
  set(_root "${SMSM_WORK_DIR}/${name}/Modules")
  _smsm_write_clean_tree("${_root}")
  if(file)
    file(WRITE "${_root}/${file}" "${text}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -DSMSM_MODULES_DIR=${_root} -P ${_check} RESULT_VARIABLE _rc
                  OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  set(_all "${_out}${_err}")
  set(_ok ON)
  if(expect_pass AND NOT _rc EQUAL 0)
    set(_ok OFF)
  elseif(NOT expect_pass AND _rc EQUAL 0)
    set(_ok OFF)
  endif()
  if(expected)
    string(FIND "${_all}" "${expected}" _at)
    if(_at EQUAL -1)
      set(_ok OFF)
    endif()
  endif()
  if(_ok)
    message("ok   ${name}")
  else()
    message("FAIL ${name}: exit ${_rc}, expected '${expected}' in:\n${_all}")
    math(EXPR _n "${_failures} + 1")
    set(_failures ${_n} PARENT_SCOPE)
  endif()
endfunction()

_smsm_case(clean ON "" "" "no include against the parts")
_smsm_case(generation-includes-registration OFF "Generation/src/itkSMSMGenerationThing.cxx"
  "#include \"detail/itkSMSMRegistrationDetail.h\"\n"
  "Modules/Generation/src/itkSMSMGenerationThing.cxx: includes Registration's header 'detail/itkSMSMRegistrationDetail.h', but Generation does not use Registration")
_smsm_case(registration-includes-generation OFF "Registration/include/itkSMSMRegistrationFilter.h"
  "#include \"itkSMSMGenerationThing.h\"\n" "but Registration does not use Generation")
_smsm_case(core-includes-io OFF "Core/include/itkSMSMCoreOther.h" "#include \"itkSMSMIOThing.h\"\n"
  "Modules/Core/include/itkSMSMCoreOther.h: includes IO's header 'itkSMSMIOThing.h', but Core does not use IO")
_smsm_case(module-includes-application OFF "IO/src/itkSMSMIOThing.cxx" "#include \"itkSMSMApplicationThing.h\"\n"
  "but IO does not use Application")
_smsm_case(application-includes-rendering OFF "Application/src/itkSMSMApplicationOther.cxx"
  "#include <itkSMSMRenderingThing.h>\n" "includes Rendering's header 'itkSMSMRenderingThing.h', but Application does not use Rendering")
_smsm_case(private-header-of-another-part OFF "Generation/src/itkSMSMGenerationThing.cxx"
  "#include \"itkSMSMCorePrivate.h\"\n" "includes 'itkSMSMCorePrivate.h', a private header of Core")
_smsm_case(relative-path OFF "Generation/src/itkSMSMGenerationThing.cxx"
  "#include \"../../Registration/include/detail/itkSMSMRegistrationDetail.h\"\n" "not a relative path")
_smsm_case(header-in-no-part OFF "Registration/src/itkSMSMRegistrationThing.cxx" "#include \"itkSMSMNowhere.h\"\n"
  "includes 'itkSMSMNowhere.h', which is in no part's include/ or its own src/")
_smsm_case(same-header-in-two-parts OFF "IO/include/itkSMSMCoreThing.h" "#include <string>\n"
  "Modules/IO/include/itkSMSMCoreThing.h: the header is also in Modules/Core/include")
_smsm_case(posix-header-in-module OFF "Registration/src/itkSMSMRegistrationOther.cxx" "#include <unistd.h>\n"
  "Modules/Registration/src/itkSMSMRegistrationOther.cxx: includes the POSIX header <unistd.h>")
_smsm_case(sys-header-in-module-header OFF "Core/include/detail/itkSMSMCoreDetail.h" "#  include <sys/stat.h>\n"
  "includes the POSIX header <sys/stat.h>")
_smsm_case(fork-in-module OFF "Core/src/itkSMSMCoreOther.cxx" "int f()\n{\n  return ::fork();\n}\n"
  "Modules/Core/src/itkSMSMCoreOther.cxx: calls a POSIX function ('return ::fork()')")
_smsm_case(exec-in-module OFF "IO/src/itkSMSMIOOther.cxx" "void g(char ** a) { execvp(a[0], a); }\n"
  "calls a POSIX function")
_smsm_case(spawn-in-module OFF "Generation/src/itkSMSMGenerationOther.cxx"
  "void g() { posix_spawn (nullptr, \"x\", nullptr, nullptr, nullptr, nullptr); }\n" "calls a POSIX function")
_smsm_case(member-named-like-posix ON "Generation/src/itkSMSMGenerationOther.cxx"
  "void g(T & t) { t.pipe(); p->dup(); std::string s = \"\"; }\n" "")

if(_failures GREATER 0)
  message(FATAL_ERROR "SMSMCheckPartsTest: ${_failures} case(s) failed")
endif()
message("SMSMCheckPartsTest: every case passed")
