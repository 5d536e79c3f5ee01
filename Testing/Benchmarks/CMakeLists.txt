# Benchmark programs: every *Benchmark.cxx is one executable, linked to the libraries (and to Google
# Benchmark when it was found). They are not tests (nothing here is registered with CTest): run them by
# hand, e.g. ./Testing/Benchmarks/smsmVolumetricBenchmark [--quick], or run the whole suite with
# Utilities/benchmark.sh, which writes Documentation/benchmarks/.
file(GLOB SMSM_BENCHMARK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Benchmark.cxx)
foreach(benchmark_source ${SMSM_BENCHMARK_SOURCES})
  get_filename_component(benchmark_name ${benchmark_source} NAME_WE)
  add_executable(${benchmark_name} ${benchmark_source})
  target_include_directories(${benchmark_name} PRIVATE ${PROJECT_SOURCE_DIR}/Modules/Core/test)
  target_link_libraries(${benchmark_name} PRIVATE SMSMApplication)
  if(TARGET benchmark::benchmark)
    target_link_libraries(${benchmark_name} PRIVATE benchmark::benchmark)
    target_compile_definitions(${benchmark_name} PRIVATE SMSM_HAVE_GOOGLE_BENCHMARK=1)
  endif()
  if(SMSM_WARNING_FLAGS)
    target_compile_options(${benchmark_name} PRIVATE ${SMSM_WARNING_FLAGS})
  endif()
endforeach()

# The CGAL Mesh_3 peer of the suite: one translation unit, only on request (its compilation needs about 3 GB).
if(SMSM_BENCHMARK_MESH3 AND TARGET smsmSuiteBenchmark)
  add_library(smsmMesh3Peer STATIC smsmMesh3Peer.cxx)
  target_link_libraries(smsmMesh3Peer PRIVATE CGAL::CGAL)
  if(SMSM_WARNING_FLAGS)
    target_compile_options(smsmMesh3Peer PRIVATE ${SMSM_WARNING_FLAGS})
  endif()
  target_link_libraries(smsmSuiteBenchmark PRIVATE smsmMesh3Peer)
  target_compile_definitions(smsmSuiteBenchmark PRIVATE SMSM_BENCHMARK_HAVE_MESH3=1)
endif()

# The plot of the suite (VTK charts, rendered off-screen; Utilities/benchmark.sh runs it under xvfb-run).
find_package(VTK 9.1 QUIET COMPONENTS ChartsCore ViewsContext2D RenderingContextOpenGL2 RenderingOpenGL2
  RenderingFreeType InteractionStyle IOImage)
if(VTK_FOUND)
  add_executable(smsmBenchmarkPlot smsmBenchmarkPlot.cxx)
  target_link_libraries(smsmBenchmarkPlot PRIVATE ${VTK_LIBRARIES})
  if(SMSM_WARNING_FLAGS)
    target_compile_options(smsmBenchmarkPlot PRIVATE ${SMSM_WARNING_FLAGS})
  endif()
  vtk_module_autoinit(TARGETS smsmBenchmarkPlot MODULES ${VTK_LIBRARIES})
endif()
