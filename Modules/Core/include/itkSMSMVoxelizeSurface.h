/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMVoxelizeSurface_h
#define itkSMSMVoxelizeSurface_h

#include "detail/itkSMSMVectorMath.h"
#include "itkStableMassSpringModel.h"

#include <array>
#include <cstdint>
#include <vector>

namespace itk
{

/** The geometry of a voxel grid: size, the physical position of voxel (0,0,0), and the matrix that maps
 * a physical offset to a continuous index offset (the inverse of direction * diag(spacing)). */
struct SMSMVoxelGrid
{
  std::array<std::size_t, 3> size{ { 0, 0, 0 } };
  SMSMVector3                origin{ 0, 0, 0 };
  SMSMMatrix3                physicalToIndex{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
};

/** Voxelises the volume enclosed by a triangle surface (physical coordinates) on a grid: mask[v] is 1
 * for voxels whose centre is inside, 0 otherwise (first index fastest; mask is resized).
 *
 * The triangles are mapped to continuous index space and rays are cast along the first index axis
 * through every row of voxel centres (shifted by a tiny irrational offset so that rays never pass
 * exactly through vertices or edges); the crossings of a row are sorted and filled by parity (even-odd
 * rule). So closed surfaces of any genus, several components and nested surfaces (a shell between an
 * outer and an inner surface) are filled correctly, and the orientation of the triangles does not
 * matter. Shared edges are evaluated identically by both triangles (watertight). The cost is
 * proportional to the area of the surface (in voxels) plus the size of the grid.
 * \ingroup StableMassSpringModels */
void
SMSMVoxelizeSurface(const std::vector<SMSMVector3> &                  vertices,
                    const std::vector<std::array<std::uint32_t, 3>> & triangles,
                    const SMSMVoxelGrid &                             grid,
                    std::vector<unsigned char> &                      mask);

/** Refines a triangle surface towards the smooth surface its vertices sample, keeping every vertex where
 * it is: each round splits every triangle into four, and the new vertex on an edge (a, b) is the
 * midpoint of the cubic Hermite curve from a to b whose tangents lie in the tangent planes of the unit
 * normals n_a and n_b: (a + b) / 2 + ((b - a).n_b n_b - (b - a).n_a n_a) / 8. On a sphere of radius R
 * this moves an edge's midpoint outward by the sagitta |b - a|^2 / (8 R) (to second order), so a coarse
 * mesh whose vertices lie on a curved boundary no longer cuts inside convex parts and bulges outside
 * concave ones; on flat parts nothing moves. The offset is capped at a quarter of the edge length
 * (creases and noisy normals cannot fold the surface). The normals are the area-weighted vertex normals
 * of the triangles (so the triangles must be consistently oriented, as a model's faces are); the new
 * vertices get the normalised mean of their edge's end normals. Deterministic; vertices is extended and
 * triangles replaced. levels = 0 leaves the surface unchanged.
 * \ingroup StableMassSpringModels */
void
SMSMRefineSurface(std::vector<SMSMVector3> &                  vertices,
                  std::vector<std::array<std::uint32_t, 3>> & triangles,
                  unsigned int                                levels);

/** Voxelises the faces of a model (all surface groups), after refinementLevels rounds of
 * SMSMRefineSurface (0: the flat faces as they are). Throws an itk::ExceptionObject when the model has
 * no faces: a segmentation needs a closed surface group. */
void
SMSMVoxelizeModel(const StableMassSpringModel & model,
                  const SMSMVoxelGrid &         grid,
                  std::vector<unsigned char> &  mask,
                  unsigned int                  refinementLevels = 0);

} // end namespace itk

#endif
