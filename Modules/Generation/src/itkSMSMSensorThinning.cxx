/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMSensorThinning.h"

#include "detail/itkSMSMUnionFind.h"

#include "detail/itkSMSMPointLocator.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <numeric>
#include <sstream>

namespace itk
{
namespace SMSMSensorThinning
{
namespace
{
/** The region voxel of a block or component chosen as its seed: the one nearest (squared mm) to its centre. */
struct Candidate
{
  double       d2{ 0.0 };
  std::int64_t x{ -1 };
  std::int64_t y{ 0 };
  std::int64_t z{ 0 };
  std::size_t  run{ 0 };
};

/** The voxel of the run nearest to the centre cx along x (a half rounds up). */
std::int64_t
NearestInRun(const Run & run, double cx)
{
  return std::min(run.x1, std::max(run.x0, static_cast<std::int64_t>(std::ceil(cx - 0.5))));
}

/** Unites the runs that touch (26-connectivity); the root of a component is its first run. */
std::vector<std::size_t>
ConnectRuns(const RegionRuns & regionRuns, std::int64_t ny, std::int64_t nz)
{
  const std::vector<Run> &         runs = regionRuns.runs;
  const std::vector<std::size_t> & rowStart = regionRuns.rowStart;
  SMSMUnionFind                    components(runs.size());
  for (std::int64_t z = 0; z < nz; ++z)
  {
    for (std::int64_t y = 0; y < ny; ++y)
    {
      const auto row = static_cast<std::size_t>(y + ny * z);
      // Neighbouring rows scanned before this one: (y-1, z) and (y-1..y+1, z-1).
      const std::int64_t neighbours[4][2] = { { y - 1, z }, { y - 1, z - 1 }, { y, z - 1 }, { y + 1, z - 1 } };
      for (const auto & nb : neighbours)
      {
        if (nb[0] < 0 || nb[0] >= ny || nb[1] < 0)
        {
          continue;
        }
        const auto  other = static_cast<std::size_t>(nb[0] + ny * nb[1]);
        std::size_t i = rowStart[row];
        std::size_t j = rowStart[other];
        while (i < rowStart[row + 1] && j < rowStart[other + 1])
        {
          if (runs[i].x0 <= runs[j].x1 + 1 && runs[j].x0 <= runs[i].x1 + 1)
          {
            components.Unite(i, j);
          }
          runs[i].x1 < runs[j].x1 ? ++i : ++j;
        }
      }
    }
  }
  std::vector<std::size_t> root(runs.size());
  for (std::size_t r = 0; r < runs.size(); ++r)
  {
    root[r] = components.Find(r);
  }
  return root;
}

/** The seed of every component without one: its voxel nearest to its centroid (voxel units), in the order of
 * the components' first runs. */
std::vector<Candidate>
SeedUnseededComponents(const RegionRuns &             regionRuns,
                       const std::vector<Candidate> & seeds,
                       std::int64_t                   ny,
                       std::int64_t                   nz,
                       const double                   spacing[3])
{
  const std::vector<Run> &       runs = regionRuns.runs;
  const std::vector<std::size_t> root = ConnectRuns(regionRuns, ny, nz);
  std::vector<char>              seeded(runs.size(), 0);
  for (const Candidate & seed : seeds)
  {
    seeded[root[seed.run]] = 1;
  }
  struct Component
  {
    double    sum[3]{ 0.0, 0.0, 0.0 };
    double    count{ 0.0 };
    Candidate best;
  };
  std::map<std::size_t, Component> unseeded;
  std::vector<std::size_t>         rowOfRun(runs.size());
  for (std::size_t row = 0; row + 1 < regionRuns.rowStart.size(); ++row)
  {
    for (std::size_t r = regionRuns.rowStart[row]; r < regionRuns.rowStart[row + 1]; ++r)
    {
      rowOfRun[r] = row;
      if (seeded[root[r]])
      {
        continue;
      }
      Component &  c = unseeded[root[r]];
      const double length = static_cast<double>(runs[r].x1 - runs[r].x0 + 1);
      c.sum[0] += 0.5 * static_cast<double>(runs[r].x0 + runs[r].x1) * length;
      c.sum[1] += static_cast<double>(row % static_cast<std::size_t>(ny)) * length;
      c.sum[2] += static_cast<double>(row / static_cast<std::size_t>(ny)) * length;
      c.count += length;
    }
  }
  for (std::size_t r = 0; r < runs.size() && !unseeded.empty(); ++r)
  {
    const auto it = unseeded.find(root[r]);
    if (it == unseeded.end())
    {
      continue;
    }
    Component &        c = it->second;
    const double       cx = c.sum[0] / c.count;
    const double       cy = c.sum[1] / c.count;
    const double       cz = c.sum[2] / c.count;
    const auto         y = static_cast<std::int64_t>(rowOfRun[r] % static_cast<std::size_t>(ny));
    const auto         z = static_cast<std::int64_t>(rowOfRun[r] / static_cast<std::size_t>(ny));
    const std::int64_t x = NearestInRun(runs[r], cx);
    const double       dx = (x - cx) * spacing[0];
    const double       dy = (y - cy) * spacing[1];
    const double       dz = (z - cz) * spacing[2];
    const double       d2 = dx * dx + dy * dy + dz * dz;
    if (c.best.x < 0 || d2 < c.best.d2)
    {
      c.best = Candidate{ d2, x, y, z, r };
    }
  }
  std::vector<Candidate> result;
  for (const auto & entry : unseeded)
  {
    result.push_back(entry.second.best);
  }
  return result;
}

std::string
ToText(double value)
{
  std::ostringstream os;
  os << std::setprecision(10) << value;
  return os.str();
}
} // namespace

std::vector<PointType>
Seed(const RegionRuns &   regionRuns,
     const ImageBase<3> & grid,
     double               seedSpacing,
     std::size_t          maximumNumberOfSeeds,
     const std::string &  regionLabel)
{
  const std::vector<Run> &         runs = regionRuns.runs;
  const std::vector<std::size_t> & rowStart = regionRuns.rowStart;
  const auto                       region = grid.GetBufferedRegion();
  const double                     spacing[3] = { grid.GetSpacing()[0], grid.GetSpacing()[1], grid.GetSpacing()[2] };
  std::int64_t                     n[3];
  std::int64_t                     stride[3];
  std::int64_t                     blocks[3];
  double                           blockVoxels = 1.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    n[d] = static_cast<std::int64_t>(region.GetSize(d));
    stride[d] = std::min(n[d], std::max<std::int64_t>(1, std::llround(seedSpacing / spacing[d])));
    blocks[d] = (n[d] + stride[d] - 1) / stride[d];
    blockVoxels *= static_cast<double>(stride[d]);
  }
  const auto regionVoxels = static_cast<double>(regionRuns.voxels);
  const auto refuse = [&](double atLeast) {
    const double volume = regionVoxels * spacing[0] * spacing[1] * spacing[2];
    const double suggestion = 1.25 * std::cbrt(volume / static_cast<double>(maximumNumberOfSeeds));
    itkGenericExceptionMacro("Seeding region label "
                             << regionLabel << " with a seed spacing of " << seedSpacing << " mm (blocks of "
                             << stride[0] << "x" << stride[1] << "x" << stride[2] << " voxels) makes at least "
                             << atLeast << " seeds, more than MaximumNumberOfSeeds = " << maximumNumberOfSeeds
                             << ". Use SetSeedSpacing(" << ToText(suggestion) << ") or larger (mm), a larger "
                             << "NeighbourhoodRadius, or raise MaximumNumberOfSeeds (about 100 MB per million seeds).");
  };
  // Every block holds at most blockVoxels region voxels: a lower bound of the seed count.
  if (regionVoxels / blockVoxels > static_cast<double>(maximumNumberOfSeeds))
  {
    refuse(std::ceil(regionVoxels / blockVoxels));
  }
  std::vector<Candidate> chosen;
  std::vector<Candidate> best(static_cast<std::size_t>(blocks[0]));
  const auto             blockCentre = [&](unsigned int d, std::int64_t b) {
    const std::int64_t first = b * stride[d];
    return static_cast<double>(first) + 0.5 * static_cast<double>(std::min(stride[d], n[d] - first) - 1);
  };
  // Block by block, the region voxel nearest to the block centre.
  for (std::int64_t bz = 0; bz < blocks[2]; ++bz)
  {
    const double cz = blockCentre(2, bz);
    for (std::int64_t by = 0; by < blocks[1]; ++by)
    {
      const double cy = blockCentre(1, by);
      for (std::int64_t z = bz * stride[2]; z < std::min(n[2], (bz + 1) * stride[2]); ++z)
      {
        for (std::int64_t y = by * stride[1]; y < std::min(n[1], (by + 1) * stride[1]); ++y)
        {
          const auto   row = static_cast<std::size_t>(y + n[1] * z);
          const double dyz =
            ((y - cy) * spacing[1]) * ((y - cy) * spacing[1]) + ((z - cz) * spacing[2]) * ((z - cz) * spacing[2]);
          for (std::size_t r = rowStart[row]; r < rowStart[row + 1]; ++r)
          {
            for (std::int64_t bx = runs[r].x0 / stride[0]; bx <= runs[r].x1 / stride[0]; ++bx)
            {
              const Run          part{ std::max(runs[r].x0, bx * stride[0]),
                              std::min(runs[r].x1, bx * stride[0] + stride[0] - 1) };
              const double       cx = blockCentre(0, bx);
              const std::int64_t x = NearestInRun(part, cx);
              const double       dx = (x - cx) * spacing[0];
              const Candidate    candidate{ dx * dx + dyz, x, y, z, r };
              Candidate &        c = best[static_cast<std::size_t>(bx)];
              if (c.x < 0 || candidate.d2 < c.d2)
              {
                c = candidate;
              }
            }
          }
        }
      }
      for (Candidate & c : best)
      {
        if (c.x >= 0)
        {
          if (chosen.size() >= maximumNumberOfSeeds)
          {
            refuse(static_cast<double>(chosen.size() + 1));
          }
          chosen.push_back(c);
          c = Candidate{};
        }
      }
    }
  }
  for (const Candidate & c : SeedUnseededComponents(regionRuns, chosen, n[1], n[2], spacing))
  {
    if (chosen.size() >= maximumNumberOfSeeds)
    {
      refuse(static_cast<double>(chosen.size() + 1));
    }
    chosen.push_back(c);
  }
  std::vector<PointType> seeds(chosen.size());
  for (std::size_t i = 0; i < chosen.size(); ++i)
  {
    ImageBase<3>::IndexType index;
    index[0] = region.GetIndex(0) + chosen[i].x;
    index[1] = region.GetIndex(1) + chosen[i].y;
    index[2] = region.GetIndex(2) + chosen[i].z;
    grid.TransformIndexToPhysicalPoint(index, seeds[i]);
  }
  return seeds;
}

namespace
{
/** Calls visit(index, squared distance) for every point of the locator within the radius of p: the locator
 * is searched a hair wider so that rounding cannot hide a point at the radius. */
void
ForEachWithin(const SMSMPointLocator &                                         locator,
              const PointType &                                                p,
              double                                                           radius,
              const std::function<void(SMSMPointLocator::IndexType, double)> & visit)
{
  const double radius2 = radius * radius;
  locator.ForEachWithinRadius(p, radius * (1.0 + 1e-9), [&](SMSMPointLocator::IndexType j, double d2) {
    if (d2 <= radius2)
    {
      visit(j, d2);
    }
  });
}

/** Greedy thinning in seed order: a seed not covered and farther than the radius from every sensor added so
 * far in this pass becomes a sensor. Returns the number of sensors added. */
std::size_t
AddSensorsAtUncoveredSeeds(const std::vector<PointType> & seeds,
                           const SMSMPointLocator &       seedLocator,
                           double                         radius,
                           std::vector<char>              covered,
                           std::vector<PointType> &       sensors)
{
  const std::size_t first = sensors.size();
  for (std::size_t s = 0; s < seeds.size(); ++s)
  {
    if (!covered[s])
    {
      sensors.push_back(seeds[s]);
      ForEachWithin(seedLocator, seeds[s], radius, [&](SMSMPointLocator::IndexType t, double) { covered[t] = 1; });
    }
  }
  return sensors.size() - first;
}

/** Every seed's nearest sensor within the radius (ties to the lowest index), or InvalidIndex. */
std::vector<SMSMPointLocator::IndexType>
AssignSeeds(const std::vector<PointType> & seeds,
            const std::vector<PointType> & sensors,
            double                         radius,
            MultiThreaderBase *            threader)
{
  SMSMPointLocator locator;
  locator.Build(sensors, radius);
  std::vector<SMSMPointLocator::IndexType> owner(seeds.size(), SMSMPointLocator::InvalidIndex);
  threader->ParallelizeArray(
    0,
    seeds.size(),
    [&](SizeValueType s) {
      double bestD2 = std::numeric_limits<double>::infinity();
      ForEachWithin(locator, seeds[s], radius, [&](SMSMPointLocator::IndexType j, double d2) {
        if (d2 < bestD2 || (d2 == bestD2 && j < owner[s]))
        {
          bestD2 = d2;
          owner[s] = j;
        }
      });
    },
    nullptr);
  return owner;
}

/** Every sensor with seeds moves to their centroid (summed in seed order), moved into the region; `moved`
 * gets the length of every move. */
std::vector<PointType>
MoveToCentroids(const std::vector<PointType> &                   seeds,
                const std::vector<SMSMPointLocator::IndexType> & owner,
                const std::vector<PointType> &                   sensors,
                const ToRegion &                                 toRegion,
                MultiThreaderBase *                              threader,
                std::vector<double> &                            moved)
{
  const std::size_t   n = sensors.size();
  std::vector<double> sums(3 * n, 0.0);
  std::vector<double> counts(n, 0.0);
  for (std::size_t s = 0; s < seeds.size(); ++s)
  {
    const SMSMPointLocator::IndexType o = owner[s];
    sums[3 * o] += seeds[s][0];
    sums[3 * o + 1] += seeds[s][1];
    sums[3 * o + 2] += seeds[s][2];
    counts[o] += 1.0;
  }
  std::vector<PointType> next(sensors);
  moved.assign(n, 0.0);
  threader->ParallelizeArray(
    0,
    n,
    [&](SizeValueType i) {
      if (!(counts[i] > 0.0))
      {
        return;
      }
      PointType centroid;
      for (unsigned int d = 0; d < 3; ++d)
      {
        centroid[d] = sums[3 * i + d] / counts[i];
      }
      // The centroid of a cell of a thin curved wall may lie off the wall: back to the nearest region voxel.
      PointType inRegion;
      next[i] = toRegion(centroid, inRegion) ? inRegion : sensors[i];
      moved[i] = next[i].EuclideanDistanceTo(sensors[i]);
    },
    nullptr);
  return next;
}

/** Merges points closer than mergeDistance, in index order, to their mean: point i (not merged yet) takes every
 * later point not merged yet, summed in the locator's visiting order. Returns the number of points merged. */
std::size_t
Merge(const std::vector<PointType> & points, double mergeDistance, std::vector<PointType> & merged)
{
  SMSMPointLocator locator;
  locator.Build(points, mergeDistance);
  std::vector<char> taken(points.size(), 0);
  std::size_t       merges = 0;
  const double      mergeDistance2 = mergeDistance * mergeDistance;
  merged.clear();
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    if (taken[i])
    {
      continue;
    }
    double sum[3] = { points[i][0], points[i][1], points[i][2] };
    double total = 1.0;
    locator.ForEachWithinRadius(points[i], mergeDistance, [&](SMSMPointLocator::IndexType j, double d2) {
      if (j > i && !taken[j] && d2 < mergeDistance2)
      {
        taken[j] = 1;
        for (unsigned int d = 0; d < 3; ++d)
        {
          sum[d] += points[j][d];
        }
        total += 1.0;
        ++merges;
      }
    });
    PointType p;
    for (unsigned int d = 0; d < 3; ++d)
    {
      p[d] = sum[d] / total;
    }
    merged.push_back(p);
  }
  return merges;
}

/** Every sensor into the region, sorted lexicographically, without duplicates. */
void
FinishSensors(const ToRegion & toRegion, std::vector<PointType> & sensors)
{
  for (PointType & p : sensors)
  {
    PointType inRegion;
    if (toRegion(p, inRegion))
    {
      p = inRegion;
    }
  }
  std::sort(sensors.begin(), sensors.end(), [](const PointType & a, const PointType & b) {
    return std::lexicographical_compare(a.Begin(), a.End(), b.Begin(), b.End());
  });
  sensors.erase(std::unique(sensors.begin(), sensors.end()), sensors.end());
}
} // namespace

Result
Thin(const std::vector<PointType> &            seeds,
     const Parameters &                        parameters,
     const ToRegion &                          toRegion,
     MultiThreaderBase *                       threader,
     const std::function<void(unsigned int)> & iterationDone)
{
  const double     radius = parameters.radius;
  SMSMPointLocator seedLocator;
  seedLocator.Build(seeds, radius);
  Result                 result;
  std::vector<PointType> sensors;
  result.initialSensors =
    AddSensorsAtUncoveredSeeds(seeds, seedLocator, radius, std::vector<char>(seeds.size(), 0), sensors);
  // Lloyd iterations restricted to the neighbourhood: every seed belongs to its nearest sensor within the
  // radius; every sensor moves to the centroid of its seeds.
  for (unsigned int iteration = 0; iteration < parameters.maximumNumberOfIterations; ++iteration)
  {
    const std::vector<SMSMPointLocator::IndexType> owner = AssignSeeds(seeds, sensors, radius, threader);
    result.iterations = iteration + 1;
    iterationDone(result.iterations);

    // Seeds that no sensor covers (after sensors moved apart) get new sensors; then reassign.
    std::vector<char> covered(seeds.size());
    for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      covered[s] = owner[s] != SMSMPointLocator::InvalidIndex;
    }
    if (std::find(covered.begin(), covered.end(), 0) != covered.end())
    {
      AddSensorsAtUncoveredSeeds(seeds, seedLocator, radius, covered, sensors);
      continue;
    }
    std::vector<double>          moved;
    const std::vector<PointType> next = MoveToCentroids(seeds, owner, sensors, toRegion, threader, moved);
    const std::size_t            merges = Merge(next, parameters.mergeDistance, sensors);
    // Converged when the sensors move little on the whole (root mean square): the largest move alone would
    // wait for a few sensors creeping along a flat direction of the energy.
    double squaredMoves = 0.0;
    for (const double m : moved)
    {
      squaredMoves += m * m;
    }
    const double rms = moved.empty() ? 0.0 : std::sqrt(squaredMoves / static_cast<double>(moved.size()));
    if (merges == 0 && rms <= parameters.tolerance)
    {
      result.converged = true;
      break;
    }
  }
  FinishSensors(toRegion, sensors);
  result.sensors = std::move(sensors);
  return result;
}

double
Median(std::vector<double> & values)
{
  if (values.empty())
  {
    return 0.0;
  }
  const std::size_t half = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + half, values.end());
  const double upper = values[half];
  if (values.size() % 2 == 1)
  {
    return upper;
  }
  const double lower = *std::max_element(values.begin(), values.begin() + half);
  return 0.5 * (lower + upper);
}

double
RobustSpread(const std::vector<double> & values)
{
  std::vector<double> work(values);
  const double        median = Median(work);
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    work[i] = std::abs(values[i] - median);
  }
  double tolerance = 1.4826 * Median(work);
  if (!(tolerance > 0.0))
  {
    double mean = 0.0;
    for (const double v : values)
    {
      mean += v;
    }
    mean /= static_cast<double>(values.size());
    double variance = 0.0;
    for (const double v : values)
    {
      variance += (v - mean) * (v - mean);
    }
    variance /= static_cast<double>(values.size());
    tolerance = std::sqrt(variance);
  }
  return std::max(tolerance, 1e-3 * std::max(1.0, std::abs(median)));
}

} // namespace SMSMSensorThinning
} // namespace itk
