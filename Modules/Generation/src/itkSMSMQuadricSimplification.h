/*=========================================================================
 *
 *  StableMassSpringModels: automatic generation of Stable Mass-Spring Models
 *  from one sample segmentation, and model-based segmentation with them.
 *
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMQuadricSimplification_h
#define itkSMSMQuadricSimplification_h

// Quadric-error-metric edge collapse of a closed triangle mesh (CGAL's edge_collapse), compiled once in the
// library. Only standard-library types (and SMSMTriangleMesh) cross this interface.

#include "detail/itkSMSMSurfaceMesh.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace itk
{

/** Options of SMSMSimplifyQuadric(). */
struct SMSMQuadricSimplificationParameters
{
  /** Stop when the mesh has at most this many triangles, or earlier when no valid collapse remains. */
  std::size_t targetFaces{ 0 };
  /** Largest root mean square distance (mm) of a collapse's placement to the planes of the faces merged into it;
   * a collapse beyond it is refused, so the simplification stops short of the target where it would move the
   * surface further than this (sharp rims, thin walls). 0: no bound. */
  double maximumError{ 0.0 };
  /** Vertices that stay where they are (a non-zero entry per input point; shorter than the point list: the rest are
   * free). No edge at a kept vertex is collapsed, so the mesh keeps its input detail there. Empty: none. */
  std::vector<std::uint8_t> keptVertices;
};

/** Simplifies a closed, oriented 2-manifold triangle mesh by quadric-error-metric edge collapse (Garland and
 * Heckbert 1997): CGAL's Surface_mesh_simplification::edge_collapse with the GarlandHeckbert_plane_policies
 * (unit-normal plane quadrics, the optimal placement or the best point on the edge when the quadric is singular),
 * the Bounded_normal_change_filter (no surviving triangle flips its normal) and edge_collapse's own link condition,
 * which keeps the topology. The edges at kept vertices are constrained. The result is deterministic.
 *
 * `tick` (optional) is called every 1024 collapses; it may throw (an abort): the exception propagates, the input
 * is never modified.
 *
 * Throws an itk::ExceptionObject when a triangle references a point out of range or repeats a point, a coordinate
 * is not finite, or the triangles do not form an oriented 2-manifold.
 *
 * \par References
 * Garland M., Heckbert P.S.: "Surface Simplification Using Quadric Error Metrics", SIGGRAPH 1997. */
SMSMTriangleMesh
SMSMSimplifyQuadric(const SMSMTriangleMesh &                    mesh,
                    const SMSMQuadricSimplificationParameters & parameters,
                    const std::function<void()> &               tick = std::function<void()>());

} // end namespace itk

#endif // itkSMSMQuadricSimplification_h
