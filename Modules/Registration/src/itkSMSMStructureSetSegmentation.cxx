/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMStructureSetSegmentation.h"

#include "detail/itkSMSMStructureClaims.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkSMSMStructures.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

namespace itk
{
namespace
{
using ModelType = StableMassSpringModel;
using ImageType = Image<float, 3>;
using MaskType = Image<unsigned char, 3>;

/** The image region that holds the given points, grown by two voxels, within the image. */
ImageRegion<3>
RegionAround(const ImageBase<3> * image, const std::vector<ModelType::PointType> & points)
{
  const auto region = image->GetLargestPossibleRegion();
  Index<3>   lower;
  Index<3>   upper;
  lower.Fill(NumericTraits<IndexValueType>::max());
  upper.Fill(NumericTraits<IndexValueType>::NonpositiveMin());
  for (const auto & p : points)
  {
    ContinuousIndex<double, 3> c;
    image->TransformPhysicalPointToContinuousIndex(p, c);
    for (unsigned int a = 0; a < 3; ++a)
    {
      lower[a] = std::min(lower[a], static_cast<IndexValueType>(std::floor(c[a])) - 2);
      upper[a] = std::max(upper[a], static_cast<IndexValueType>(std::ceil(c[a])) + 2);
    }
  }
  ImageRegion<3> result;
  for (unsigned int a = 0; a < 3; ++a)
  {
    const IndexValueType first = std::max(lower[a], region.GetIndex(a));
    const IndexValueType last =
      std::min(upper[a], region.GetIndex(a) + static_cast<IndexValueType>(region.GetSize(a)) - 1);
    result.SetIndex(a, first);
    result.SetSize(a, last >= first ? static_cast<SizeValueType>(last - first + 1) : 0);
  }
  return result;
}

} // namespace

SMSMStructureSetResult
SMSMSegmentStructureSet(const StableMassSpringModel & set, SMSMStructureFilterType * filter)
{
  const auto start = std::chrono::steady_clock::now();
  if (filter == nullptr || filter->GetImage() == nullptr)
  {
    itkGenericExceptionMacro("No registration filter, or no image given to it.");
  }
  const std::vector<int> labels = set.GetStructureLabels();
  if (labels.empty())
  {
    itkGenericExceptionMacro("The model holds one structure, not several: segment it with the registration filter.");
  }
  const ImageType *      image = filter->GetImage();
  SMSMStructureSetResult result;

  // 1. One placement for the set, from the union's placement image.
  if (filter->GetAutomaticPlacement() && filter->GetInitialTransform() == nullptr &&
      filter->GetModelLandmarks().empty())
  {
    SMSMAutomaticPlacementOptions options = filter->GetAutomaticPlacementOptions();
    const auto                    userRequested = options.abortRequested;
    // Polled often: a ProgressEvent at most every 10 ms lets an observer abort, as in the filter's own placement.
    auto lastEvent = std::chrono::steady_clock::time_point{};
    options.abortRequested = [filter, userRequested, lastEvent]() mutable {
      const auto now = std::chrono::steady_clock::now();
      if (now - lastEvent >= std::chrono::milliseconds(10))
      {
        lastEvent = now;
        filter->UpdateProgress(filter->GetProgress());
      }
      return filter->GetAbortGenerateData() || (userRequested && userRequested());
    };
    result.placement = SMSMFindAutomaticPlacement(set, image, options);
    result.automaticPlacement = true;
    filter->AutomaticPlacementOff();
    filter->SetInitialTransform(result.placement.transform.GetPointer());
  }

  auto labelMap = SMSMLabelMapType::New();
  labelMap->CopyInformation(image);
  labelMap->SetRegions(image->GetLargestPossibleRegion());
  labelMap->Allocate(true);
  auto deformed = StableMassSpringModel::New();
  deformed->DeepCopy(&set);
  std::vector<float>                structureQuality(set.GetNumberOfMasses(), 0.0f);
  std::map<int, SMSMStructureClaim> claims;
  std::map<int, std::size_t>        indexOf;

  // 2-3. Each structure adapts alone; its voxels are claimed, and a voxel already claimed goes to the deeper one, or
  // at equal depth to the one whose intensities it fits (SMSMStructureClaim).
  for (std::size_t s = 0; s < labels.size(); ++s)
  {
    const auto          structureStart = std::chrono::steady_clock::now();
    const int           label = labels[s];
    SMSMStructureResult structure;
    structure.label = label;
    indexOf[label] = s;
    filter->SetModel(SMSMExtractStructure(set, label));
    filter->Update();
    const ModelType * adapted = filter->GetOutputModel();
    const MaskType *  mask = filter->GetSegmentation();
    // The masses of the structure, in the set's order (SMSMExtractStructure keeps it).
    std::size_t k = 0;
    for (std::size_t i = 0; i < set.GetNumberOfMasses(); ++i)
    {
      if (set.GetGroups()[set.GetMasses()[i].group].structure == label)
      {
        deformed->GetMasses()[i].position = adapted->GetMasses()[k].position;
        structureQuality[i] = adapted->GetMassQuality().empty() ? 0.0f : adapted->GetMassQuality()[k];
        ++k;
      }
    }
    std::vector<ModelType::PointType> positions;
    for (const ModelType::Mass & m : adapted->GetMasses())
    {
      positions.push_back(m.position);
    }
    const ImageRegion<3> region = RegionAround(mask, positions);
    claims.emplace(label, SMSMStructureClaim(mask, region, image));
    for (ImageRegionConstIteratorWithIndex<MaskType> it(mask, region); !it.IsAtEnd(); ++it)
    {
      if (it.Get() == 0)
      {
        continue;
      }
      ++structure.claimed;
      const auto index = it.GetIndex();
      const int  owner = labelMap->GetPixel(index);
      if (owner == 0)
      {
        labelMap->SetPixel(index, static_cast<SMSMLabelMapType::PixelType>(label));
        continue;
      }
      ++result.contestedVoxels;
      // Both depth maps hold the voxel (it is inside both masks, within both regions), found by its position.
      ModelType::PointType x;
      labelMap->TransformIndexToPhysicalPoint(index, x);
      if (SMSMStructureClaim::Wins(claims.at(label), claims.at(owner), x, image->GetPixel(index)))
      {
        labelMap->SetPixel(index, static_cast<SMSMLabelMapType::PixelType>(label));
        ++result.structures[indexOf[owner]].ceded;
      }
      else
      {
        ++structure.ceded;
      }
    }
    structure.quality = filter->GetQuality();
    structure.iterations = filter->GetNumberOfIterationsRun();
    structure.converged = filter->GetConverged();
    structure.status = filter->GetStatus();
    structure.warnings = filter->GetWarnings();
    structure.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - structureStart).count();
    result.structures.push_back(structure);
  }

  // The intensity of each structure's voxels in this image, for the gap test: the median and the median absolute
  // deviation (as a standard deviation, 1.4826 MAD), which a part of the structure over another tissue does not move.
  std::vector<ModelType::PointType> all;
  for (const ModelType::Mass & m : deformed->GetMasses())
  {
    all.push_back(m.position);
  }
  const ImageRegion<3>            box = RegionAround(labelMap, all);
  std::vector<std::vector<float>> values(labels.size());
  for (ImageRegionConstIteratorWithIndex<SMSMLabelMapType> it(labelMap, box); !it.IsAtEnd(); ++it)
  {
    if (it.Get() != 0)
    {
      values[indexOf[it.Get()]].push_back(image->GetPixel(it.GetIndex()));
    }
  }
  const auto median = [](std::vector<float> & v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return static_cast<double>(v[v.size() / 2]);
  };
  std::vector<double> centre(labels.size(), 0.0);
  std::vector<double> sigma(labels.size(), 0.0);
  for (std::size_t s = 0; s < labels.size(); ++s)
  {
    if (!values[s].empty())
    {
      centre[s] = median(values[s]);
      for (float & v : values[s])
      {
        v = static_cast<float>(std::abs(v - centre[s]));
      }
      sigma[s] = 1.4826 * median(values[s]);
    }
  }
  // A seam voxel is given only when its intensity fits the structure it goes to: otherwise the image shows a gap.
  const auto fits = [&](double v, std::size_t s) { return std::abs(v - centre[s]) <= 3.0 * sigma[s]; };

  // 4. Contacts of the sample keep meeting across a thin gap that the image does not show.
  const auto & spacing = image->GetSpacing();
  const double h = std::max(spacing[0], std::max(spacing[1], spacing[2]));
  const auto   region = labelMap->GetLargestPossibleRegion();
  for (const ModelType::Contact & c : set.GetContacts())
  {
    const int         labelA = set.GetGroups()[set.GetMasses()[c.first].group].structure;
    const int         labelB = set.GetGroups()[set.GetMasses()[c.second].group].structure;
    const std::size_t a = indexOf[labelA];
    const std::size_t b = indexOf[labelB];
    const auto &      pa = deformed->GetMasses()[c.first].position;
    const auto &      pb = deformed->GetMasses()[c.second].position;
    const double      rest = set.GetMasses()[c.first].position.EuclideanDistanceTo(set.GetMasses()[c.second].position);
    const double      distance = pa.EuclideanDistanceTo(pb);
    if (distance > rest)
    {
      continue;
    }
    // The voxels whose centres lie within half a voxel of the segment between the two masses: the seam.
    const double                      radius = 0.5 * h;
    std::vector<ModelType::PointType> corners;
    for (unsigned int corner = 0; corner < 16; ++corner)
    {
      ModelType::PointType p = (corner & 8u) ? pa : pb;
      for (unsigned int d = 0; d < 3; ++d)
      {
        p[d] += ((corner >> d) & 1u) ? radius : -radius;
      }
      corners.push_back(p);
    }
    ImageRegion<3> ball = RegionAround(labelMap, corners);
    if (!ball.Crop(region))
    {
      continue;
    }
    const ModelType::VectorType along = pb - pa;
    const double                length2 = along.GetSquaredNorm();
    for (ImageRegionConstIteratorWithIndex<SMSMLabelMapType> it(labelMap, ball); !it.IsAtEnd(); ++it)
    {
      if (it.Get() != 0)
      {
        continue;
      }
      ModelType::PointType x;
      labelMap->TransformIndexToPhysicalPoint(it.GetIndex(), x);
      const double t = length2 > 0.0 ? std::clamp((x - pa) * along / length2, 0.0, 1.0) : 0.0;
      if (x.EuclideanDistanceTo(pa + along * t) > radius)
      {
        continue;
      }
      const bool        nearerA = x.EuclideanDistanceTo(pa) <= x.EuclideanDistanceTo(pb);
      const std::size_t to = nearerA ? a : b;
      if (!fits(image->GetPixel(it.GetIndex()), to))
      {
        continue;
      }
      labelMap->SetPixel(it.GetIndex(), static_cast<SMSMLabelMapType::PixelType>(labels[to]));
      ++result.structures[to].contactVoxels;
      ++result.contactVoxels;
    }
  }

  for (ImageRegionConstIteratorWithIndex<SMSMLabelMapType> it(labelMap, box); !it.IsAtEnd(); ++it)
  {
    if (it.Get() != 0)
    {
      ++result.structures[indexOf[it.Get()]].voxels;
    }
  }
  deformed->SetMassQuality(structureQuality);
  result.labels = labelMap;
  result.deformed = deformed;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}
} // end namespace itk
