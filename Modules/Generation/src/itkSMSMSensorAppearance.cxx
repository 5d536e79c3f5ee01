/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSensorAppearance.h"

#include "detail/itkSMSMImageFeatures.h"

#include <algorithm>
#include <cmath>

namespace itk
{

namespace
{
using Model = StableMassSpringModel;

double
VoxelSize(const SMSMImageBlock & block)
{
  return std::cbrt(block.spacing[0] * block.spacing[1] * block.spacing[2]);
}

/** The profile of every contour sensor, for every level. */
void
LearnProfiles(Model &                          model,
              const SMSMImageBlock &           image,
              SMSMImageFeatures &              features,
              const SMSMAppearanceParameters & parameters,
              double                           sigma,
              double                           step,
              double                           intensityScale,
              MultiThreaderBase *              threader)
{
  const int                            m = static_cast<int>(parameters.halfLength);
  const unsigned int                   width = 2 * parameters.halfLength + 2;
  const std::vector<Model::VectorType> faceNormals = model.ComputeVertexNormals();
  std::vector<Model::Mass> &           masses = model.GetMasses();
  std::vector<std::vector<float>>      profiles(masses.size());
  std::vector<std::uint8_t>            complete(masses.size(), 1);
  for (unsigned int level = 0; level < parameters.levels; ++level)
  {
    const double factor = static_cast<double>(1u << level);
    const double h = step * factor;
    if (level > 0) // level 0: the caller's features, smoothed with sigma
    {
      features.Compute(image, sigma * factor, threader, false);
    }
    for (std::size_t i = 0; i < masses.size(); ++i)
    {
      const Model::Mass & mass = masses[i];
      if (mass.sensorKind != Model::SensorKind::Contour || !complete[i])
      {
        continue;
      }
      Model::VectorType n = faceNormals[i].GetNorm() > 0.0 ? faceNormals[i] : mass.normal;
      const double      norm = n.GetNorm();
      if (!(norm > 0.0))
      {
        complete[i] = 0;
        continue;
      }
      n /= norm;
      std::vector<double> intensity(static_cast<std::size_t>(2 * m + 2));
      for (int k = -m - 1; k <= m && complete[i]; ++k)
      {
        const double t = (k + 0.5) * h;
        double &     value = intensity[static_cast<std::size_t>(k + m + 1)];
        // A sample outside the image, or near a non-finite voxel (smoothing spreads it), gives no profile.
        complete[i] =
          features.SampleIntensity(
            SMSMVector3{ mass.position[0] + t * n[0], mass.position[1] + t * n[1], mass.position[2] + t * n[2] },
            value) &&
          std::isfinite(value);
      }
      if (!complete[i])
      {
        continue;
      }
      std::vector<double> derivative(static_cast<std::size_t>(2 * m + 1));
      double              strength = 0.0;
      for (std::size_t k = 0; k < derivative.size(); ++k)
      {
        derivative[k] = intensity[k + 1] - intensity[k];
        strength += std::abs(derivative[k]);
      }
      const bool edge = strength > parameters.minimumEdgeFraction * intensityScale && strength > 0.0;
      for (double d : derivative)
      {
        profiles[i].push_back(edge ? static_cast<float>(d / strength) : 0.0f);
      }
      profiles[i].push_back(edge ? static_cast<float>(strength) : 0.0f);
    }
  }
  for (std::size_t i = 0; i < masses.size(); ++i)
  {
    masses[i].profile.clear();
    if (complete[i] && profiles[i].size() == std::size_t{ width } * parameters.levels)
    {
      masses[i].profile = std::move(profiles[i]);
    }
  }
}

/** Local targets and tolerances of the intensity sensors, from the smoothed sample in their own region. */
void
LearnLocalTargets(Model &                   model,
                  const SMSMImageBlock &    image,
                  const SMSMImageFeatures & features,
                  const SMSMImageBlock &    regions)
{
  const std::size_t        n = model.GetNumberOfMasses();
  std::vector<double>      lengthSum(n, 0.0);
  std::vector<std::size_t> springCount(n, 0);
  for (const Model::Spring & spring : model.GetSprings())
  {
    lengthSum[spring.first] += spring.restLength;
    lengthSum[spring.second] += spring.restLength;
    ++springCount[spring.first];
    ++springCount[spring.second];
  }
  const double        minimumRadius = 2.0 * std::max({ image.spacing[0], image.spacing[1], image.spacing[2] });
  const auto &        size = image.size;
  const auto &        M = image.physicalToIndex;
  std::vector<double> values;
  for (std::size_t i = 0; i < n; ++i)
  {
    Model::Mass & mass = model.GetMasses()[i];
    if (mass.sensorKind != Model::SensorKind::Intensity)
    {
      continue;
    }
    const int    label = model.GetGroup(mass.group).sourceLabel;
    const double radius =
      std::max(minimumRadius, springCount[i] > 0 ? 0.5 * lengthSum[i] / static_cast<double>(springCount[i]) : 0.0);
    const double d[3] = { mass.position[0] - image.origin[0],
                          mass.position[1] - image.origin[1],
                          mass.position[2] - image.origin[2] };
    double       q[3];
    long         low[3];
    long         high[3];
    for (unsigned int a = 0; a < 3; ++a)
    {
      q[a] = M[3 * a] * d[0] + M[3 * a + 1] * d[1] + M[3 * a + 2] * d[2];
      low[a] = std::max(0L, static_cast<long>(std::floor(q[a] - radius / image.spacing[a])));
      high[a] =
        std::min(static_cast<long>(size[a]) - 1, static_cast<long>(std::ceil(q[a] + radius / image.spacing[a])));
    }
    values.clear();
    for (long z = low[2]; z <= high[2]; ++z)
    {
      for (long y = low[1]; y <= high[1]; ++y)
      {
        for (long x = low[0]; x <= high[0]; ++x)
        {
          // The direction is orthonormal, so the distance in index space scaled by the spacing is physical.
          const double      e[3] = { (x - q[0]) * image.spacing[0],
                                     (y - q[1]) * image.spacing[1],
                                     (z - q[2]) * image.spacing[2] };
          const std::size_t v = static_cast<std::size_t>(x) +
                                size[0] * (static_cast<std::size_t>(y) + size[1] * static_cast<std::size_t>(z));
          double value;
          if (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] <= radius * radius &&
              static_cast<int>(regions.values[v]) == label &&
              features.SampleIntensityAtIndex(SMSMVector3{ double(x), double(y), double(z) }, value) &&
              std::isfinite(value))
          {
            values.push_back(value);
          }
        }
      }
    }
    if (values.size() < 8)
    {
      continue;
    }
    const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), middle, values.end());
    const double median = *middle;
    for (double & v : values)
    {
      v = std::abs(v - median);
    }
    std::nth_element(values.begin(), middle, values.end());
    const double spread = 1.4826 * *middle;
    mass.targetIntensity = median;
    mass.intensityTolerance = std::max(spread, 0.5 * mass.intensityTolerance);
  }
}
} // namespace

double
SMSMAppearanceMargin(const SMSMAppearanceParameters & parameters, double voxelSize)
{
  const double coarsest = static_cast<double>(1u << (std::max(1u, parameters.levels) - 1));
  const double step = parameters.step > 0.0 ? parameters.step : voxelSize;
  const double sigma = parameters.sigma > 0.0 ? parameters.sigma : voxelSize;
  // The profile's reach at the coarsest level and its smoothing, and at least 10 mm so that the intensity scale
  // is measured on about the neighbourhood that the segmentation sees.
  return std::max(10.0, coarsest * ((parameters.halfLength + 2) * step + 4.0 * sigma));
}

void
SMSMLearnSensorAppearance(Model &                          model,
                          const SMSMImageBlock &           image,
                          const SMSMImageBlock &           regions,
                          const SMSMAppearanceParameters & parameters,
                          MultiThreaderBase *              threader)
{
  if (image.IsEmpty() || regions.values.size() != image.values.size() || regions.size != image.size)
  {
    itkGenericExceptionMacro("SMSMLearnSensorAppearance: the sample image block is empty or the region block is "
                             "not on its grid; cut both with SMSMExtractImageBlock from images on one grid.");
  }
  if (parameters.levels < 1 || parameters.levels > 4 || parameters.halfLength < 1 || parameters.halfLength > 32 ||
      !std::isfinite(parameters.sigma) || !std::isfinite(parameters.step) || !(parameters.minimumEdgeFraction >= 0.0))
  {
    itkGenericExceptionMacro("SMSMLearnSensorAppearance: 1-4 levels, a half length of 1-32 samples, a finite sigma "
                             "and step and a non-negative edge fraction are needed.");
  }
  const double      voxel = VoxelSize(image);
  const double      sigma = parameters.sigma > 0.0 ? parameters.sigma : voxel;
  const double      step = parameters.step > 0.0 ? parameters.step : voxel;
  const double      scale = SMSMInterquartileRange(image);
  SMSMImageFeatures features;
  features.Compute(image, sigma, threader, false); // the profiles and targets read intensities only
  LearnLocalTargets(model, image, features, regions);
  LearnProfiles(model, image, features, parameters, sigma, step, scale, threader);
  Model::ProfileSettings settings;
  settings.step = step;
  settings.sigma = sigma;
  settings.halfLength = parameters.halfLength;
  settings.levels = parameters.levels;
  settings.intensityScale = scale;
  model.SetProfileSettings(settings);
}

} // end namespace itk
