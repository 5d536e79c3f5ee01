/*=========================================================================
 *
 *  StableMassSpringModels: a phantom of three touching structures with exact truth
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMStructureSetPhantom_h
#define itkSMSMStructureSetPhantom_h

#include "itkImage.h"

#include <cmath>
#include <cstdint>
#include <random>

namespace itk
{
namespace SMSMTest
{
/** An ellipsoid (semi-axes 17, 10, 7 mm: no symmetry of rotation, so that its placement is unique) cut across its long
 * axis into three touching structures: labels 11 (x < -5 mm from the centre), 12 (a slab of 10 mm) and 13; intensities
 * 100, 160 and 220 on a background of 20, with Gaussian noise of the given standard deviation. The shape is moved by
 * `shift` (mm) and scaled by `scale` about the grid's centre, and the label map is the exact truth of the image. 1 mm
 * voxels, 56 x 40 x 40. */
struct StructureSetPhantom
{
  Image<float, 3>::Pointer labels;
  Image<float, 3>::Pointer image;
};

inline StructureSetPhantom
MakeStructureSetPhantom(const double shift[3], double scale, double noise, unsigned int seed = 1)
{
  StructureSetPhantom       result;
  Image<float, 3>::SizeType size{ { 56, 40, 40 } };
  for (Image<float, 3>::Pointer * target : { &result.labels, &result.image })
  {
    *target = Image<float, 3>::New();
    (*target)->SetRegions(size);
    (*target)->Allocate(true);
  }
  std::mt19937                     random(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double                     centre[3] = { 27.5, 19.5, 19.5 };
  for (unsigned int z = 0; z < size[2]; ++z)
  {
    for (unsigned int y = 0; y < size[1]; ++y)
    {
      for (unsigned int x = 0; x < size[0]; ++x)
      {
        const double px = (x - centre[0] - shift[0]) / scale;
        const double py = (y - centre[1] - shift[1]) / scale;
        const double pz = (z - centre[2] - shift[2]) / scale;
        const bool   inside = px * px / (17.0 * 17.0) + py * py / 100.0 + pz * pz / 49.0 <= 1.0;
        const int    label = !inside ? 0 : (px < -5.0 ? 11 : (px < 5.0 ? 12 : 13));
        const double value = label == 0 ? 20.0 : (label == 11 ? 100.0 : (label == 12 ? 160.0 : 220.0));
        const Image<float, 3>::IndexType index{ { x, y, z } };
        result.labels->SetPixel(index, static_cast<float>(label));
        result.image->SetPixel(index, static_cast<float>(value + noise * gauss(random)));
      }
    }
  }
  return result;
}
} // namespace SMSMTest
} // namespace itk

#endif
