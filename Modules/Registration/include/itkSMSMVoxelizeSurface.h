/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMVoxelizeSurface_h
#define itkSMSMVoxelizeSurface_h

#include "itkSMSMRigidFit.h"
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

/** Voxelises the faces of a model (all surface groups). Throws an itk::ExceptionObject when the model
 * has no faces: a segmentation needs a closed surface group. */
void
SMSMVoxelizeModel(const StableMassSpringModel & model, const SMSMVoxelGrid & grid, std::vector<unsigned char> & mask);

} // end namespace itk

#endif
