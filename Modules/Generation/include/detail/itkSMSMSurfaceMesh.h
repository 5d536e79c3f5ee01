/*=========================================================================
 *
 *  StableMassSpringModels: automatic generation of Stable Mass-Spring Models
 *  from one sample segmentation, and model-based segmentation with them.
 *
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMSurfaceMesh_h
#define itkSMSMSurfaceMesh_h

// The surface meshing of SurfaceSensorMeshFilter, compiled once in the library (VTK and CGAL stay in
// itkSMSMSurfaceMesh.cxx). Only standard-library types cross this interface.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "detail/itkSMSMTriangleMesh.h"

namespace itk
{

/** SMSMCheckTriangleMeshTopology(), and optionally a test for self-intersections (CGAL). Throws an
 * itk::ExceptionObject for a triangle index out of range. */
SMSMTriangleMeshCheck
SMSMCheckTriangleMesh(const SMSMTriangleMesh & mesh, bool testSelfIntersections);

/** Parameters of SMSMComputeSurfaceMesh(). */
struct SMSMSurfaceMeshParameters
{
  /** Target number of triangles; 0: derive it from targetEdgeLength. */
  std::size_t targetNumberOfFaces{ 0 };
  /** Target edge length (mm), used when targetNumberOfFaces is 0. */
  double targetEdgeLength{ 8.0 };
  /** Triangles are split until no edge is longer (mm); 0: 1.5 times the target edge length (2 times the effective
   * target edge length for a face-count target). */
  double maximumEdgeLength{ 0.0 };
  /** Iterations of windowed-sinc smoothing of the dense surface; 0: no smoothing. */
  unsigned int smoothingIterations{ 15 };
  /** Pass band of the windowed-sinc smoothing (0, 2]. */
  double smoothingPassBand{ 0.1 };
  /** Allows meshing a downsampled mask when the target edge is much longer than a voxel. */
  bool allowDownsampling{ true };
};

/** The result of SMSMComputeSurfaceMesh(): the mesh, its normals and a report of what was done. */
struct SMSMSurfaceMeshResult
{
  /** The final mesh, physical coordinates, triangles counter-clockwise seen from outside. */
  SMSMTriangleMesh mesh;
  /** Area-weighted outward unit vertex normals, one per point. */
  std::vector<std::array<double, 3>> normals;
  /** Checks of the final mesh (with the self-intersection test). */
  SMSMTriangleMeshCheck check;
  /** Integer downsampling factor per index axis of the mask that was meshed (1: full resolution). */
  std::array<unsigned int, 3> downsamplingFactors{ { 1, 1, 1 } };
  /** Triangles of the dense (marching cubes) surface, of the simplified surface, and of the final surface. */
  std::size_t denseFaces{ 0 };
  std::size_t decimatedFaces{ 0 };
  std::size_t finalFaces{ 0 };
  /** The error bound (mm) of a simplification repeated because the first one intersected itself (0: none), and
   * the vertices of the dense surface kept unsimplified around its remaining self-intersections. */
  double      errorBound{ 0.0 };
  std::size_t keptVertices{ 0 };
  /** The face count the simplification aimed at. */
  std::size_t targetFaces{ 0 };
  /** Area of the dense surface (mm^2). */
  double denseArea{ 0.0 };
  /** The effective target edge length and the maximum edge length used (mm). */
  double targetEdgeLength{ 0.0 };
  double maximumEdgeLength{ 0.0 };
  /** The number of smoothing iterations actually used (0 after a fallback to the unsmoothed surface). */
  unsigned int smoothingIterations{ 0 };
  /** Connected components (6-connectivity) and Euler characteristic (6,26) of the full-resolution mask (only
   * computed when downsampling was considered; 0 otherwise). */
  std::size_t maskComponents{ 0 };
  long        maskEulerCharacteristic{ 0 };
  /** Mesh attempts made (1 when the first simplification passed every check). */
  unsigned int attempts{ 0 };
  /** Human-readable notes on fallbacks taken. */
  std::string notes;
  /** Wall-clock seconds per step, as text ("mask 0.01 s, dense 0.02 s, ..."). */
  std::string timings;
};

/** Computes the closed, outward-oriented, simplified boundary surface of a binary mask.
 *
 * \param mask  0/1 voxels, x fastest (ITK buffer order).
 * \param size  number of voxels per index axis.
 * \param indexToPhysical  the 3x3 matrix (row-major) mapping an index step to a physical step
 *        (direction cosines times spacing).
 * \param origin  physical position of index (0,0,0).
 * \param progress  optional, called with values in [0,1].
 *
 * Throws an itk::ExceptionObject when the mask is empty, a parameter is out of range, or no mesh passing
 * the checks (closed, manifold, outward, no self-intersections, topology of the dense surface) was found. */
SMSMSurfaceMeshResult
SMSMComputeSurfaceMesh(const std::uint8_t *                mask,
                       const std::array<std::size_t, 3> &  size,
                       const std::array<double, 9> &       indexToPhysical,
                       const std::array<double, 3> &       origin,
                       const SMSMSurfaceMeshParameters &   parameters,
                       const std::function<void(double)> & progress = std::function<void(double)>());

/** The same for a mask that is a box of a larger grid: `mask` holds size voxels starting at grid position
 * maskStart, and indexToPhysical and origin map the larger grid's index to physical space. The result equals
 * that of meshing the whole grid (all zero outside the box). `progress` is also called (with the last value
 * again) inside long steps, so a callback that throws (an abort) stops the meshing there. */
SMSMSurfaceMeshResult
SMSMComputeSurfaceMesh(const std::uint8_t *                mask,
                       const std::array<std::size_t, 3> &  size,
                       const std::array<std::size_t, 3> &  maskStart,
                       const std::array<double, 9> &       indexToPhysical,
                       const std::array<double, 3> &       origin,
                       const SMSMSurfaceMeshParameters &   parameters,
                       const std::function<void(double)> & progress = std::function<void(double)>());

/** Connected components (6-connectivity) and Euler characteristic of the foreground of a 0/1 mask, with the
 * (6,26) digital topology: voxels - face adjacencies + 2x2 squares - 2x2x2 cubes. Used to check that
 * downsampling kept the topology (both resolutions are counted the same way). The marching-cubes surface has
 * the same components; its Euler characteristic is twice this value for masks without ambiguous voxel
 * configurations (e.g. smooth shapes), but VTK's case table resolves some ambiguous configurations differently. */
void
SMSMMaskTopology(const std::uint8_t *               mask,
                 const std::array<std::size_t, 3> & size,
                 std::size_t &                      components,
                 long &                             eulerCharacteristic);

} // end namespace itk

#endif // itkSMSMSurfaceMesh_h
