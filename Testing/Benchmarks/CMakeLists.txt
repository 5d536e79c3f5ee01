# Benchmark programs: every *Benchmark.cxx is one executable, linked to the library (and to Google
# Benchmark when it was found). They are not tests: run them by hand, e.g.
#   ./Testing/Benchmarks/smsmVolumetricBenchmark [--quick]
file(GLOB SMSM_BENCHMARK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Benchmark.cxx)
foreach(benchmark_source ${SMSM_BENCHMARK_SOURCES})
  get_filename_component(benchmark_name ${benchmark_source} NAME_WE)
  add_executable(${benchmark_name} ${benchmark_source})
  target_include_directories(${benchmark_name} PRIVATE ${PROJECT_SOURCE_DIR}/Modules/Core/test)
  target_link_libraries(${benchmark_name} PRIVATE StableMassSpringModels)
  if(TARGET benchmark::benchmark)
    target_link_libraries(${benchmark_name} PRIVATE benchmark::benchmark)
    target_compile_definitions(${benchmark_name} PRIVATE SMSM_HAVE_GOOGLE_BENCHMARK=1)
  endif()
  if(SMSM_WARNING_FLAGS)
    target_compile_options(${benchmark_name} PRIVATE ${SMSM_WARNING_FLAGS})
  endif()
endforeach()
