/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMSensorThinning_h
#define itkSMSMSensorThinning_h

#include "itkImageBase.h"
#include "itkMultiThreaderBase.h"
#include "itkPoint.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace itk
{

/** The point work of SensorCentroidThinningFilter, which does not depend on the pixel types: seeding the
 * region's voxel runs, the greedy thinning and the restricted centroidal Voronoi iterations, and the robust
 * intensity spread. See SensorCentroidThinningFilter for the method.
 *
 * \ingroup StableMassSpringModels */
namespace SMSMSensorThinning
{
using PointType = Point<double, 3>;

/** A run of region voxels along the first grid axis: voxels x0..x1 of one row. */
struct Run
{
  std::int64_t x0;
  std::int64_t x1;
};

/** The region voxels of an image as runs, row by row (row = y + ny * z, buffered-region indices). */
struct RegionRuns
{
  std::vector<Run>         runs;
  std::vector<std::size_t> rowStart; // the runs of row r are runs[rowStart[r]] .. runs[rowStart[r + 1] - 1]
  std::size_t              voxels{ 0 };
};

/** Block seeding plus one seed for every seedless 26-connected component of the runs, positions in mm on the
 * grid of `grid`. Throws, naming regionLabel and the seed spacing to use, when more than maximumNumberOfSeeds
 * seeds would be made. */
std::vector<PointType>
Seed(const RegionRuns &   runs,
     const ImageBase<3> & grid,
     double               seedSpacing,
     std::size_t          maximumNumberOfSeeds,
     const std::string &  regionLabel);

/** Moves p into the region: true with `result` = p when p's voxel is in the region, else true with the centre
 * of the nearest region voxel within two radii, else false. Called from several threads at once. */
using ToRegion = std::function<bool(const PointType & p, PointType & result)>;

struct Parameters
{
  double       radius;
  double       mergeDistance;
  double       tolerance;
  unsigned int maximumNumberOfIterations;
};

struct Result
{
  std::vector<PointType> sensors; // in the region, sorted lexicographically, no duplicates
  std::size_t            initialSensors{ 0 };
  unsigned int           iterations{ 0 };
  bool                   converged{ false };
};

/** The greedy thinning of the seeds and the iterations (see SensorCentroidThinningFilter); `iterationDone`
 * is called after every iteration's assignment, with the iterations done so far (it may throw to abort). */
Result
Thin(const std::vector<PointType> &            seeds,
     const Parameters &                        parameters,
     const ToRegion &                          toRegion,
     MultiThreaderBase *                       threader,
     const std::function<void(unsigned int)> & iterationDone);

/** Median of values (the mean of the two middle ones for an even count; 0 when empty); reorders the values. */
double
Median(std::vector<double> & values);

/** The automatic intensity tolerance of a sample of finite intensities (not empty): 1.4826 x the median
 * absolute deviation, the standard deviation when that is 0, at least 1e-3 x max(1, |median|). */
double
RobustSpread(const std::vector<double> & values);

} // namespace SMSMSensorThinning
} // namespace itk

#endif
