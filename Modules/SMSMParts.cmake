# The parts of Modules/ and the parts each one uses: one table for the build and for the include check.
# Modules/CMakeLists.txt builds one target per part that sees its own include/ and src/ and the include/ of the
# parts listed here (directly or through a listed part), so an include in another direction fails to build.
# CMake/SMSMCheckParts.cmake (the smsmPartsCheck test) reads every #include of Modules/*/include, src and reader
# against this table, refuses another part's private (src/) header, and refuses POSIX calls in the module library.

# The ITK module library, libStableMassSpringModels: portable C++17, no process control.
set(SMSM_MODULE_PARTS Core IO Generation Registration)
# The application library, libSMSMApplication: checked image input with the isolated reader, rendering, phantoms.
set(SMSM_APPLICATION_PARTS Application Rendering Phantoms)
# The front ends, over both libraries.
set(SMSM_FRONT_END_PARTS CommandLine Python)

set(SMSM_PART_DEPENDS_Core "")
set(SMSM_PART_DEPENDS_IO Core)
set(SMSM_PART_DEPENDS_Generation Core)
set(SMSM_PART_DEPENDS_Registration Core)
set(SMSM_PART_DEPENDS_Application IO)
set(SMSM_PART_DEPENDS_Rendering IO)
set(SMSM_PART_DEPENDS_Phantoms Application)
set(SMSM_PART_DEPENDS_CommandLine Generation Registration Rendering Phantoms)
set(SMSM_PART_DEPENDS_Python Generation Registration Phantoms)

# The one file of the module library that uses POSIX calls: the durable file write (fsync of the written file,
# the file size limit of getrlimit in the message, standard error silenced with dup2 while NIfTI's writer runs),
# which the C++ and ITK libraries do not offer.
set(SMSM_MODULE_POSIX_FILES IO/src/itkSMSMFileWrite.cxx)

# The parts that `part` uses: the ones listed for it and, through them, theirs.
function(smsm_part_uses part result)
  set(_all ${SMSM_MODULE_PARTS} ${SMSM_APPLICATION_PARTS} ${SMSM_FRONT_END_PARTS})
  set(_uses "")
  set(_todo ${SMSM_PART_DEPENDS_${part}})
  while(_todo)
    list(POP_FRONT _todo _next)
    if(NOT _next IN_LIST _all)
      message(FATAL_ERROR "SMSMParts.cmake: ${part} uses '${_next}', which is no part")
    endif()
    if(NOT _next IN_LIST _uses)
      list(APPEND _uses ${_next})
      list(APPEND _todo ${SMSM_PART_DEPENDS_${_next}})
    endif()
  endwhile()
  if(part IN_LIST _uses)
    message(FATAL_ERROR "SMSMParts.cmake: ${part} uses itself through '${_uses}'")
  endif()
  set(${result} ${_uses} PARENT_SCOPE)
endfunction()
