# Example programs: small ITK pipelines that use the module's filters. They are built by the normal
# build and run as tests (see the add_test lines), so they cannot rot.
file(GLOB SMSM_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cxx)
foreach(example_source ${SMSM_EXAMPLE_SOURCES})
  get_filename_component(example ${example_source} NAME_WE)
  add_executable(${example} ${example_source})
  target_link_libraries(${example} PRIVATE StableMassSpringModels)
  target_compile_options(${example} PRIVATE ${SMSM_WARNING_FLAGS})
endforeach()
if(SMSM_BUILD_TESTING AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ExampleTests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/ExampleTests.cmake)
endif()
