/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// CGAL Mesh_3 on a labelled image: the peer a user would pick to make a volumetric mesh of an organ from
// its segmentation. Built only with SMSM_BENCHMARK_MESH3=ON (about 3 GB of compiler memory).

#include "smsmMesh3Peer.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Image_3.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/make_mesh_3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Domain = CGAL::Labeled_mesh_domain_3<Kernel>;
using Triangulation = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using Complex = CGAL::Mesh_complex_3_in_triangulation_3<Triangulation>;
using Criteria = CGAL::Mesh_criteria_3<Triangulation>;

struct Run
{
  double      seconds{ 0.0 };
  std::size_t vertices{ 0 };
  std::size_t cells{ 0 };
};

Run
MeshOnce(const unsigned char *              labels,
         const std::array<std::size_t, 3> & size,
         const std::array<double, 3> &      spacing,
         const std::array<double, 3> &      origin,
         double                             h)
{
  namespace p = CGAL::parameters;
  const auto start = std::chrono::steady_clock::now();
  // A CGAL::Image_3 built from the ITK buffer (same voxel order: x fastest), with the grid's spacing and origin.
  _image * raw =
    _createImage(size[0], size[1], size[2], 1, spacing[0], spacing[1], spacing[2], 1, WK_FIXED, SGN_UNSIGNED);
  if (raw == nullptr || raw->data == nullptr)
  {
    throw std::runtime_error("CGAL could not allocate the label image");
  }
  std::memcpy(raw->data, labels, size[0] * size[1] * size[2]);
  raw->tx = static_cast<float>(origin[0]);
  raw->ty = static_cast<float>(origin[1]);
  raw->tz = static_cast<float>(origin[2]);
  CGAL::Image_3 image(raw);
  Domain        domain = Domain::create_labeled_image_mesh_domain(image);
  Criteria      criteria(p::facet_angle = 25.0,
                    p::facet_size = h,
                    p::facet_distance = 0.25 * h,
                    p::cell_radius_edge_ratio = 3.0,
                    p::cell_size = h);
  const Complex complex = CGAL::make_mesh_3<Complex>(domain, criteria);
  Run           run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.vertices = complex.triangulation().number_of_vertices();
  run.cells = complex.number_of_cells_in_complex();
  return run;
}
} // namespace

namespace smsmBenchmark
{

Mesh3Result
RunMesh3(const unsigned char *              labels,
         const std::array<std::size_t, 3> & size,
         const std::array<double, 3> &      spacing,
         const std::array<double, 3> &      origin,
         std::size_t                        targetVertices,
         unsigned int                       repeats,
         const std::function<void()> &      beforeEachTimedRun)
{
  const std::size_t n = size[0] * size[1] * size[2];
  std::size_t       objectVoxels = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    objectVoxels += labels[i] != 0;
  }
  if (objectVoxels == 0 || targetVertices == 0)
  {
    throw std::runtime_error("Mesh_3 peer: empty label image or zero target vertex count");
  }
  // First guess: a vertex per h^3 of object volume, then scale h by (vertices / target)^(1/3) (vertex counts of
  // Delaunay refinement grow about as h^-3 inside and h^-2 on the surface; the cube root converges from above).
  const double volume = static_cast<double>(objectVoxels) * spacing[0] * spacing[1] * spacing[2];
  double       h = 1.5 * std::cbrt(volume / static_cast<double>(targetVertices));
  Mesh3Result  result;
  double       bestH = h;
  double       bestError = -1.0;
  for (unsigned int tuning = 0; tuning < 6; ++tuning)
  {
    const Run    run = MeshOnce(labels, size, spacing, origin, h);
    const double ratio =
      static_cast<double>(std::max<std::size_t>(run.vertices, 1)) / static_cast<double>(targetVertices);
    const double error = std::abs(std::log(ratio));
    ++result.tuningRuns;
    if (bestError < 0.0 || error < bestError)
    {
      bestError = error;
      bestH = h;
    }
    if (std::abs(ratio - 1.0) <= 0.15)
    {
      break;
    }
    h *= std::cbrt(ratio);
  }
  std::vector<double> times;
  Run                 last;
  for (unsigned int r = 0; r < std::max(1u, repeats); ++r)
  {
    if (beforeEachTimedRun)
    {
      beforeEachTimedRun();
    }
    last = MeshOnce(labels, size, spacing, origin, bestH);
    times.push_back(last.seconds);
  }
  std::sort(times.begin(), times.end());
  result.seconds = times[times.size() / 2];
  result.vertices = last.vertices;
  result.cells = last.cells;
  result.size = bestH;
  result.timedRuns = static_cast<unsigned int>(times.size());
  std::ostringstream criteria;
  criteria.precision(3);
  criteria << "facet_angle 25, facet_size " << bestH << " mm, facet_distance " << 0.25 * bestH
           << " mm, cell_radius_edge_ratio 3, cell_size " << bestH << " mm; make_mesh_3 defaults (perturb, exude)";
  result.criteria = criteria.str();
  return result;
}

} // namespace smsmBenchmark
