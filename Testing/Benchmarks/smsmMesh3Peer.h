/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef smsmMesh3Peer_h
#define smsmMesh3Peer_h

// The CGAL Mesh_3 peer of the benchmark suite, compiled in its own translation unit (smsmMesh3Peer.cxx)
// only when SMSM_BENCHMARK_MESH3 is ON: its compilation needs about 3 GB of memory. Only standard types
// cross this interface.

#include <array>
#include <cstddef>
#include <functional>
#include <string>

namespace smsmBenchmark
{

/** What one tuned Mesh_3 run gave. */
struct Mesh3Result
{
  /** Median wall-clock seconds of the timed runs (Image_3 copy of the buffer + domain + make_mesh_3). */
  double seconds{ 0.0 };
  /** Vertices of the triangulation and cells in the complex of the last timed run. */
  std::size_t vertices{ 0 };
  std::size_t cells{ 0 };
  /** The facet/cell size (mm) the tuning settled on, and how many untimed tuning runs it took. */
  double       size{ 0.0 };
  unsigned int tuningRuns{ 0 };
  unsigned int timedRuns{ 0 };
  /** Criteria in words, for the results. */
  std::string criteria;
};

/** Meshes a label image (x fastest, 0 = outside) with CGAL's Labeled_mesh_domain_3 and make_mesh_3, tuning
 * the facet and cell size (facet distance a quarter of it, facet angle 25 degrees, radius-edge ratio 3) until
 * the vertex count is within 15% of targetVertices (at most 6 tuning runs), then times `repeats` runs, calling
 * beforeEachTimedRun (when given) before each: the caller interleaves its own timed runs with these, so that
 * both see the same load of a shared machine. */
Mesh3Result
RunMesh3(const unsigned char *              labels,
         const std::array<std::size_t, 3> & size,
         const std::array<double, 3> &      spacing,
         const std::array<double, 3> &      origin,
         std::size_t                        targetVertices,
         unsigned int                       repeats,
         const std::function<void()> &      beforeEachTimedRun = {});

} // namespace smsmBenchmark

#endif
