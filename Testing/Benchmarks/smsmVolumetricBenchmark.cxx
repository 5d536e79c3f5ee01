/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Timing of the volumetric submodel generation (SensorCentroidThinningFilter + DelaunaySpringFilter) on
// growing regions: an ellipsoidal shell on 64^3, 128^3, 256^3 grids and a solid ellipsoid on 512^3 (1 mm
// voxels), and the ventricle phantom's wall and blood pool at 128^3. Prints one table row per case; the
// time per region voxel should stay about constant (linear cost). Not a test: run it by hand.
//
//   smsmVolumetricBenchmark [--quick] [--radius MM]     (--quick skips the 512^3 case)

#include "itkDelaunaySpringFilter.h"
#include "itkMultiThreaderBase.h"
#include "itkSensorCentroidThinningFilter.h"

#include "smsmTestShapes.h"

#if __has_include("itkSMSMPhantom.h")
#  include "itkSMSMPhantom.h"
#  define SMSM_BENCHMARK_HAVE_PHANTOM 1
#endif

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace
{
using namespace smsmTest;
using ThinningFilterType = itk::SensorCentroidThinningFilter<LabelImageType, FloatImageType>;
using SpringFilterType = itk::DelaunaySpringFilter<LabelImageType>;

double
Seconds(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::size_t
CountLabel(const LabelImageType * image, unsigned char label)
{
  std::size_t           count = 0;
  const unsigned char * buffer = image->GetBufferPointer();
  const std::size_t     n = image->GetBufferedRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    count += buffer[i] == label;
  }
  return count;
}

/** Runs both filters on one region and prints a table row; returns the total time (s). */
double
Run(const std::string & name, const LabelImageType * image, unsigned char label, double radius)
{
  const std::size_t voxels = CountLabel(image, label);
  auto              thinning = ThinningFilterType::New();
  thinning->SetInput(image);
  thinning->SetRegionLabel(label);
  thinning->SetNeighbourhoodRadius(radius);
  auto start = std::chrono::steady_clock::now();
  thinning->Update();
  const double thinningTime = Seconds(start);

  auto springs = SpringFilterType::New();
  springs->SetInput(thinning->GetOutput());
  springs->SetRegionImage(image);
  start = std::chrono::steady_clock::now();
  springs->Update();
  const double springTime = Seconds(start);
  const auto * model = springs->GetOutput();
  std::printf("%-26s %11zu %9lu %8lu %5u %8zu %9zu %10.3f %10.3f %10.1f\n",
              name.c_str(),
              voxels,
              static_cast<unsigned long>(thinning->GetNumberOfSeeds()),
              static_cast<unsigned long>(thinning->GetNumberOfInitialSensors()),
              thinning->GetNumberOfIterations(),
              model->GetNumberOfMasses(),
              model->GetNumberOfSprings(),
              thinningTime,
              springTime,
              1e9 * (thinningTime + springTime) / static_cast<double>(voxels));
  std::fflush(stdout);
  return thinningTime + springTime;
}

LabelImageType::Pointer
Ellipsoid(unsigned int n, bool shell)
{
  const double size = static_cast<double>(n);
  auto         image = MakeImageAround<LabelImageType>(
    MakePoint(0, 0, 0), { 0.5 * (size - 1.0), 0.5 * (size - 1.0), 0.5 * (size - 1.0) }, { 1.0, 1.0, 1.0 });
  const std::array<double, 3> axes{ 0.45 * size, 0.38 * size, 0.32 * size };
  const double                thickness = size / 8.0;
  Voxelise(image, [&](const PointType & p) {
    return (shell ? InEllipsoidShell(p, MakePoint(0, 0, 0), axes, thickness) : InEllipsoid(p, MakePoint(0, 0, 0), axes))
             ? 1
             : 0;
  });
  return image;
}
} // namespace

int
main(int argc, char * argv[])
{
  bool   quick = false;
  double radius = 10.0;
  for (int i = 1; i < argc; ++i)
  {
    if (std::strcmp(argv[i], "--quick") == 0)
    {
      quick = true;
    }
    else if (std::strcmp(argv[i], "--radius") == 0 && i + 1 < argc)
    {
      radius = std::atof(argv[++i]);
    }
    else
    {
      std::fprintf(stderr, "usage: %s [--quick] [--radius MM]\n", argv[0]);
      return 2;
    }
  }
  try
  {
    std::printf("Volumetric submodels, radius %.1f mm, %u threads\n",
                radius,
                itk::MultiThreaderBase::GetGlobalDefaultNumberOfThreads());
    std::printf("%-26s %11s %9s %8s %5s %8s %9s %10s %10s %10s\n",
                "region",
                "voxels",
                "seeds",
                "initial",
                "iter",
                "sensors",
                "springs",
                "thin (s)",
                "links (s)",
                "ns/voxel");
    for (const unsigned int n : { 64u, 128u, 256u })
    {
      Run("ellipsoid shell " + std::to_string(n) + "^3", Ellipsoid(n, true), 1, radius);
    }
    if (!quick)
    {
      Run("solid ellipsoid 512^3", Ellipsoid(512, false), 1, radius);
    }
#ifdef SMSM_BENCHMARK_HAVE_PHANTOM
    itk::SMSMPhantomParameters parameters;
    const auto                 phantom = itk::MakeSMSMPhantom(parameters);
    for (const double r : { 8.0, radius })
    {
      const std::string suffix = " r=" + std::to_string(static_cast<int>(r));
      const double      wall = Run("phantom wall 128^3" + suffix, phantom.regions, 1, r);
      const double      pool = Run("phantom pool 128^3" + suffix, phantom.regions, 2, r);
      std::printf("phantom wall + blood pool, radius %.0f mm: %.3f s (target < 0.05 s)\n", r, wall + pool);
    }
#endif
  }
  catch (const itk::ExceptionObject & e)
  {
    std::fprintf(stderr, "smsmVolumetricBenchmark: %s\n", e.GetDescription());
    return 1;
  }
  return 0;
}
