/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSegmentationQuality.h"

#include "itkAffineTransform.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace itk
{
namespace
{
/** 1 at good, 0 at bad, linear between (either order). */
double
Ramp(double value, double good, double bad)
{
  if (!std::isfinite(value))
  {
    return 0.0;
  }
  return std::clamp((value - bad) / (good - bad), 0.0, 1.0);
}

SMSMVector3
Centroid(const std::vector<SMSMVector3> & points)
{
  SMSMVector3 c{ 0.0, 0.0, 0.0 };
  for (const SMSMVector3 & p : points)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      c[d] += p[d] / static_cast<double>(points.size());
    }
  }
  return c;
}

double
Distance(const SMSMVector3 & a, const SMSMVector3 & b)
{
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
} // namespace

SMSMSegmentationQuality
SMSMAssessSegmentation(const StableMassSpringModel &        model,
                       const std::vector<SMSMVector3> &     initial,
                       const std::vector<SMSMVector3> &     final,
                       const std::vector<double> &          confidences,
                       const SMSMAutomaticPlacementResult * placement,
                       double                               anatomyMatch)
{
  using SensorKind = StableMassSpringModelEnums::SensorKind;
  const auto &      masses = model.GetMasses();
  const std::size_t n = masses.size();
  if (initial.size() != n || final.size() != n || confidences.size() != n)
  {
    itkGenericExceptionMacro("Cannot assess a segmentation: " << n << " masses, but " << initial.size() << " initial, "
                                                              << final.size() << " final positions and "
                                                              << confidences.size() << " confidences.");
  }
  SMSMSegmentationQuality quality;

  // Support.
  std::size_t contour = 0;
  std::size_t confident = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (masses[i].sensorKind == SensorKind::Contour)
    {
      ++contour;
      confident += confidences[i] >= 0.5 ? 1 : 0;
    }
  }
  quality.confidentContourShare = contour > 0 ? static_cast<double>(confident) / contour : 0.0;

  // Strain: spring lengths against their rest lengths after the best uniform scale (least squares).
  const auto & springs = model.GetSprings();
  double       lengthProduct = 0.0;
  double       restSquares = 0.0;
  for (const auto & s : springs)
  {
    lengthProduct += Distance(final[s.first], final[s.second]) * s.restLength;
    restSquares += s.restLength * s.restLength;
  }
  const double k = restSquares > 0.0 ? lengthProduct / restSquares : 1.0;
  double       residual = 0.0;
  for (const auto & sp : springs)
  {
    const double e = Distance(final[sp.first], final[sp.second]) - k * sp.restLength;
    residual += e * e;
  }
  // Relative to the RMS (scaled) rest length, so that short springs do not dominate.
  quality.strain = restSquares > 0.0 ? std::sqrt(residual / (k * k * restSquares)) : 0.0;

  // Scale and drift.
  std::vector<SMSMVector3> rest(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    rest[i] = { masses[i].position[0], masses[i].position[1], masses[i].position[2] };
  }
  const double restRadius = SMSMRootMeanSquareRadius(rest);
  const double initialRadius = SMSMRootMeanSquareRadius(initial);
  const double finalRadius = SMSMRootMeanSquareRadius(final);
  quality.scaleChange = restRadius > 0.0 && finalRadius > 0.0 ? std::abs(std::log(finalRadius / restRadius)) : 0.0;
  quality.drift = initialRadius > 0.0 ? Distance(Centroid(initial), Centroid(final)) / initialRadius : 0.0;

  quality.factors[0] = contour > 0 ? Ramp(quality.confidentContourShare, 0.5, 0.1) : 1.0;
  quality.factors[1] = Ramp(quality.strain, 0.1, 0.4);
  quality.factors[2] = Ramp(quality.scaleChange, 0.2, 0.6);
  quality.factors[3] = Ramp(quality.drift, 0.25, 0.75);
  quality.anatomyMatch = anatomyMatch;
  quality.factors[4] = anatomyMatch >= 0.0 ? Ramp(anatomyMatch, 0.25, 0.1) : 1.0;
  if (placement != nullptr && !placement->trusted)
  {
    quality.factors[4] *= 0.5;
  }
  // The model's own fidelity: the Dice of its voxelised rest shape with the sample, which bounds what any result
  // of it can reach (1 for models that do not record it).
  const auto fidelityEntry = model.GetGenerationParameters().find("generator.fidelity_dice");
  if (fidelityEntry != model.GetGenerationParameters().end())
  {
    char *       end = nullptr;
    const double fidelity = std::strtod(fidelityEntry->second.c_str(), &end);
    if (end != fidelityEntry->second.c_str() && std::isfinite(fidelity) && fidelity > 0.0 && fidelity <= 1.0)
    {
      quality.modelFidelity = fidelity;
    }
  }
  quality.factors[5] = quality.modelFidelity >= 0.0 ? Ramp(quality.modelFidelity, 0.9, 0.7) : 1.0;
  quality.score = 1.0;
  for (const double f : quality.factors)
  {
    quality.score *= f;
  }
  quality.review = !(quality.score >= SMSMSegmentationQuality::ReviewThreshold);
  const char * names[6] = { "few contour sensors found their boundary",
                            "the model is strained",
                            "the model changed its size",
                            "the model drifted from its placement",
                            "the image around the result does not look like the sample around the object",
                            "the model reproduces its own sample poorly (regenerate it with a finer "
                            "surface_edge or sensor_spacing)" };
  for (unsigned int f = 0; f < 6; ++f)
  {
    if (quality.factors[f] < 0.8)
    {
      std::ostringstream text;
      text << names[f] << " (factor " << std::round(100.0 * quality.factors[f]) / 100.0 << ")";
      quality.reasons.push_back(text.str());
    }
  }

  // Per mass: the mean confidence of the contour sensors among the mass and its spring neighbours.
  std::vector<double>      sum(n, 0.0);
  std::vector<std::size_t> count(n, 0);
  const auto               add = [&](std::size_t to, std::size_t from) {
    if (masses[from].sensorKind == SensorKind::Contour)
    {
      sum[to] += confidences[from];
      ++count[to];
    }
  };
  for (std::size_t i = 0; i < n; ++i)
  {
    add(i, i);
  }
  for (const auto & s : springs)
  {
    add(s.first, s.second);
    add(s.second, s.first);
  }
  quality.massQuality.resize(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double q = count[i] > 0 ? sum[i] / static_cast<double>(count[i]) : quality.confidentContourShare;
    quality.massQuality[i] = static_cast<float>(std::clamp(q, 0.0, 1.0));
  }
  return quality;
}

double
SMSMResultAnatomyMatch(const StableMassSpringModel &    model,
                       const std::vector<SMSMVector3> & final,
                       const Image<float, 3> *          image)
{
  if (!model.HasPlacementImage() || image == nullptr || final.size() != model.GetNumberOfMasses())
  {
    return -1.0;
  }
  std::vector<SMSMVector3> rest(final.size());
  for (std::size_t i = 0; i < rest.size(); ++i)
  {
    const auto & p = model.GetMasses()[i].position;
    rest[i] = { p[0], p[1], p[2] };
  }
  SMSMSimilarityTransform fit;
  try
  {
    fit = SMSMFitSimilarity(rest, final);
  }
  catch (const ExceptionObject &)
  {
    return -1.0;
  }
  auto                                         pose = AffineTransform<double, 3>::New();
  AffineTransform<double, 3>::MatrixType       matrix;
  AffineTransform<double, 3>::OutputVectorType translation;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      matrix[r][c] = fit.scale * fit.rotation[3 * r + c];
    }
    translation[r] = fit.translation[r];
  }
  pose->SetMatrix(matrix);
  pose->SetTranslation(translation);
  // The better of the two copies: the wide one recognises a structure of little contrast by its surroundings, the
  // tight one a structure whose surroundings carry no information (a uniform background).
  const double tight = SMSMPlacementCopyMatch(model.GetPlacementImage(), false, image, pose);
  const double wide =
    model.HasPlacementContext() ? SMSMPlacementCopyMatch(model.GetPlacementContext(), true, image, pose) : 0.0;
  return std::max(tight, wide);
}

} // end namespace itk
