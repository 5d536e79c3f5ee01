/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMModelFidelity.h"

#include "itkSMSMVoxelizeSurface.h"

namespace itk
{

double
SMSMModelFidelity(const StableMassSpringModel & model,
                  const SMSMImageBlock &        regions,
                  int                           label,
                  unsigned int                  refinementLevels)
{
  if (regions.IsEmpty())
  {
    itkGenericExceptionMacro("SMSMModelFidelity: the region block is empty; cut it around the model.");
  }
  SMSMVoxelGrid grid;
  grid.size = regions.size;
  grid.origin = regions.origin;
  grid.physicalToIndex = regions.physicalToIndex;
  std::vector<unsigned char> mask;
  SMSMVoxelizeModel(model, grid, mask, refinementLevels);
  std::size_t both = 0;
  std::size_t inside = 0;
  std::size_t object = 0;
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    const bool isObject = static_cast<int>(regions.values[v]) == label;
    inside += mask[v] != 0;
    object += isObject;
    both += mask[v] != 0 && isObject;
  }
  return inside + object > 0 ? 2.0 * static_cast<double>(both) / static_cast<double>(inside + object) : 0.0;
}

double
SMSMObjectThickness(const SMSMImageBlock & regions, int label)
{
  const auto &      size = regions.size;
  const std::size_t stride[3] = { 1, size[0], size[0] * size[1] };
  const double      faceArea[3] = { regions.spacing[1] * regions.spacing[2],
                                    regions.spacing[0] * regions.spacing[2],
                                    regions.spacing[0] * regions.spacing[1] };
  std::size_t       voxels = 0;
  double            area = 0.0;
  std::size_t       v = 0;
  for (std::size_t z = 0; z < size[2]; ++z)
  {
    for (std::size_t y = 0; y < size[1]; ++y)
    {
      for (std::size_t x = 0; x < size[0]; ++x, ++v)
      {
        if (static_cast<int>(regions.values[v]) != label)
        {
          continue;
        }
        ++voxels;
        const std::size_t index[3] = { x, y, z };
        for (unsigned int a = 0; a < 3; ++a)
        {
          const bool lowOutside = index[a] == 0 || static_cast<int>(regions.values[v - stride[a]]) != label;
          const bool highOutside = index[a] + 1 == size[a] || static_cast<int>(regions.values[v + stride[a]]) != label;
          area += faceArea[a] * (static_cast<double>(lowOutside) + static_cast<double>(highOutside));
        }
      }
    }
  }
  const double volume = static_cast<double>(voxels) * regions.spacing[0] * regions.spacing[1] * regions.spacing[2];
  return area > 0.0 ? 3.0 * volume / area : 0.0;
}

} // end namespace itk
