/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef smsmProfileTestImages_h
#define smsmProfileTestImages_h

// Synthetic images for the tests of the learned contour profiles (header only, test code): a ball whose
// contrast to its outside changes sign across a plane, so that no single polarity fits the whole surface.

#include "smsmTestShapes.h"

namespace smsmTest
{

/** A ball mask and image on one grid. */
struct MixedPolarityBall
{
  LabelImageType::Pointer mask;
  FloatImageType::Pointer image;
  std::size_t             voxels{ 0 };
};

/** On the grid of `grid` (copied): the ball (centre, radius; voxel centres within radius) as a 0/1 mask, and an
 * image that is `inside` in the ball and, outside it, `outsideLow` for x < centre[0] and `outsideHigh` for
 * x >= centre[0] (defaults: 100 in the ball, 200 for x < centre, 0 for x >= centre). */
inline MixedPolarityBall
MakeMixedPolarityBall(const LabelImageType * grid,
                      const PointType &      centre,
                      double                 radius,
                      double                 inside = 100.0,
                      double                 outsideLow = 200.0,
                      double                 outsideHigh = 0.0)
{
  MixedPolarityBall           result;
  std::array<unsigned int, 3> size{};
  std::array<double, 3>       spacing{};
  for (unsigned int d = 0; d < 3; ++d)
  {
    size[d] = static_cast<unsigned int>(grid->GetLargestPossibleRegion().GetSize(d));
    spacing[d] = grid->GetSpacing()[d];
  }
  result.mask = MakeImage<LabelImageType>(size, spacing, grid->GetOrigin(), grid->GetDirection());
  result.image = MakeImage<FloatImageType>(size, spacing, grid->GetOrigin(), grid->GetDirection());
  itk::ImageRegionIteratorWithIndex<LabelImageType> m(result.mask, result.mask->GetBufferedRegion());
  itk::ImageRegionIteratorWithIndex<FloatImageType> v(result.image, result.image->GetBufferedRegion());
  for (; !m.IsAtEnd(); ++m, ++v)
  {
    PointType p;
    result.mask->TransformIndexToPhysicalPoint(m.GetIndex(), p);
    const bool in = p.EuclideanDistanceTo(centre) <= radius;
    m.Set(in ? 1 : 0);
    v.Set(static_cast<float>(in ? inside : (p[0] < centre[0] ? outsideLow : outsideHigh)));
    result.voxels += in;
  }
  return result;
}

/** An axis-aligned grid of the given spacing (all axes) covering centre +- halfExtent (mm). */
inline LabelImageType::Pointer
MakeCubeGrid(const PointType & centre, double halfExtent, double spacing)
{
  return MakeImageAround<LabelImageType>(centre, { halfExtent, halfExtent, halfExtent }, { spacing, spacing, spacing });
}

/** The sample both profile suites use: a mixed-polarity ball of radius 8 mm on a 0.5 mm grid, centred off the
 * grid's voxel centres. Made once per test program. */
constexpr double SampleBallRadius = 8.0;
constexpr double SampleBallSpacing = 0.5;

inline const PointType &
SampleBallCentre()
{
  static const PointType centre = MakePoint(0.25, -0.5, 0.75);
  return centre;
}

inline const MixedPolarityBall &
SampleBall()
{
  static const MixedPolarityBall ball = MakeMixedPolarityBall(
    MakeCubeGrid(SampleBallCentre(), 16.0, SampleBallSpacing), SampleBallCentre(), SampleBallRadius);
  return ball;
}

} // namespace smsmTest

#endif
