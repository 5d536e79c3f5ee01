# A tiny downstream project: finds the installed StableMassSpringModels package, builds a program that uses
# the module's filters, and runs it as a test. CI builds it against `cmake --install` of the module.
cmake_minimum_required(VERSION 3.16.3)
project(SMSMDownstream LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(StableMassSpringModels REQUIRED)
message(STATUS "Found StableMassSpringModels ${StableMassSpringModels_VERSION}")

add_executable(smsmDownstream smsmDownstream.cxx)
target_link_libraries(smsmDownstream PRIVATE SMSM::StableMassSpringModels)

enable_testing()
add_test(NAME smsmDownstream COMMAND smsmDownstream ${CMAKE_CURRENT_BINARY_DIR}/downstream-model.vtp)
