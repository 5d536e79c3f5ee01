/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMPhantom.h"

#include "itkImageFileReader.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkMultiThreaderBase.h"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <unistd.h>

namespace
{
constexpr double Pi = 3.14159265358979323846;

itk::SMSMPhantomParameters
SmallVentricle()
{
  itk::SMSMPhantomParameters p;
  p.kind = itk::SMSMPhantomKind::Ventricle;
  p.size = { { 64, 64, 64 } };
  p.spacing = { { 1.5, 1.5, 1.5 } };
  return p;
}

itk::SMSMPhantomParameters
SmallCartilage()
{
  itk::SMSMPhantomParameters p;
  p.kind = itk::SMSMPhantomKind::Cartilage;
  p.size = { { 64, 64, 64 } };
  p.spacing = { { 0.75, 0.75, 0.75 } };
  // Centre the shield (canonical y in [-19.3, 3], z in [-19, 26]) on the grid.
  p.translation = itk::SMSMPhantomVector(0.0, 8.0, -3.5);
  return p;
}

template <typename TImage>
bool
SameBuffer(const TImage * a, const TImage * b)
{
  const std::size_t n = a->GetLargestPossibleRegion().GetNumberOfPixels();
  return n == b->GetLargestPossibleRegion().GetNumberOfPixels() &&
         std::memcmp(a->GetBufferPointer(), b->GetBufferPointer(), n * sizeof(typename TImage::PixelType)) == 0;
}

std::size_t
CountLabel(const itk::SMSMPhantomLabelImageType * image, unsigned char label)
{
  const std::size_t     n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  const unsigned char * buffer = image->GetBufferPointer();
  std::size_t           count = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    count += buffer[i] == label ? 1 : 0;
  }
  return count;
}

double
VoxelVolume(const itk::SMSMPhantomParameters & p)
{
  return p.spacing[0] * p.spacing[1] * p.spacing[2];
}

/** Volume of the solid ellipsoid x^2/a^2 + y^2/a^2 + z^2/c^2 <= 1 below the plane z = h (-c <= h <= c):
 * the integral of pi a^2 (1 - z^2/c^2) from -c to h. */
double
CutEllipsoidVolume(double a, double c, double h)
{
  return Pi * a * a * (h - h * h * h / (3.0 * c * c) + 2.0 * c / 3.0);
}

/** Analytic volume of the canonical ventricle wall. */
double
AnalyticWallVolume(double scale)
{
  const double s3 = scale * scale * scale;
  return s3 * (CutEllipsoidVolume(25.0, 40.0, 12.0) - CutEllipsoidVolume(16.0, 32.0, 12.0));
}

/** Calls f(offset, worldPoint) for every voxel. */
template <typename TImage, typename TFunction>
void
ForEachVoxel(const TImage * image, TFunction f)
{
  const auto                 size = image->GetLargestPossibleRegion().GetSize();
  typename TImage::IndexType index;
  itk::Point<double, 3>      world;
  std::size_t                offset = 0;
  for (index[2] = 0; index[2] < static_cast<itk::IndexValueType>(size[2]); ++index[2])
  {
    for (index[1] = 0; index[1] < static_cast<itk::IndexValueType>(size[1]); ++index[1])
    {
      for (index[0] = 0; index[0] < static_cast<itk::IndexValueType>(size[0]); ++index[0], ++offset)
      {
        image->TransformIndexToPhysicalPoint(index, world);
        f(offset, world);
      }
    }
  }
}

std::string
TemporaryDirectory(const std::string & name)
{
  const std::string dir = itksys::SystemTools::GetCurrentWorkingDirectory() + "/smsm-phantom-test-" + name + "-" +
                          std::to_string(static_cast<long>(::getpid()));
  itksys::SystemTools::RemoveADirectory(dir);
  return dir;
}
} // namespace

TEST(SMSMPhantom, DefaultsAndGeometry)
{
  const itk::SMSMPhantomParameters p;
  EXPECT_EQ(p.size[0], 128u);
  EXPECT_EQ(p.rotationAxis[0], 1.0);
  EXPECT_EQ(p.rotationAxis[1], 0.0);
  EXPECT_EQ(p.translation.GetNorm(), 0.0);
  EXPECT_EQ(p.gridDirection[0][0], 1.0);
  EXPECT_EQ(p.gridDirection[0][1], 0.0);

  itk::SMSMPhantomParameters q = SmallVentricle();
  q.size = { { 20, 30, 40 } };
  q.spacing = { { 1.0, 2.0, 0.5 } };
  const itk::SMSMPhantom phantom = itk::MakeSMSMPhantom(q);
  const auto             origin = phantom.image->GetOrigin();
  std::cout << "origin " << origin << std::endl;
  EXPECT_NEAR(origin[0], -9.5, 1e-12);
  EXPECT_NEAR(origin[1], -29.0, 1e-12);
  EXPECT_NEAR(origin[2], -9.75, 1e-12);
  EXPECT_EQ(phantom.segmentation->GetOrigin(), origin);
  EXPECT_EQ(phantom.regions->GetSpacing(), phantom.image->GetSpacing());
  EXPECT_EQ(phantom.parameters.at("kind"), "ventricle");
  EXPECT_EQ(phantom.parameters.at("noise"), "0.1");
  EXPECT_EQ(phantom.parameters.at("blur_fwhm_mm"), "8");
}

TEST(SMSMPhantom, Deterministic)
{
  itk::SMSMPhantomParameters p = SmallVentricle();
  p.size = { { 48, 48, 48 } };
  p.spacing = { { 2.0, 2.0, 2.0 } };
  p.deformation = 3.0;
  p.defectFraction = 0.2;
  const itk::SMSMPhantom a = itk::MakeSMSMPhantom(p);
  const itk::SMSMPhantom b = itk::MakeSMSMPhantom(p);
  EXPECT_TRUE(SameBuffer(a.image.GetPointer(), b.image.GetPointer()));
  EXPECT_TRUE(SameBuffer(a.segmentation.GetPointer(), b.segmentation.GetPointer()));
  EXPECT_TRUE(SameBuffer(a.regions.GetPointer(), b.regions.GetPointer()));

  // Independent of the number of threads.
  const auto threads = itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads();
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(1);
  const itk::SMSMPhantom single = itk::MakeSMSMPhantom(p);
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
  EXPECT_TRUE(SameBuffer(a.image.GetPointer(), single.image.GetPointer()));
  EXPECT_TRUE(SameBuffer(a.regions.GetPointer(), single.regions.GetPointer()));

  // Another seed: other noise (and another deformation).
  p.seed = 2;
  const itk::SMSMPhantom c = itk::MakeSMSMPhantom(p);
  const std::size_t      n = a.image->GetLargestPossibleRegion().GetNumberOfPixels();
  std::size_t            differentIntensity = 0;
  std::size_t            differentLabel = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    differentIntensity += a.image->GetBufferPointer()[i] != c.image->GetBufferPointer()[i] ? 1 : 0;
    differentLabel += a.segmentation->GetBufferPointer()[i] != c.segmentation->GetBufferPointer()[i] ? 1 : 0;
  }
  std::cout << "seed 1 vs 2: " << differentIntensity << " of " << n << " intensities and " << differentLabel
            << " labels differ" << std::endl;
  EXPECT_GT(differentIntensity, n * 9 / 10);
  EXPECT_GT(differentLabel, 0u);

  // Without deformation, the seed only changes the noise.
  p.deformation = 0.0;
  const itk::SMSMPhantom d1 = itk::MakeSMSMPhantom(p);
  p.seed = 3;
  const itk::SMSMPhantom d2 = itk::MakeSMSMPhantom(p);
  EXPECT_TRUE(SameBuffer(d1.segmentation.GetPointer(), d2.segmentation.GetPointer()));
  EXPECT_FALSE(SameBuffer(d1.image.GetPointer(), d2.image.GetPointer()));

  // Cartilage with gaps is deterministic too.
  itk::SMSMPhantomParameters cp = SmallCartilage();
  cp.size = { { 40, 40, 40 } };
  cp.spacing = { { 1.2, 1.2, 1.2 } };
  cp.gaps = 3;
  cp.deformation = 2.0;
  const itk::SMSMPhantom ca = itk::MakeSMSMPhantom(cp);
  const itk::SMSMPhantom cb = itk::MakeSMSMPhantom(cp);
  EXPECT_TRUE(SameBuffer(ca.image.GetPointer(), cb.image.GetPointer()));
  EXPECT_TRUE(SameBuffer(ca.segmentation.GetPointer(), cb.segmentation.GetPointer()));
}

TEST(SMSMPhantom, NoiseFollowsTheModel)
{
  // Without blur, the ventricle noise has std noise*sqrt(100*value): 10 in the wall, 3.16 outside.
  itk::SMSMPhantomParameters p = SmallVentricle();
  p.blurFWHM = 0.0;
  const itk::SMSMPhantom phantom = itk::MakeSMSMPhantom(p);
  const std::size_t      n = phantom.image->GetLargestPossibleRegion().GetNumberOfPixels();
  double                 sum[3] = { 0, 0, 0 }, sum2[3] = { 0, 0, 0 };
  std::size_t            count[3] = { 0, 0, 0 };
  for (std::size_t i = 0; i < n; ++i)
  {
    const unsigned char l = phantom.regions->GetBufferPointer()[i];
    const double        v = phantom.image->GetBufferPointer()[i];
    sum[l] += v;
    sum2[l] += v * v;
    ++count[l];
  }
  const double expectedMean[3] = { 10.0, 100.0, 20.0 };
  for (unsigned int l = 0; l < 3; ++l)
  {
    const double mean = sum[l] / count[l];
    const double sd = std::sqrt(std::max(0.0, sum2[l] / count[l] - mean * mean));
    const double expectedSd = 0.1 * std::sqrt(100.0 * expectedMean[l]);
    std::cout << "label " << l << ": " << count[l] << " voxels, mean " << mean << " sd " << sd << " (expected "
              << expectedMean[l] << ", " << expectedSd << ")" << std::endl;
    EXPECT_NEAR(mean, expectedMean[l], 0.05 * expectedMean[l]);
    EXPECT_NEAR(sd, expectedSd, 0.05 * expectedSd);
  }
}

TEST(SMSMPhantom, VentricleImageMatchesGroundTruth)
{
  itk::SMSMPhantomParameters p = SmallVentricle();
  p.defectFraction = 0.25;
  const itk::SMSMPhantom phantom = itk::MakeSMSMPhantom(p);
  const float *          image = phantom.image->GetBufferPointer();
  const unsigned char *  regions = phantom.regions->GetBufferPointer();
  const unsigned char *  segmentation = phantom.segmentation->GetBufferPointer();
  double                 wallSum = 0, defectSum = 0, poolSum = 0, outsideSum = 0;
  std::size_t            wall = 0, defect = 0, pool = 0, outside = 0, mismatch = 0;
  ForEachVoxel(phantom.image.GetPointer(), [&](std::size_t i, const itk::Point<double, 3> & world) {
    mismatch += (segmentation[i] == 1) != (regions[i] == 1) ? 1 : 0;
    const itk::Point<double, 3> c = phantom.WorldToCanonical(world);
    mismatch += itk::SMSMPhantomCanonicalLabel(p.kind, c) != regions[i] ? 1 : 0;
    double azimuth = std::atan2(c[1], c[0]);
    if (azimuth < 0.0)
    {
      azimuth += 2.0 * Pi;
    }
    const double fraction = azimuth / (2.0 * Pi);
    if (regions[i] == 1)
    {
      // Stay a blur width away from the sector borders (at 0 and 0.25) and from the base.
      if (fraction > 0.4 && fraction < 0.95 && c[2] < 4.0)
      {
        wallSum += image[i];
        ++wall;
      }
      else if (fraction > 0.07 && fraction < 0.18 && c[2] < 4.0)
      {
        defectSum += image[i];
        ++defect;
      }
    }
    else if (regions[i] == 2)
    {
      poolSum += image[i];
      ++pool;
    }
    else if (std::abs(c[2]) > 55.0 || std::hypot(c[0], c[1]) > 38.0)
    {
      outsideSum += image[i];
      ++outside;
    }
  });
  ASSERT_GT(wall, 100u);
  ASSERT_GT(defect, 100u);
  ASSERT_GT(pool, 100u);
  ASSERT_GT(outside, 100u);
  const double wallMean = wallSum / wall, defectMean = defectSum / defect, poolMean = poolSum / pool,
               outsideMean = outsideSum / outside;
  std::cout << "mean intensity: wall " << wallMean << " (" << wall << " voxels), defect " << defectMean << " ("
            << defect << "), pool " << poolMean << " (" << pool << "), far outside " << outsideMean << " (" << outside
            << ")" << std::endl;
  EXPECT_EQ(mismatch, 0u);
  EXPECT_GT(wallMean, 2.0 * poolMean);
  EXPECT_GT(wallMean, 4.0 * outsideMean);
  EXPECT_GT(wallMean, 60.0);
  EXPECT_LT(defectMean, 30.0);
  EXPECT_NEAR(outsideMean, 10.0, 1.0);
  EXPECT_LT(poolMean, 45.0);
}

TEST(SMSMPhantom, WallVolumeMatchesAnalyticShell)
{
  itk::SMSMPhantomParameters p = SmallVentricle();
  p.noise = 0.0;
  p.blurFWHM = 0.0;
  const itk::SMSMPhantom phantom = itk::MakeSMSMPhantom(p);
  const double           volume = CountLabel(phantom.segmentation.GetPointer(), 1) * VoxelVolume(p);
  const double           analytic = AnalyticWallVolume(1.0);
  const double           poolVolume = CountLabel(phantom.regions.GetPointer(), 2) * VoxelVolume(p);
  const double           analyticPool = CutEllipsoidVolume(16.0, 32.0, 12.0);
  std::cout << "wall volume " << volume << " mm^3, analytic " << analytic << " (ratio " << volume / analytic
            << "); pool " << poolVolume << ", analytic " << analyticPool << std::endl;
  EXPECT_NEAR(volume / analytic, 1.0, 0.02);
  EXPECT_NEAR(poolVolume / analyticPool, 1.0, 0.02);

  // Scale 1.1 scales the volume by 1.331; a rotation and translation do not change it.
  p.scale = 1.1;
  p.rotationDegrees = 30.0;
  p.rotationAxis = itk::SMSMPhantomVector(0.0, 1.0, 1.0);
  p.translation = itk::SMSMPhantomVector(2.0, -3.0, 1.5);
  const itk::SMSMPhantom scaled = itk::MakeSMSMPhantom(p);
  const double           scaledVolume = CountLabel(scaled.segmentation.GetPointer(), 1) * VoxelVolume(p);
  std::cout << "scaled wall volume " << scaledVolume << " mm^3, ratio " << scaledVolume / volume << " (expected 1.331)"
            << std::endl;
  EXPECT_NEAR(scaledVolume / volume, 1.331, 0.03);
  EXPECT_NEAR(scaledVolume / AnalyticWallVolume(1.1), 1.0, 0.02);

  // A small smooth deformation keeps the volume nearly (|div D| is small).
  p.scale = 1.0;
  p.deformation = 3.0;
  const itk::SMSMPhantom deformed = itk::MakeSMSMPhantom(p);
  const double           deformedVolume = CountLabel(deformed.segmentation.GetPointer(), 1) * VoxelVolume(p);
  std::cout << "deformed wall volume " << deformedVolume << " mm^3, ratio " << deformedVolume / analytic
            << "; gradient bound " << deformed.parameters.at("deformation_gradient_bound") << std::endl;
  EXPECT_NEAR(deformedVolume / analytic, 1.0, 0.15);
  EXPECT_FALSE(SameBuffer(deformed.segmentation.GetPointer(), phantom.segmentation.GetPointer()));
}

TEST(SMSMPhantom, SameShapeOnAnisotropicRotatedGrid)
{
  itk::SMSMPhantomParameters a = SmallVentricle();
  a.noise = 0.0;
  a.blurFWHM = 0.0;
  a.rotationDegrees = 25.0;
  a.rotationAxis = itk::SMSMPhantomVector(1.0, -1.0, 0.5);
  a.translation = itk::SMSMPhantomVector(3.0, -2.0, 4.0);
  a.deformation = 3.0;
  itk::SMSMPhantomParameters b = a;
  b.size = { { 80, 48, 40 } };
  b.spacing = { { 1.2, 2.0, 2.4 } };
  // Grid axes rotated by 30 degrees about (1, 1, 1).
  const double angle = 30.0 * Pi / 180.0;
  const double k = 1.0 / std::sqrt(3.0);
  const double ca = std::cos(angle), sa = std::sin(angle);
  const double cross[3][3] = { { 0.0, -k, k }, { k, 0.0, -k }, { -k, k, 0.0 } };
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      b.gridDirection[r][c] = (r == c ? ca : 0.0) + sa * cross[r][c] + (1.0 - ca) * k * k;
    }
  }
  const itk::SMSMPhantom pa = itk::MakeSMSMPhantom(a);
  const itk::SMSMPhantom pb = itk::MakeSMSMPhantom(b);
  EXPECT_EQ(pb.image->GetDirection()[0][1], b.gridDirection[0][1]);
  std::size_t           common = 0, agree = 0, both = 0, inA = 0, inB = 0;
  const unsigned char * la = pa.segmentation->GetBufferPointer();
  ForEachVoxel(pa.segmentation.GetPointer(), [&](std::size_t i, const itk::Point<double, 3> & world) {
    itk::SMSMPhantomLabelImageType::IndexType index;
    if (!pb.segmentation->TransformPhysicalPointToIndex(world, index))
    {
      return;
    }
    const unsigned char lb = pb.segmentation->GetPixel(index);
    ++common;
    agree += la[i] == lb ? 1 : 0;
    both += (la[i] == 1 && lb == 1) ? 1 : 0;
    inA += la[i] == 1 ? 1 : 0;
    inB += lb == 1 ? 1 : 0;
  });
  const double agreement = static_cast<double>(agree) / common;
  const double dice = 2.0 * both / static_cast<double>(inA + inB);
  const double volumeA = CountLabel(pa.segmentation.GetPointer(), 1) * VoxelVolume(a);
  const double volumeB = CountLabel(pb.segmentation.GetPointer(), 1) * VoxelVolume(b);
  std::cout << "common points " << common << ", agreement " << agreement << ", Dice " << dice << ", volumes " << volumeA
            << " / " << volumeB << " mm^3" << std::endl;
  ASSERT_GT(common, 100000u);
  EXPECT_GT(agreement, 0.97);
  EXPECT_GT(dice, 0.85);
  EXPECT_NEAR(volumeB / volumeA, 1.0, 0.03);
}

TEST(SMSMPhantom, BlurIsPhysical)
{
  // Noise-free, blurred images of one shape on two grids (isotropic; anisotropic and rotated) agree at common
  // points, for the recursive (sigma >= spacing) and the sampled-kernel (finer) blur.
  for (const double fwhm : { 8.0, 2.0 })
  {
    itk::SMSMPhantomParameters a = SmallVentricle();
    a.noise = 0.0;
    a.blurFWHM = fwhm;
    a.defectFraction = 0.3;
    itk::SMSMPhantomParameters b = a;
    b.size = { { 72, 56, 48 } };
    b.spacing = { { 1.3, 1.7, 2.0 } };
    const double angle = 40.0 * Pi / 180.0;
    b.gridDirection[0][0] = std::cos(angle);
    b.gridDirection[0][1] = -std::sin(angle);
    b.gridDirection[1][0] = std::sin(angle);
    b.gridDirection[1][1] = std::cos(angle);
    const itk::SMSMPhantom pa = itk::MakeSMSMPhantom(a);
    const itk::SMSMPhantom pb = itk::MakeSMSMPhantom(b);
    auto                   interpolator = itk::LinearInterpolateImageFunction<itk::SMSMPhantomImageType, double>::New();
    interpolator->SetInputImage(pb.image);
    const float * ia = pa.image->GetBufferPointer();
    double        sumDifference = 0.0, sumA = 0.0;
    std::size_t   count = 0;
    ForEachVoxel(pa.image.GetPointer(), [&](std::size_t i, const itk::Point<double, 3> & world) {
      if (pa.segmentation->GetBufferPointer()[i] != 1 || !interpolator->IsInsideBuffer(world))
      {
        return;
      }
      sumDifference += std::abs(interpolator->Evaluate(world) - ia[i]);
      sumA += ia[i];
      ++count;
    });
    // The blur keeps the total intensity (a normalised kernel; the phantom is far from the border).
    double                     rawTotal = 0.0, blurredTotal = 0.0;
    itk::SMSMPhantomParameters unblurred = a;
    unblurred.blurFWHM = 0.0;
    const itk::SMSMPhantom raw = itk::MakeSMSMPhantom(unblurred);
    for (std::size_t i = 0; i < pa.image->GetLargestPossibleRegion().GetNumberOfPixels(); ++i)
    {
      rawTotal += raw.image->GetBufferPointer()[i];
      blurredTotal += ia[i];
    }
    const double meanDifference = sumDifference / count;
    std::cout << "blur " << fwhm << " mm: mean |difference| between grids in the wall " << meanDifference
              << " (mean wall intensity " << sumA / count << ", " << count << " points); total intensity ratio "
              << blurredTotal / rawTotal << std::endl;
    ASSERT_GT(count, 5000u);
    EXPECT_LT(meanDifference, (fwhm > 4.0 ? 0.04 : 0.12) * sumA / count);
    EXPECT_NEAR(blurredTotal / rawTotal, 1.0, 0.005);
  }
}

TEST(SMSMPhantom, CanonicalToWorldRoundTrip)
{
  itk::SMSMPhantomParameters p = SmallVentricle();
  p.size = { { 8, 8, 8 } };
  p.scale = 1.2;
  p.rotationDegrees = 35.0;
  p.rotationAxis = itk::SMSMPhantomVector(1.0, 2.0, 3.0);
  p.translation = itk::SMSMPhantomVector(5.0, -7.0, 2.0);
  for (const double deformation : { 0.0, 5.0, 30.0 })
  {
    p.deformation = deformation;
    const itk::SMSMPhantom     phantom = itk::MakeSMSMPhantom(p);
    itk::SMSMPhantomParameters rigid = p;
    rigid.deformation = 0.0;
    const itk::SMSMPhantomTransform similarity(rigid);
    std::mt19937                    engine(7);
    double                          worst = 0.0, largestDisplacement = 0.0;
    for (unsigned int n = 0; n < 2000; ++n)
    {
      itk::Point<double, 3> c;
      for (unsigned int d = 0; d < 3; ++d)
      {
        c[d] = (engine() / 4294967296.0 - 0.5) * 100.0;
      }
      const itk::Point<double, 3> world = phantom.CanonicalToWorld(c);
      worst = std::max(worst, phantom.WorldToCanonical(world).EuclideanDistanceTo(c));
      largestDisplacement = std::max(largestDisplacement, world.EuclideanDistanceTo(similarity.CanonicalToWorld(c)));
    }
    std::cout << "deformation " << deformation << ": round trip error " << worst << " mm, largest displacement "
              << largestDisplacement << " mm, gradient bound " << phantom.transform.GetMaximumGradientBound()
              << std::endl;
    EXPECT_LT(worst, 1e-6);
    EXPECT_LE(largestDisplacement, deformation + 1e-9);
    EXPECT_LT(phantom.transform.GetMaximumGradientBound(), 0.5);
    if (deformation > 0.0)
    {
      EXPECT_GT(largestDisplacement, 0.3 * deformation);
    }
  }
  // A phantom whose transform was not built still maps (from its configuration).
  itk::SMSMPhantom bare;
  bare.configuration = p;
  itk::Point<double, 3> c;
  c.Fill(3.0);
  EXPECT_LT(bare.CanonicalToWorld(c).EuclideanDistanceTo(itk::MakeSMSMPhantom(p).CanonicalToWorld(c)), 1e-12);
}

TEST(SMSMPhantom, Landmarks)
{
  for (const auto kind : { itk::SMSMPhantomKind::Ventricle, itk::SMSMPhantomKind::Cartilage })
  {
    itk::SMSMPhantomParameters p = kind == itk::SMSMPhantomKind::Ventricle ? SmallVentricle() : SmallCartilage();
    p.size = { { 8, 8, 8 } };
    p.deformation = 2.0;
    p.rotationDegrees = 40.0;
    const itk::SMSMPhantom phantom = itk::MakeSMSMPhantom(p);
    const auto             landmarks = itk::SMSMPhantomLandmarks(phantom);
    ASSERT_EQ(landmarks.size(), 6u);
    ASSERT_EQ(itk::SMSMPhantomLandmarkNames(kind).size(), 6u);
    // Not coplanar: some landmark is far from the plane of the first three.
    const itk::Vector<double, 3> u = landmarks[1] - landmarks[0];
    const itk::Vector<double, 3> v = landmarks[2] - landmarks[0];
    itk::Vector<double, 3>       normal = itk::CrossProduct(u, v);
    ASSERT_GT(normal.GetNorm(), 1.0);
    normal.Normalize();
    double offPlane = 0.0;
    for (std::size_t i = 3; i < 6; ++i)
    {
      offPlane = std::max(offPlane, std::abs((landmarks[i] - landmarks[0]) * normal));
    }
    // Every landmark lies on the boundary of a labelled region: labels differ within 0.3 mm of it.
    unsigned int onBoundary = 0;
    for (const auto & landmark : landmarks)
    {
      const itk::Point<double, 3> c = phantom.WorldToCanonical(landmark);
      bool                        seen[3] = { false, false, false };
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
          {
            itk::Point<double, 3> q = c;
            q[0] += 0.3 * dx;
            q[1] += 0.3 * dy;
            q[2] += 0.3 * dz;
            seen[itk::SMSMPhantomCanonicalLabel(kind, q)] = true;
          }
      onBoundary += (seen[0] + seen[1] + seen[2]) >= 2 ? 1 : 0;
    }
    std::cout << itk::SMSMPhantomKindName(kind) << ": largest distance from the plane of the first three landmarks "
              << offPlane << " mm; " << onBoundary << " of 6 on a boundary" << std::endl;
    EXPECT_GT(offPlane, 5.0);
    EXPECT_EQ(onBoundary, 6u);
  }
  // The ventricle apex moves with the scale.
  itk::SMSMPhantomParameters p = SmallVentricle();
  p.size = { { 8, 8, 8 } };
  p.scale = 1.1;
  const auto landmarks = itk::SMSMPhantomLandmarks(itk::MakeSMSMPhantom(p));
  EXPECT_NEAR(landmarks[0][2], -44.0, 1e-9);
  EXPECT_NEAR(landmarks[1][2], 13.2, 1e-9);
}

TEST(SMSMPhantom, CartilageGapsAreDarkButCartilage)
{
  itk::SMSMPhantomParameters p = SmallCartilage();
  p.gaps = 3;
  const itk::SMSMPhantom phantom = itk::MakeSMSMPhantom(p);
  const auto             centres = itk::SMSMPhantomGapCentres(phantom);
  ASSERT_EQ(centres.size(), 3u);
  const float *            image = phantom.image->GetBufferPointer();
  const unsigned char *    segmentation = phantom.segmentation->GetBufferPointer();
  double                   gapSum = 0, cartilageSum = 0, tissueSum = 0;
  std::size_t              gap = 0, cartilage = 0, tissue = 0;
  std::vector<std::size_t> perGap(centres.size(), 0);
  ForEachVoxel(phantom.image.GetPointer(), [&](std::size_t i, const itk::Point<double, 3> & world) {
    double nearest = std::numeric_limits<double>::max();
    for (std::size_t g = 0; g < centres.size(); ++g)
    {
      const double d = world.EuclideanDistanceTo(centres[g]);
      nearest = std::min(nearest, d);
      if (d < 1.5 && segmentation[i] == 1)
      {
        ++perGap[g];
      }
    }
    if (segmentation[i] == 1 && nearest < 1.5)
    {
      gapSum += image[i];
      ++gap;
    }
    else if (segmentation[i] == 1 && nearest > 7.0)
    {
      cartilageSum += image[i];
      ++cartilage;
    }
    else if (segmentation[i] == 0)
    {
      tissueSum += image[i];
      ++tissue;
    }
  });
  ASSERT_GT(gap, 10u);
  ASSERT_GT(cartilage, 1000u);
  const double gapMean = gapSum / gap, cartilageMean = cartilageSum / cartilage, tissueMean = tissueSum / tissue;
  std::cout << "cartilage phantom: " << CountLabel(phantom.segmentation.GetPointer(), 1)
            << " cartilage voxels; mean intensity in gaps " << gapMean << " (" << gap << " voxels: " << perGap[0]
            << ", " << perGap[1] << ", " << perGap[2] << "), cartilage " << cartilageMean << ", soft tissue "
            << tissueMean << std::endl;
  for (const std::size_t n : perGap)
  {
    EXPECT_GT(n, 5u);
  }
  EXPECT_LT(gapMean, 100.0);
  EXPECT_GT(cartilageMean, 150.0);
  EXPECT_NEAR(tissueMean, 40.0, 10.0);
  EXPECT_EQ(CountLabel(phantom.regions.GetPointer(), 2), 0u);

  // The gaps are in the image only: the ground truth equals the one without gaps.
  p.gaps = 0;
  const itk::SMSMPhantom solid = itk::MakeSMSMPhantom(p);
  EXPECT_TRUE(SameBuffer(solid.segmentation.GetPointer(), phantom.segmentation.GetPointer()));
  EXPECT_FALSE(SameBuffer(solid.image.GetPointer(), phantom.image.GetPointer()));
  // Everything within about +-35 mm of the origin of the canonical shape.
  EXPECT_EQ(itk::SMSMPhantomCanonicalLabel(p.kind, itk::Point<double, 3>(0.0)), 0);
}

TEST(SMSMPhantom, CanonicalShapes)
{
  // Sample the canonical shape densely: thin plates, thin horns, all within +-35 mm.
  const double step = 0.25;
  std::size_t  count = 0;
  double       extent = 0.0, radius = 0.0, ventricleRadius = 0.0;
  for (double z = -42.0; z <= 42.0; z += step)
    for (double y = -42.0; y <= 42.0; y += step)
      for (double x = -42.0; x <= 42.0; x += step)
      {
        itk::Point<double, 3> c;
        c[0] = x;
        c[1] = y;
        c[2] = z;
        if (itk::SMSMPhantomCanonicalLabel(itk::SMSMPhantomKind::Cartilage, c) == 1)
        {
          ++count;
          extent = std::max({ extent, std::abs(x), std::abs(y), std::abs(z) });
          radius = std::max(radius, std::sqrt(x * x + y * y + z * z));
        }
        if (itk::SMSMPhantomCanonicalLabel(itk::SMSMPhantomKind::Ventricle, c) != 0)
        {
          ventricleRadius = std::max(ventricleRadius, std::sqrt(x * x + y * y + z * z));
        }
      }
  const double volume = count * step * step * step;
  // Two plates 27 x 22 x 2.5 (less the notch), two rods of ~15 mm x 3.5 mm, two of ~8 mm x 3 mm.
  std::cout << "cartilage volume " << volume << " mm^3, extent " << extent << " mm, radius " << radius
            << " mm; ventricle radius " << ventricleRadius << " mm" << std::endl;
  // The generator skips voxels beyond these radii (34 and 40 mm).
  EXPECT_LE(radius, 34.0);
  EXPECT_LE(ventricleRadius, 40.0);
  EXPECT_GT(volume, 2700.0);
  EXPECT_LT(volume, 3800.0);
  EXPECT_LE(extent, 35.0);
  // Plate thickness: along the plate normal at mid-plate, the label is 1 over ~2.5 mm.
  const double s = 13.0, ux = std::sin(Pi / 4), uy = std::cos(Pi / 4);
  double       thickness = 0.0;
  for (double t = -5.0; t <= 5.0; t += 0.01)
  {
    itk::Point<double, 3> c;
    c[0] = s * ux + t * uy;
    c[1] = -18.0 + s * uy - t * ux;
    c[2] = 0.0;
    thickness += itk::SMSMPhantomCanonicalLabel(itk::SMSMPhantomKind::Cartilage, c) == 1 ? 0.01 : 0.0;
  }
  std::cout << "plate thickness " << thickness << " mm" << std::endl;
  EXPECT_NEAR(thickness, 2.5, 0.05);
}

TEST(SMSMPhantom, BadParametersThrow)
{
  const auto expectThrow = [](const char * what, const itk::SMSMPhantomParameters & p) {
    SCOPED_TRACE(what);
    EXPECT_THROW(itk::MakeSMSMPhantom(p), itk::ExceptionObject);
    try
    {
      itk::MakeSMSMPhantom(p);
    }
    catch (const itk::ExceptionObject & e)
    {
      std::cout << what << ": " << e.GetDescription() << std::endl;
    }
  };
  itk::SMSMPhantomParameters p = SmallVentricle();
  p.size = { { 8, 8, 8 } };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto         q = p;
  q.size[1] = 0;
  expectThrow("size 0", q);
  q = p;
  q.size[2] = 1025;
  expectThrow("size 1025", q);
  q = p;
  q.spacing[0] = 0.0;
  expectThrow("spacing 0", q);
  q = p;
  q.spacing[1] = -1.0;
  expectThrow("spacing -1", q);
  q = p;
  q.spacing[2] = nan;
  expectThrow("spacing NaN", q);
  q = p;
  q.scale = 0.0;
  expectThrow("scale 0", q);
  q = p;
  q.scale = nan;
  expectThrow("scale NaN", q);
  q = p;
  q.defectFraction = 1.0;
  expectThrow("defect 1", q);
  q = p;
  q.defectFraction = -0.1;
  expectThrow("defect -0.1", q);
  q = p;
  q.rotationAxis.Fill(0.0);
  expectThrow("zero axis", q);
  q = p;
  q.rotationDegrees = std::numeric_limits<double>::infinity();
  expectThrow("infinite angle", q);
  q = p;
  q.translation[1] = nan;
  expectThrow("translation NaN", q);
  q = p;
  q.deformation = -1.0;
  expectThrow("deformation -1", q);
  q = p;
  q.noise = nan;
  expectThrow("noise NaN", q);
  q = p;
  q.blurFWHM = nan;
  expectThrow("blur NaN", q);
  q = p;
  q.gaps = 33;
  expectThrow("33 gaps", q);
  q = p;
  q.gridDirection[0][0] = 2.0;
  expectThrow("non-orthonormal direction", q);
  EXPECT_NO_THROW(itk::MakeSMSMPhantom(p));
  q = p;
  q.size = { { 1, 1, 1 } };
  EXPECT_NO_THROW(itk::MakeSMSMPhantom(q));
}

TEST(SMSMPhantom, WriteAndReadBack)
{
  itk::SMSMPhantomParameters p = SmallCartilage();
  p.size = { { 24, 20, 16 } };
  p.spacing = { { 2.0, 2.5, 3.0 } };
  p.gaps = 2;
  const itk::SMSMPhantom phantom = itk::MakeSMSMPhantom(p);
  const std::string      dir = TemporaryDirectory("write") + "/nested";
  itk::WriteSMSMPhantom(phantom, dir);
  for (const char * name : { "image.nii.gz", "segmentation.nii.gz", "regions.nii.gz" })
  {
    auto reader = itk::ImageFileReader<itk::SMSMPhantomImageType>::New();
    reader->SetFileName(dir + "/" + name);
    reader->Update();
    const auto * image = reader->GetOutput();
    EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[0], 24u);
    EXPECT_EQ(image->GetLargestPossibleRegion().GetSize()[2], 16u);
    EXPECT_NEAR(image->GetSpacing()[1], 2.5, 1e-6);
    EXPECT_NEAR(image->GetOrigin()[0], phantom.image->GetOrigin()[0], 1e-4);
  }
  std::ifstream      json(dir + "/parameters.json");
  std::ostringstream text;
  text << json.rdbuf();
  std::cout << text.str().substr(0, 200) << "..." << std::endl;
  EXPECT_NE(text.str().find("\"kind\": \"cartilage\""), std::string::npos);
  EXPECT_NE(text.str().find("\"right_upper_horn_tip\""), std::string::npos);
  EXPECT_NE(text.str().find("\"gap_centres_mm\""), std::string::npos);
  itksys::SystemTools::RemoveADirectory(TemporaryDirectory("write"));
  EXPECT_THROW(itk::WriteSMSMPhantom(itk::SMSMPhantom(), dir), itk::ExceptionObject);
}
