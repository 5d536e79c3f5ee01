# Checks the includes of Modules/ against the declared parts (Modules/SMSMParts.cmake):
#  - a file of part P includes a header of part Q only when P is Q or uses Q (directly or through another part);
#  - a private header (Q/src/*.h) is included by Q's own files only;
#  - a module header that no part has ("itkSMSM*", "smsm*", "detail/*") and paths with ".." are refused;
#  - no header name is in two parts (they are installed into one folder);
#  - the module library's files (SMSM_MODULE_PARTS) include no POSIX header and call no process or POSIX
#    function, apart from the files listed in SMSM_MODULE_POSIX_FILES.
# Every violation is printed as one line "file: what is wrong"; the script fails when there is one.
# Usage: cmake -DSMSM_MODULES_DIR=<source>/Modules -P SMSMCheckParts.cmake
cmake_minimum_required(VERSION 3.16)
if(NOT SMSM_MODULES_DIR OR NOT EXISTS "${SMSM_MODULES_DIR}/SMSMParts.cmake")
  message(FATAL_ERROR "SMSMCheckParts: set SMSM_MODULES_DIR to a Modules folder with SMSMParts.cmake")
endif()
include("${SMSM_MODULES_DIR}/SMSMParts.cmake")
set(_parts ${SMSM_MODULE_PARTS} ${SMSM_APPLICATION_PARTS} ${SMSM_FRONT_END_PARTS})

set(_violations 0)
# Prints one violation, given as pieces of one line, and counts it.
function(_smsm_violation)
  string(CONCAT _text ${ARGN})
  message("${_text}")
  math(EXPR _count "${_violations} + 1")
  set(_violations ${_count} PARENT_SCOPE)
endfunction()

# Who has which header: public ones by their name below include/ ("itkX.h", "detail/itkY.h"), private ones by
# their name in src/.
foreach(part ${_parts})
  set(_dir "${SMSM_MODULES_DIR}/${part}")
  file(GLOB _public RELATIVE "${_dir}/include" "${_dir}/include/*.h" "${_dir}/include/*.hxx"
       "${_dir}/include/detail/*.h" "${_dir}/include/detail/*.hxx")
  foreach(header ${_public})
    if(DEFINED _public_${header})
      _smsm_violation("Modules/${part}/include/${header}: the header is also in "
                      "Modules/${_public_${header}}/include (they are installed into one folder)")
    endif()
    set(_public_${header} ${part})
  endforeach()
  file(GLOB _private RELATIVE "${_dir}/src" "${_dir}/src/*.h")
  foreach(header ${_private})
    if(DEFINED _public_${header} OR DEFINED _private_${header})
      _smsm_violation("Modules/${part}/src/${header}: a header of that name is in another part")
    endif()
    set(_private_${header} ${part})
  endforeach()
endforeach()

string(CONCAT _posix_headers "unistd\\.h|sys/[a-z_/]+\\.h|spawn\\.h|dlfcn\\.h|fcntl\\.h|poll\\.h|pthread\\.h|"
       "dirent\\.h|termios\\.h")
string(CONCAT _posix_calls "fork|vfork|execl|execlp|execle|execv|execvp|execve|posix_spawnp?|popen|waitpid|pipe|"
       "dup2?|mkdtemp|getpid|sysconf|dladdr|dlopen|getrlimit|setrlimit|fsync")
set(_files_checked 0)
set(_includes_checked 0)
foreach(part ${_parts})
  set(_dir "${SMSM_MODULES_DIR}/${part}")
  smsm_part_uses(${part} _uses)
  string(REPLACE ";" ", " _uses_text "${_uses}")
  file(GLOB_RECURSE _files RELATIVE "${SMSM_MODULES_DIR}" "${_dir}/include/*" "${_dir}/src/*" "${_dir}/reader/*")
  list(FILTER _files INCLUDE REGEX "\\.(h|hxx|cxx)$")
  foreach(file ${_files})
    math(EXPR _files_checked "${_files_checked} + 1")
    set(_module_file OFF)
    if(part IN_LIST SMSM_MODULE_PARTS AND NOT file IN_LIST SMSM_MODULE_POSIX_FILES)
      set(_module_file ON)
    endif()
    file(STRINGS "${SMSM_MODULES_DIR}/${file}" _lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line ${_lines})
      math(EXPR _includes_checked "${_includes_checked} + 1")
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"].*$" "\\1" _name "${line}")
      if(_name MATCHES "(^|/)\\.\\.(/|$)")
        _smsm_violation("Modules/${file}: includes '${_name}': reach other parts through their include/ folder, "
                        "not a relative path")
      elseif(DEFINED _public_${_name})
        set(_owner ${_public_${_name}})
        if(NOT _owner STREQUAL part AND NOT _owner IN_LIST _uses)
          _smsm_violation("Modules/${file}: includes ${_owner}'s header '${_name}', but ${part} does not use "
                          "${_owner} (Modules/SMSMParts.cmake: ${part} uses '${_uses_text}')")
        endif()
      elseif(DEFINED _private_${_name})
        if(NOT _private_${_name} STREQUAL part)
          _smsm_violation("Modules/${file}: includes '${_name}', a private header of ${_private_${_name}} "
                          "(Modules/${_private_${_name}}/src)")
        endif()
      elseif(_name MATCHES "^(itkSMSM|itkStableMassSpring|smsm|detail/)")
        _smsm_violation("Modules/${file}: includes '${_name}', which is in no part's include/ or its own src/")
      endif()
      if(_module_file AND _name MATCHES "^(${_posix_headers})$")
        _smsm_violation("Modules/${file}: includes the POSIX header <${_name}>: the module library is portable "
                        "C++17 (process control and POSIX calls belong to Modules/Application)")
      endif()
    endforeach()
    if(_module_file)
      file(STRINGS "${SMSM_MODULES_DIR}/${file}" _calls REGEX "(^|[^A-Za-z0-9_.>])(::)?(${_posix_calls})[ \t]*\\(")
      foreach(line ${_calls})
        string(STRIP "${line}" line)
        string(REPLACE ";" "" line "${line}") # one line of the message
        if(NOT line MATCHES "^(//|\\*|/\\*)")
          _smsm_violation("Modules/${file}: calls a POSIX function ('${line}'): the module library is portable C++17")
        endif()
      endforeach()
    endif()
  endforeach()
endforeach()

if(_violations GREATER 0)
  message(FATAL_ERROR "SMSMCheckParts: ${_violations} include(s) run against the parts of Modules/SMSMParts.cmake")
endif()
message("SMSMCheckParts: ${_files_checked} files, ${_includes_checked} includes, no include against the parts")
