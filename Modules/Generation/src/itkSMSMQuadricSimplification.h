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

// Quadric-error-metric edge collapse of a triangle mesh, compiled once in the library. Only standard-library types
// (and SMSMTriangleMesh) cross this interface; no CGAL or VTK.

#include "detail/itkSMSMSurfaceMesh.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace itk
{

/** Options of SMSMSimplifyQuadric(). The defaults are the behaviour of the surface mesher. */
struct SMSMQuadricSimplificationParameters
{
  /** Stop when the mesh has at most this many triangles (a collapse removes two triangles, so a closed mesh ends
   * at the target or one below it), or earlier when no valid collapse remains. */
  std::size_t targetFaces{ 0 };
  /** Largest angle (degrees, in (0, 180)) by which a collapse may turn the normal of a surviving triangle; 90: no
   * normal may flip (the semantics of CGAL's Bounded_normal_change_filter). */
  double maximumNormalChange{ 90.0 };
  /** Weights each face's plane quadric by the face area. Off by default: unit-normal plane quadrics, as CGAL's
   * GarlandHeckbert_plane_policies. */
  bool areaWeightedQuadrics{ false };
  /** A collapse may not create a triangle of quality 4 sqrt(3) area / (sum of squared edge lengths) (1:
   * equilateral) below this value, unless the triangles it replaces already had one as poor. 0: no bound (as CGAL's
   * edge_collapse). */
  double minimumTriangleQuality{ 0.0 };
  /** Largest root mean square distance (mm) of a collapse's placement to the planes of the faces merged into it;
   * a collapse beyond it is refused, so the simplification stops short of the target where it would move the
   * surface further than this (sharp rims, thin walls). 0: no bound. */
  double maximumError{ 0.0 };
  /** Vertices that stay where they are (a non-zero entry per input point; shorter than the point list: the rest are
   * free). No edge at a kept vertex is collapsed, so the mesh keeps its input detail there. Empty: none. */
  std::vector<std::uint8_t> keptVertices;
};

/** What SMSMSimplifyQuadric() did. */
struct SMSMQuadricSimplificationReport
{
  std::size_t inputFaces{ 0 };
  std::size_t outputFaces{ 0 };
  std::size_t collapses{ 0 };
  /** Collapses that were tried and refused (topology, normal change or degenerate triangle); an edge can be
   * refused several times. */
  std::size_t rejectedCollapses{ 0 };
  /** Vertices that never move: on a boundary or at a non-manifold edge or vertex of the input, or kept. */
  std::size_t lockedVertices{ 0 };
  /** Edge evaluations that placed the vertex on the edge (minimum on the segment) because the 3x3 system was
   * (nearly) singular or its solution far from the edge. */
  std::size_t fallbackPlacements{ 0 };
  /** Whether the face count reached the target (false: no valid collapse remained). */
  bool targetReached{ false };
};

/** Simplifies a triangle mesh by quadric-error-metric edge collapse (Garland and Heckbert 1997).
 *
 * Every vertex carries the sum of the plane quadrics of its incident triangles (unit normals unless
 * areaWeightedQuadrics). The edges are collapsed in the order of increasing cost, cost = quadric error of the two
 * endpoints' summed quadric at the placement; ties are broken by a stable edge index, so the result is
 * deterministic (identical on every run, independent of pointer values and thread count). The placement
 * minimises the summed quadric (3x3 solve) when that system is well conditioned and its solution lies within
 * two edge lengths of the edge's midpoint; otherwise the quadric is minimised on the segment between the two
 * endpoints (the midpoint when it is constant there), which keeps planar regions exactly planar and sharp creases
 * on their line.
 *
 * A collapse is done only when it keeps the topology and the geometry valid:
 * - both endpoints are interior manifold vertices (boundary and non-manifold vertices are locked and keep their
 *   position: the boundary is kept exactly);
 * - the link condition holds (the common neighbours of the two endpoints are exactly the two opposite vertices of
 *   the edge's two triangles), no vertex ends with fewer than three neighbours, and a tetrahedron is never
 *   collapsed (a closed component keeps at least four vertices);
 * - no surviving triangle turns its normal by more than maximumNormalChange, none becomes degenerate (doubled
 *   area below 1e-6 times its squared longest edge), no new triangle folds onto a neighbour (normals more than 179
 *   degrees apart, as CGAL's edge_collapse), and, when minimumTriangleQuality is set, no triangle poorer than that
 *   bound (and than the triangles it replaces) is created.
 *
 * A refused edge is tried again after a collapse next to it. The output holds the points used
 * by the remaining triangles, in input order (moved points at their placement, the others bit-identical), and
 * the remaining triangles in input order with their orientation kept.
 *
 * `tick` (optional) is called every 1024 collapses; it may throw (an abort): the exception propagates, the input
 * is never modified.
 *
 * Throws an itk::ExceptionObject when a triangle references a point out of range, repeats a point, or a
 * coordinate is not finite.
 *
 * \par References
 * Garland M., Heckbert P.S.: "Surface Simplification Using Quadric Error Metrics", SIGGRAPH 1997.
 * Dey T.K., Edelsbrunner H., Guha S., Nekhayev D.V.: "Topology preserving edge contraction", 1999 (link
 * condition). */
SMSMTriangleMesh
SMSMSimplifyQuadric(const SMSMTriangleMesh &                    mesh,
                    const SMSMQuadricSimplificationParameters & parameters,
                    const std::function<void()> &               tick = std::function<void()>(),
                    SMSMQuadricSimplificationReport *           report = nullptr);

/** Simplifies as SMSMSimplifyQuadric() with `parameters` (whose targetFaces is ignored) down to each of `targets`
 * in turn, largest first, in one run: the meshes returned (in the order of `targets`) are those that separate calls
 * with each target give, since a smaller target only continues the same deterministic sequence of collapses. A
 * mesher that tries several targets so pays for one simplification instead of one per target. */
std::vector<SMSMTriangleMesh>
SMSMSimplifyQuadricToTargets(const SMSMTriangleMesh &                    mesh,
                             const SMSMQuadricSimplificationParameters & parameters,
                             const std::vector<std::size_t> &            targets,
                             const std::function<void()> &               tick = std::function<void()>());

/** The same with the default options and a target face count. */
SMSMTriangleMesh
SMSMSimplifyQuadric(const SMSMTriangleMesh &          mesh,
                    std::size_t                       targetFaces,
                    const std::function<void()> &     tick = std::function<void()>(),
                    SMSMQuadricSimplificationReport * report = nullptr);

} // end namespace itk

#endif // itkSMSMQuadricSimplification_h
