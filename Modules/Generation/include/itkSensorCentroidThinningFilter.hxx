/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSensorCentroidThinningFilter_hxx
#define itkSensorCentroidThinningFilter_hxx

#include "itkSensorCentroidThinningFilter.h"

#include "itkMultiThreaderBase.h"
#include "detail/itkSMSMAbort.h"
#include "detail/itkSMSMBinaryInput.h"
#include "detail/itkSMSMImageBuffer.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numeric>
#include <sstream>

namespace itk
{

template <typename TLabelImage, typename TIntensityImage>
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::SensorCentroidThinningFilter()
{
  this->AddRequiredInputName("RegionImage", 0);
  this->AddOptionalInputName("IntensityImage", 1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
DataObject::Pointer
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::MakeOutput(DataObjectPointerArraySizeType)
{
  return ModelType::New().GetPointer();
}

template <typename TLabelImage, typename TIntensityImage>
auto
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::GetOutput() -> ModelType *
{
  return itkDynamicCastInDebugMode<ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
auto
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::GetOutput() const -> const ModelType *
{
  return itkDynamicCastInDebugMode<const ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::VerifyInputsAndParameters() const
{
  const LabelImageType * image = this->GetRegionImage();
  if (image == nullptr)
  {
    itkExceptionMacro("No region image: call SetRegionImage() (or SetInput()) first.");
  }
  if (!(m_NeighbourhoodRadius > 0.0) || !std::isfinite(m_NeighbourhoodRadius))
  {
    itkExceptionMacro("NeighbourhoodRadius is " << m_NeighbourhoodRadius
                                                << " mm; it must be positive and finite (it sets the sensor "
                                                   "spacing, e.g. 8 mm).");
  }
  const auto region = image->GetBufferedRegion();
  if (region.GetNumberOfPixels() == 0)
  {
    itkExceptionMacro("The region image is empty (size " << region.GetSize() << ").");
  }
  const auto spacing = image->GetSpacing();
  for (unsigned int d = 0; d < ImageDimension; ++d)
  {
    if (!(spacing[d] > 0.0) || !std::isfinite(spacing[d]))
    {
      itkExceptionMacro("The region image has spacing " << spacing << "; every spacing must be positive.");
    }
  }
  const IntensityImageType * intensity = this->GetIntensityImage();
  if (intensity != nullptr)
  {
    const double tolerance = 1e-6;
    bool same = intensity->GetLargestPossibleRegion().GetSize() == image->GetLargestPossibleRegion().GetSize() &&
                intensity->GetLargestPossibleRegion().GetIndex() == image->GetLargestPossibleRegion().GetIndex();
    for (unsigned int d = 0; d < ImageDimension && same; ++d)
    {
      same = std::abs(intensity->GetSpacing()[d] - spacing[d]) <= tolerance * spacing[d] &&
             std::abs(intensity->GetOrigin()[d] - image->GetOrigin()[d]) <= tolerance * spacing[d];
      for (unsigned int k = 0; k < ImageDimension && same; ++k)
      {
        same = std::abs(intensity->GetDirection()(d, k) - image->GetDirection()(d, k)) <= tolerance;
      }
    }
    if (!same)
    {
      itkExceptionMacro("The intensity image is not on the grid of the region image (region image: region "
                        << image->GetLargestPossibleRegion() << " spacing " << spacing << " origin "
                        << image->GetOrigin() << " direction " << image->GetDirection() << "; intensity image: region "
                        << intensity->GetLargestPossibleRegion() << " spacing " << intensity->GetSpacing() << " origin "
                        << intensity->GetOrigin() << " direction " << intensity->GetDirection()
                        << "). Resample it onto the region image's grid first.");
    }
  }
}

template <typename TLabelImage, typename TIntensityImage>
SMSMSensorThinning::RegionRuns
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::ExtractRuns()
{
  using SMSMSensorThinning::Run;
  const LabelImageType * image = this->GetRegionImage();
  const auto             size = image->GetBufferedRegion().GetSize();
  const auto             nx = static_cast<std::int64_t>(size[0]);
  const auto             ny = static_cast<std::int64_t>(size[1]);
  const auto             nz = static_cast<std::int64_t>(size[2]);
  // Only the search region is read (all of the buffered region without one).
  std::array<std::size_t, 3> searchLower;
  std::array<std::size_t, 3> searchUpper; // exclusive
  SMSMSearchBox(image->GetBufferedRegion(), m_SearchRegion, searchLower, searchUpper);
  std::int64_t lower[3];
  std::int64_t upper[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    lower[d] = static_cast<std::int64_t>(searchLower[d]);
    upper[d] = static_cast<std::int64_t>(searchUpper[d]);
  }
  // Slices in parallel, each into its own list, joined in slice order: the same runs for any number of threads.
  SMSMSensorThinning::RegionRuns result;
  result.rowStart.assign(static_cast<std::size_t>(ny * nz) + 1, 0);
  std::vector<std::vector<Run>> sliceRuns(static_cast<std::size_t>(nz));
  const auto                    extractSlice = [&](SizeValueType z) {
    for (std::int64_t y = lower[1];
         y < upper[1] && static_cast<std::int64_t>(z) >= lower[2] && static_cast<std::int64_t>(z) < upper[2];
         ++y)
    {
      const auto             row = static_cast<std::size_t>(y + ny * static_cast<std::int64_t>(z));
      const LabelPixelType * line = image->GetBufferPointer() + row * static_cast<std::size_t>(nx);
      const std::size_t      before = sliceRuns[z].size();
      for (std::int64_t x = lower[0]; x < upper[0]; ++x)
      {
        if (line[x] == m_RegionLabel)
        {
          const std::int64_t begin = x;
          while (x + 1 < upper[0] && line[x + 1] == m_RegionLabel)
          {
            ++x;
          }
          sliceRuns[z].push_back(Run{ begin, x });
        }
      }
      result.rowStart[row + 1] = sliceRuns[z].size() - before;
    }
  };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  const std::int64_t chunk = std::max<std::int64_t>(1, (nz + 9) / 10);
  for (std::int64_t z0 = 0; z0 < nz; z0 += chunk)
  {
    const std::int64_t z1 = std::min(nz, z0 + chunk);
    threader->ParallelizeArray(z0, z1, extractSlice, nullptr);
    SMSMUpdateProgressOrAbort(this, 0.05 * static_cast<double>(z1) / static_cast<double>(nz));
  }
  std::partial_sum(result.rowStart.begin(), result.rowStart.end(), result.rowStart.begin());
  result.runs.reserve(result.rowStart.back());
  for (const auto & runs : sliceRuns)
  {
    result.runs.insert(result.runs.end(), runs.begin(), runs.end());
  }
  for (const Run & run : result.runs)
  {
    result.voxels += static_cast<std::size_t>(run.x1 - run.x0 + 1);
  }
  return result;
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::ThrowLabelNotPresent() const
{
  const std::vector<double> present = SMSMDistinctValues(this->GetRegionImage(), 20);
  std::ostringstream        list;
  for (std::size_t i = 0; i < present.size() && i < 20; ++i)
  {
    list << (i > 0 ? ", " : "") << present[i];
  }
  list << (present.size() > 20 ? ", ..." : "");
  itkExceptionMacro("Region label " << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel)
                                    << " is not in the region image; labels present: " << list.str()
                                    << ". Set the RegionLabel to one of them.");
}

template <typename TLabelImage, typename TIntensityImage>
bool
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::IsInRegion(const PointType & p) const
{
  const LabelImageType *             image = this->GetRegionImage();
  typename LabelImageType::IndexType index = image->TransformPhysicalPointToIndex(p);
  return image->GetBufferedRegion().IsInside(index) && image->GetPixel(index) == m_RegionLabel;
}

template <typename TLabelImage, typename TIntensityImage>
bool
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::NearestRegionVoxel(const PointType & p,
                                                                               double            maximumDistance,
                                                                               PointType &       result) const
{
  const LabelImageType * image = this->GetRegionImage();
  const auto             region = image->GetBufferedRegion();
  const auto             spacing = image->GetSpacing();
  const auto             continuous = image->template TransformPhysicalPointToContinuousIndex<double>(p);
  double                 minimumSpacing = spacing[0];
  std::int64_t           centre[3];
  std::int64_t           lower[3];
  std::int64_t           upper[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    minimumSpacing = std::min(minimumSpacing, spacing[d]);
    centre[d] = std::llround(continuous[d]);
    lower[d] = region.GetIndex(d);
    upper[d] = lower[d] + static_cast<std::int64_t>(region.GetSize(d)) - 1;
  }
  const auto maximumRing = static_cast<std::int64_t>(std::ceil(maximumDistance / minimumSpacing)) + 1;
  double     bestD2 = std::numeric_limits<double>::infinity();
  typename LabelImageType::IndexType bestIndex;
  bestIndex.Fill(0);
  typename LabelImageType::IndexType index;
  for (std::int64_t ring = 0; ring <= maximumRing; ++ring)
  {
    // Every voxel of ring k is at least k - 1/2 voxels away from p along one axis.
    const double inner = (static_cast<double>(ring) - 0.5) * minimumSpacing;
    if (ring > 0 && inner > 0.0 && inner * inner > bestD2)
    {
      break;
    }
    for (std::int64_t dz = -ring; dz <= ring; ++dz)
    {
      const std::int64_t z = centre[2] + dz;
      if (z < lower[2] || z > upper[2])
      {
        continue;
      }
      for (std::int64_t dy = -ring; dy <= ring; ++dy)
      {
        const std::int64_t y = centre[1] + dy;
        if (y < lower[1] || y > upper[1])
        {
          continue;
        }
        const bool         face = std::abs(dz) == ring || std::abs(dy) == ring;
        const std::int64_t step = face ? 1 : std::max<std::int64_t>(1, 2 * ring);
        for (std::int64_t dx = -ring; dx <= ring; dx += step)
        {
          const std::int64_t x = centre[0] + dx;
          if (x < lower[0] || x > upper[0])
          {
            continue;
          }
          index[0] = x;
          index[1] = y;
          index[2] = z;
          if (image->GetPixel(index) != m_RegionLabel)
          {
            continue;
          }
          const double ex = (x - continuous[0]) * spacing[0];
          const double ey = (y - continuous[1]) * spacing[1];
          const double ez = (z - continuous[2]) * spacing[2];
          const double d2 = ex * ex + ey * ey + ez * ez;
          if (d2 < bestD2)
          {
            bestD2 = d2;
            bestIndex = index;
          }
        }
      }
    }
  }
  if (!(bestD2 <= maximumDistance * maximumDistance))
  {
    return false;
  }
  image->TransformIndexToPhysicalPoint(bestIndex, result);
  return true;
}

template <typename TLabelImage, typename TIntensityImage>
bool
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::ToRegion(const PointType & p, PointType & result) const
{
  if (this->IsInRegion(p))
  {
    result = p;
    return true;
  }
  return this->NearestRegionVoxel(p, 2.0 * m_NeighbourhoodRadius, result);
}

template <typename TLabelImage, typename TIntensityImage>
double
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::ComputeIntensityTolerance(
  const SMSMSensorThinning::RegionRuns & regionRuns) const
{
  const IntensityImageType * intensity = this->GetIntensityImage();
  if (m_IntensityTolerance > 0.0 || intensity == nullptr)
  {
    return m_IntensityTolerance > 0.0 ? m_IntensityTolerance : 1.0;
  }
  // A robust spread of the region's intensities, from at most 2^16 voxels evenly spread over the region: its
  // relative standard error is then below 1%, far below what a tolerance needs (the targets are sampled at
  // each sensor, not from this sample). Every `every`-th region voxel in memory order (the first one
  // included); `skip` carries the voxels to pass over from one run to the next.
  const auto          every = static_cast<std::int64_t>(std::max<std::size_t>(1, regionRuns.voxels >> 15));
  const auto          start = this->GetRegionImage()->GetBufferedRegion().GetIndex();
  const auto          ny = static_cast<std::size_t>(this->GetRegionImage()->GetBufferedRegion().GetSize(1));
  std::vector<double> values;
  std::int64_t        skip = 0;
  for (std::size_t row = 0; row + 1 < regionRuns.rowStart.size(); ++row)
  {
    typename IntensityImageType::IndexType index;
    index[1] = start[1] + static_cast<IndexValueType>(row % ny);
    index[2] = start[2] + static_cast<IndexValueType>(row / ny);
    for (std::size_t r = regionRuns.rowStart[row]; r < regionRuns.rowStart[row + 1]; ++r)
    {
      std::int64_t x = regionRuns.runs[r].x0 + skip;
      for (; x <= regionRuns.runs[r].x1; x += every)
      {
        index[0] = start[0] + x;
        // NaN or infinite voxels (corrupt or masked images) say nothing about the region's intensities.
        const auto v = static_cast<double>(intensity->GetPixel(index));
        if (std::isfinite(v))
        {
          values.push_back(v);
        }
      }
      skip = x - (regionRuns.runs[r].x1 + 1);
    }
  }
  if (values.empty())
  {
    itkExceptionMacro("The sample intensity image has no finite intensity inside region label "
                      << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel)
                      << " (NaN or infinite voxels only); give a valid image or a target intensity.");
  }
  return SMSMSensorThinning::RobustSpread(values);
}

template <typename TLabelImage, typename TIntensityImage>
auto
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::MakeSensors(const std::vector<PointType> & positions,
                                                                        double                         tolerance) const
  -> std::vector<ModelType::Mass>
{
  const IntensityImageType *   intensity = this->GetIntensityImage();
  const LabelImageType *       image = this->GetRegionImage();
  const bool                   sample = intensity != nullptr && !m_UseGivenTargetIntensity;
  std::vector<ModelType::Mass> masses(positions.size());
  // The target: the median of the region voxels of the 3x3x3 neighbourhood (of all its voxels if none is in
  // the region), or the given target.
  const auto assign = [&](SizeValueType i) {
    ModelType::Mass & mass = masses[i];
    mass.position = positions[i];
    mass.group = 0;
    mass.sensorKind = ModelType::SensorKind::Intensity;
    mass.intensityTolerance = tolerance;
    mass.targetIntensity = m_UseGivenTargetIntensity ? m_TargetIntensity : 0.0;
    if (!sample)
    {
      return;
    }
    const auto                             centre = intensity->TransformPhysicalPointToIndex(mass.position);
    std::vector<double>                    inside;
    std::vector<double>                    all;
    typename IntensityImageType::IndexType index;
    for (int dz = -1; dz <= 1; ++dz)
    {
      for (int dy = -1; dy <= 1; ++dy)
      {
        for (int dx = -1; dx <= 1; ++dx)
        {
          index[0] = centre[0] + dx;
          index[1] = centre[1] + dy;
          index[2] = centre[2] + dz;
          if (!intensity->GetBufferedRegion().IsInside(index))
          {
            continue;
          }
          const auto v = static_cast<double>(intensity->GetPixel(index));
          if (!std::isfinite(v))
          {
            continue;
          }
          all.push_back(v);
          if (image->GetPixel(index) == m_RegionLabel)
          {
            inside.push_back(v);
          }
        }
      }
    }
    if (!inside.empty() || !all.empty())
    {
      mass.targetIntensity = SMSMSensorThinning::Median(inside.empty() ? all : inside);
    }
  };
  this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  this->GetMultiThreader()->ParallelizeArray(0, masses.size(), assign, nullptr);
  return masses;
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::WriteOutput(const std::vector<ModelType::Mass> & masses)
{
  const auto text = [](double value) {
    std::ostringstream os;
    os << std::setprecision(10) << value;
    return os.str();
  };
  ModelType::SensorGroup group;
  const auto labelText = std::to_string(static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel));
  group.name = m_GroupName.empty() ? "volumetric-" + labelText : m_GroupName;
  group.kind = ModelType::GroupKind::Volumetric;
  group.sourceLabel = static_cast<int>(m_RegionLabel);
  auto & parameters = group.parameters;
  parameters["Generator"] = "SensorCentroidThinningFilter";
  parameters["RegionLabel"] = labelText;
  parameters["NeighbourhoodRadius"] = text(m_NeighbourhoodRadius);
  parameters["SeedSpacing"] = text(m_EffectiveSeedSpacing);
  parameters["MergeDistance"] = text(m_EffectiveMergeDistance);
  parameters["Tolerance"] = text(m_EffectiveTolerance);
  parameters["MaximumNumberOfIterations"] = std::to_string(m_MaximumNumberOfIterations);
  parameters["MaximumNumberOfSeeds"] = std::to_string(m_MaximumNumberOfSeeds);
  parameters["IntensitySource"] =
    m_UseGivenTargetIntensity ? "given" : (this->GetIntensityImage() != nullptr ? "image" : "none");
  parameters["UseGivenTargetIntensity"] = m_UseGivenTargetIntensity ? "1" : "0";
  parameters["TargetIntensity"] = text(m_UseGivenTargetIntensity ? m_TargetIntensity : 0.0);
  parameters["IntensityTolerance"] = text(m_EffectiveIntensityTolerance);
  parameters["Seeds"] = std::to_string(m_NumberOfSeeds);
  parameters["InitialSensors"] = std::to_string(m_NumberOfInitialSensors);
  parameters["Iterations"] = std::to_string(m_NumberOfIterations);
  parameters["Converged"] = m_Converged ? "1" : "0";
  parameters["Sensors"] = std::to_string(masses.size());
  ModelType * output = this->GetOutput();
  output->Initialize();
  output->AddGroup(group);
  for (const auto & mass : masses)
  {
    output->AddMass(mass);
  }
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::GenerateData()
{
  this->VerifyInputsAndParameters();
  const LabelImageType * image = this->GetRegionImage();
  const auto             spacing = image->GetSpacing();
  const double           radius = m_NeighbourhoodRadius;
  m_EffectiveSeedSpacing =
    m_SeedSpacing > 0.0 ? m_SeedSpacing : std::max(radius / 4.0, std::min({ spacing[0], spacing[1], spacing[2] }));
  m_EffectiveMergeDistance = m_MergeDistance > 0.0 ? m_MergeDistance : radius / 10.0;
  m_EffectiveTolerance = m_Tolerance > 0.0 ? m_Tolerance : radius / 100.0;
  m_NumberOfSeeds = 0;
  m_NumberOfInitialSensors = 0;
  m_NumberOfIterations = 0;
  m_Converged = false;
  this->UpdateProgress(0.0f);

  const SMSMSensorThinning::RegionRuns runs = this->ExtractRuns();
  if (runs.voxels == 0)
  {
    this->ThrowLabelNotPresent();
  }
  const auto labelText = std::to_string(static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel));
  const std::vector<PointType> seeds =
    SMSMSensorThinning::Seed(runs, *image, m_EffectiveSeedSpacing, m_MaximumNumberOfSeeds, labelText);
  m_NumberOfSeeds = seeds.size();
  SMSMUpdateProgressOrAbort(this, 0.1);

  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  const SMSMSensorThinning::Result thinned = SMSMSensorThinning::Thin(
    seeds,
    { radius, m_EffectiveMergeDistance, m_EffectiveTolerance, m_MaximumNumberOfIterations },
    [this](const PointType & p, PointType & result) { return this->ToRegion(p, result); },
    threader,
    [this](unsigned int iterations) {
      SMSMUpdateProgressOrAbort(this, 0.1 + 0.8 * static_cast<double>(iterations) / m_MaximumNumberOfIterations);
    });
  m_NumberOfInitialSensors = thinned.initialSensors;
  m_NumberOfIterations = thinned.iterations;
  m_Converged = thinned.converged;
  SMSMUpdateProgressOrAbort(this, 0.92);

  m_EffectiveIntensityTolerance = this->ComputeIntensityTolerance(runs);
  const std::vector<ModelType::Mass> masses = this->MakeSensors(thinned.sensors, m_EffectiveIntensityTolerance);
  SMSMUpdateProgressOrAbort(this, 0.98);
  this->WriteOutput(masses);
  this->UpdateProgress(1.0f);
}

template <typename TLabelImage, typename TIntensityImage>
void
SensorCentroidThinningFilter<TLabelImage, TIntensityImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "RegionLabel: " << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel)
     << std::endl;
  os << indent << "NeighbourhoodRadius: " << m_NeighbourhoodRadius << std::endl;
  os << indent << "SeedSpacing: " << m_SeedSpacing << std::endl;
  os << indent << "MergeDistance: " << m_MergeDistance << std::endl;
  os << indent << "Tolerance: " << m_Tolerance << std::endl;
  os << indent << "MaximumNumberOfIterations: " << m_MaximumNumberOfIterations << std::endl;
  os << indent << "MaximumNumberOfSeeds: " << m_MaximumNumberOfSeeds << std::endl;
  os << indent << "TargetIntensity: " << m_TargetIntensity << std::endl;
  os << indent << "UseGivenTargetIntensity: " << (m_UseGivenTargetIntensity ? "On" : "Off") << std::endl;
  os << indent << "IntensityTolerance: " << m_IntensityTolerance << std::endl;
  os << indent << "GroupName: " << m_GroupName << std::endl;
  os << indent << "SearchRegion: " << m_SearchRegion << std::endl;
  os << indent << "NumberOfSeeds: " << m_NumberOfSeeds << std::endl;
  os << indent << "NumberOfInitialSensors: " << m_NumberOfInitialSensors << std::endl;
  os << indent << "NumberOfIterations: " << m_NumberOfIterations << std::endl;
  os << indent << "Converged: " << (m_Converged ? "true" : "false") << std::endl;
  os << indent << "EffectiveSeedSpacing: " << m_EffectiveSeedSpacing << std::endl;
  os << indent << "EffectiveMergeDistance: " << m_EffectiveMergeDistance << std::endl;
  os << indent << "EffectiveTolerance: " << m_EffectiveTolerance << std::endl;
  os << indent << "EffectiveIntensityTolerance: " << m_EffectiveIntensityTolerance << std::endl;
}

} // end namespace itk

#endif
