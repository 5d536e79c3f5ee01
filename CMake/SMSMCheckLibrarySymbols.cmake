# Checks the built libraries for process control: the ITK module library imports none of the C library's process
# functions (fork, exec, posix_spawn, waitpid, dladdr, ...), and the application library, which starts the image
# reader, imports posix_spawn and waitpid (so that the check sees such imports at all).
# Usage: cmake -DSMSM_NM=<nm> -DSMSM_MODULE_LIBRARY=<file> -DSMSM_APPLICATION_LIBRARY=<file>
#              -P SMSMCheckLibrarySymbols.cmake
cmake_minimum_required(VERSION 3.16)
set(_process_functions fork vfork execl execlp execle execv execve execvp execvpe posix_spawn posix_spawnp waitpid
    waitid wait dladdr dlopen dlsym popen system kill sigaction pipe pipe2 daemon)

# The C library functions that `library` imports.
function(_smsm_imports library result)
  execute_process(COMMAND ${SMSM_NM} -D --undefined-only ${library} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out
                  ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "SMSMCheckLibrarySymbols: ${SMSM_NM} cannot read ${library}: ${_err}")
  endif()
  string(REGEX MATCHALL "U [A-Za-z0-9_]+" _symbols "${_out}")
  list(TRANSFORM _symbols REPLACE "^U " "")
  set(${result} ${_symbols} PARENT_SCOPE)
endfunction()

_smsm_imports(${SMSM_MODULE_LIBRARY} _module)
set(_found "")
foreach(function ${_process_functions})
  if(function IN_LIST _module)
    list(APPEND _found ${function})
  endif()
endforeach()
_smsm_imports(${SMSM_APPLICATION_LIBRARY} _application)
set(_missing "")
foreach(function posix_spawn waitpid)
  if(NOT function IN_LIST _application)
    list(APPEND _missing ${function})
  endif()
endforeach()
if(_missing)
  message(FATAL_ERROR "SMSMCheckLibrarySymbols: the application library ${SMSM_APPLICATION_LIBRARY} imports no "
                      "'${_missing}': the check does not see the imports")
endif()
if(_found)
  message(FATAL_ERROR "SMSMCheckLibrarySymbols: the module library ${SMSM_MODULE_LIBRARY} imports the process "
                      "functions '${_found}': process control belongs to the application library (Modules/Application)")
endif()
list(LENGTH _module _count)
message("SMSMCheckLibrarySymbols: the module library imports ${_count} symbols, no process function")
