/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Peak memory of a segmentation at 512^3: a small model adapts to a 512 x 512 x 512 uint8 image, and the process's
// peak resident set size (getrusage) grows by a small multiple of the image and the model. Each test of this file
// runs in a process of its own (CTest), so the peak is this segmentation's.
#include "itkSMSMRegistrationFilter.h"
#include "itkStableMassSpringModelGenerator.h"

#include "smsmProfileTestImages.h"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cmath>
#include <iostream>

namespace
{
using smsmTest::FloatImageType;
using smsmTest::LabelImageType;
using smsmTest::PointType;
using GeneratorType = itk::StableMassSpringModelGenerator<LabelImageType, FloatImageType>;
using FilterType = itk::SMSMRegistrationFilter<LabelImageType, LabelImageType>;

/** Peak resident set size of this process so far (bytes). */
double
PeakBytes()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss);
}
} // namespace

TEST(SMSMSegmentationMemory, PeakIsASmallMultipleOfImageAndModelAt512Cubed)
{
  auto generator = GeneratorType::New();
  generator->SetSegmentation(smsmTest::SampleBall().mask);
  generator->SetIntensityImage(smsmTest::SampleBall().image);
  generator->Update();
  const itk::StableMassSpringModel::Pointer model = generator->GetOutput();

  // 512^3 voxels of 0.5 mm about the sample's ball, moved by 1 mm: the sample's intensities near the ball (100 inside,
  // 200 for x < centre, 0 beyond), 0 elsewhere.
  constexpr unsigned int   n = 512;
  const PointType          centre = smsmTest::SampleBallCentre();
  auto                     image = LabelImageType::New();
  LabelImageType::SizeType size = { { n, n, n } };
  image->SetRegions(LabelImageType::RegionType(size));
  image->SetSpacing(smsmTest::SampleBallSpacing);
  PointType origin;
  for (unsigned int a = 0; a < 3; ++a)
  {
    origin[a] = centre[a] - 0.5 * n * smsmTest::SampleBallSpacing;
  }
  image->SetOrigin(origin);
  image->Allocate(true);
  PointType moved = centre;
  moved[0] += 1.0;
  LabelImageType::IndexType middle;
  image->TransformPhysicalPointToIndex(moved, middle);
  for (long z = middle[2] - 40; z <= middle[2] + 40; ++z)
  {
    for (long y = middle[1] - 40; y <= middle[1] + 40; ++y)
    {
      for (long x = middle[0] - 40; x <= middle[0] + 40; ++x)
      {
        const LabelImageType::IndexType index{ { x, y, z } };
        PointType                       p;
        image->TransformIndexToPhysicalPoint(index, p);
        const bool inside = p.EuclideanDistanceTo(moved) <= smsmTest::SampleBallRadius;
        image->SetPixel(index, inside ? 100 : (p[0] < moved[0] ? 200 : 0));
      }
    }
  }
  const double imageBytes = static_cast<double>(n) * n * n;
  const double modelBytes = 200.0 * static_cast<double>(model->GetNumberOfMasses() + model->GetNumberOfSprings());
  const double before = PeakBytes();

  auto filter = FilterType::New();
  filter->SetModel(model);
  filter->SetImage(image);
  filter->Update();
  const double after = PeakBytes();
  const double growth = after - before;

  // The result is right too.
  const LabelImageType * segmentation = filter->GetSegmentation();
  std::size_t            both = 0;
  std::size_t            segmented = 0;
  std::size_t            truth = 0;
  for (long z = middle[2] - 40; z <= middle[2] + 40; ++z)
  {
    for (long y = middle[1] - 40; y <= middle[1] + 40; ++y)
    {
      for (long x = middle[0] - 40; x <= middle[0] + 40; ++x)
      {
        const LabelImageType::IndexType index{ { x, y, z } };
        PointType                       p;
        image->TransformIndexToPhysicalPoint(index, p);
        const bool in = p.EuclideanDistanceTo(moved) <= smsmTest::SampleBallRadius;
        const bool s = segmentation->GetPixel(index) != 0;
        both += in && s;
        segmented += s;
        truth += in;
      }
    }
  }
  const double dice = 2.0 * static_cast<double>(both) / static_cast<double>(segmented + truth);
  std::cout << model->GetNumberOfMasses() << " masses; image " << imageBytes / 1e6 << " MB, peak before "
            << before / 1e6 << " MB, after " << after / 1e6 << " MB: growth " << growth / 1e6
            << " MB = " << growth / (imageBytes + modelBytes) << " x (image + model); Dice " << dice << ", "
            << filter->GetNumberOfIterationsRun() << " iterations" << std::endl;
  EXPECT_GT(dice, 0.9);
  // What segmentation adds to the image it is given: the segmentation on the image's grid and the voxelisation's mask
  // (1 byte per voxel each), the full-resolution copies of the image that the anatomy match's downsampling orients
  // (OrientImageFilter), and the features of the block the model reaches: about 5 times the image here. Another
  // whole-image copy in float32 would add 4 times.
  EXPECT_LT(growth, 6.0 * (imageBytes + modelBytes));
}
