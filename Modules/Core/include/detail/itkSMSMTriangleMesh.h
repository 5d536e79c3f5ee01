/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMTriangleMesh_h
#define itkSMSMTriangleMesh_h

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace itk
{

/** A triangle mesh in physical coordinates: points and triangles (indices into points). */
struct SMSMTriangleMesh
{
  std::vector<std::array<double, 3>>        points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/** The result of SMSMCheckTriangleMesh(). */
struct SMSMTriangleMeshCheck
{
  /** Every edge is shared by exactly two triangles. */
  bool closed{ false };
  /** No edge in more than two triangles and the triangles around every vertex form one fan. */
  bool manifold{ false };
  /** Every edge is used once in each direction by its two triangles. */
  bool consistentlyOriented{ false };
  /** Two triangles that are not neighbours intersect (only computed when asked for). */
  bool selfIntersecting{ false };
  /** Whether the self-intersection test was run. */
  bool selfIntersectionTested{ false };
  /** Triangles with a repeated vertex or (almost) zero area. */
  std::size_t degenerateTriangles{ 0 };
  std::size_t boundaryEdges{ 0 };
  std::size_t nonManifoldEdges{ 0 };
  std::size_t nonManifoldVertices{ 0 };
  /** Points used by no triangle. */
  std::size_t isolatedPoints{ 0 };
  /** Edge-connected components of the triangles. */
  std::size_t components{ 0 };
  /** Per component (ordered by the smallest point index in the component): Euler characteristic V - E + F. */
  std::vector<long> componentEulerCharacteristics;
  /** Per component: signed enclosed volume (mm^3), positive for outward normals. */
  std::vector<double> componentVolumes;
  /** Sum of the signed volumes. */
  double      volume{ 0.0 };
  double      area{ 0.0 };
  double      minimumEdgeLength{ 0.0 };
  double      maximumEdgeLength{ 0.0 };
  double      meanEdgeLength{ 0.0 };
  std::size_t edges{ 0 };

  /** Closed, manifold, oriented, no degenerate triangle, and no self-intersection (if tested). */
  bool
  IsValidClosedSurface() const
  {
    return closed && manifold && consistentlyOriented && degenerateTriangles == 0 &&
           !(selfIntersectionTested && selfIntersecting) && !componentVolumes.empty();
  }
};

/** Topology and geometry checks of a triangle mesh: closed, manifold, consistently oriented, degenerate
 * triangles, components with their Euler characteristics and volumes, area and edge lengths (no self-intersection
 * test; see SMSMCheckTriangleMesh). Throws an itk::ExceptionObject for a triangle index out of range. */
SMSMTriangleMeshCheck
SMSMCheckTriangleMeshTopology(const SMSMTriangleMesh & mesh);

} // end namespace itk

#endif
