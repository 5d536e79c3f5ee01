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

/** One automatic placement for the whole set, from the union's placement image; the filter then starts every
 * structure there. Nothing happens when the filter was given a transform or landmarks, or no automatic placement. */
void
PlaceSet(const ModelType & set, SMSMStructureFilterType * filter, SMSMStructureSetResult & result)
{
  if (!filter->GetAutomaticPlacement() || filter->GetInitialTransform() != nullptr ||
      !filter->GetModelLandmarks().empty())
  {
    return;
  }
  result.placement = SMSMFindAutomaticPlacement(set, filter->GetImage(), filter->GetAbortablePlacementOptions());
  result.automaticPlacement = true;
  filter->AutomaticPlacementOff();
  filter->SetInitialTransform(result.placement.transform.GetPointer());
}

/** What the joint segmentation builds up structure by structure. */
struct SetWork
{
  SMSMLabelMapType::Pointer         labelMap;
  ModelType::Pointer                deformed;
  std::vector<float>                quality;
  std::map<int, SMSMStructureClaim> claims;
  std::map<int, std::size_t>        indexOf;
};

/** Copies the adapted structure's masses and their quality into the set's deformed copy (SMSMExtractStructure keeps
 * the set's order of the masses). */
void
StoreAdaptedStructure(const ModelType & set, int label, const ModelType & adapted, SetWork & work)
{
  std::size_t k = 0;
  for (std::size_t i = 0; i < set.GetNumberOfMasses(); ++i)
  {
    if (set.GetGroups()[set.GetMasses()[i].group].structure == label)
    {
      work.deformed->GetMasses()[i].position = adapted.GetMasses()[k].position;
      work.quality[i] = adapted.GetMassQuality().empty() ? 0.0f : adapted.GetMassQuality()[k];
      ++k;
    }
  }
}

/** Claims the voxels of one structure's mask in the label map. A voxel already claimed goes to the deeper structure,
 * or at equal depth to the one whose intensities it fits (SMSMStructureClaim). */
void
ClaimVoxels(int                      label,
            const MaskType *         mask,
            const ModelType &        adapted,
            const ImageType *        image,
            SetWork &                work,
            SMSMStructureResult &    structure,
            SMSMStructureSetResult & result)
{
  std::vector<ModelType::PointType> positions;
  for (const ModelType::Mass & m : adapted.GetMasses())
  {
    positions.push_back(m.position);
  }
  const ImageRegion<3> region = RegionAround(mask, positions);
  work.claims.emplace(label, SMSMStructureClaim(mask, region, image));
  for (ImageRegionConstIteratorWithIndex<MaskType> it(mask, region); !it.IsAtEnd(); ++it)
  {
    if (it.Get() == 0)
    {
      continue;
    }
    ++structure.claimed;
    const auto index = it.GetIndex();
    const int  owner = work.labelMap->GetPixel(index);
    if (owner == 0)
    {
      work.labelMap->SetPixel(index, static_cast<SMSMLabelMapType::PixelType>(label));
      continue;
    }
    ++result.contestedVoxels;
    // Both depth maps hold the voxel (it is inside both masks, within both regions), found by its position.
    ModelType::PointType x;
    work.labelMap->TransformIndexToPhysicalPoint(index, x);
    if (SMSMStructureClaim::Wins(work.claims.at(label), work.claims.at(owner), x, image->GetPixel(index)))
    {
      work.labelMap->SetPixel(index, static_cast<SMSMLabelMapType::PixelType>(label));
      ++result.structures[work.indexOf[owner]].ceded;
    }
    else
    {
      ++structure.ceded;
    }
  }
}

/** Adapts one structure alone, from the set's placement, and claims its voxels. */
SMSMStructureResult
AdaptStructure(const ModelType &         set,
               int                       label,
               SMSMStructureFilterType * filter,
               SetWork &                 work,
               SMSMStructureSetResult &  result)
{
  const auto          start = std::chrono::steady_clock::now();
  SMSMStructureResult structure;
  structure.label = label;
  filter->SetModel(SMSMExtractStructure(set, label));
  filter->Update();
  const ModelType * adapted = filter->GetOutputModel();
  StoreAdaptedStructure(set, label, *adapted, work);
  ClaimVoxels(label, filter->GetSegmentation(), *adapted, filter->GetImage(), work, structure, result);
  structure.quality = filter->GetQuality();
  structure.iterations = filter->GetNumberOfIterationsRun();
  structure.converged = filter->GetConverged();
  structure.status = filter->GetStatus();
  structure.warnings = filter->GetWarnings();
  structure.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return structure;
}

/** The region of the label map that holds every deformed mass. */
ImageRegion<3>
SetBox(const SetWork & work)
{
  std::vector<ModelType::PointType> all;
  for (const ModelType::Mass & m : work.deformed->GetMasses())
  {
    all.push_back(m.position);
  }
  return RegionAround(work.labelMap, all);
}

/** The intensity of each structure's voxels in this image, for the gap test: the median and the median absolute
 * deviation (as a standard deviation, 1.4826 MAD), which a part of the structure over another tissue does not move. */
struct StructureIntensities
{
  std::vector<double> centre;
  std::vector<double> sigma;

  /** A seam voxel is given only when its intensity fits the structure it goes to: otherwise the image shows a gap. */
  bool
  Fits(double v, std::size_t s) const
  {
    return std::abs(v - centre[s]) <= 3.0 * sigma[s];
  }
};

StructureIntensities
MeasureIntensities(const ImageType * image, std::size_t count, const SetWork & work, const ImageRegion<3> & box)
{
  std::vector<std::vector<float>> values(count);
  for (ImageRegionConstIteratorWithIndex<SMSMLabelMapType> it(work.labelMap, box); !it.IsAtEnd(); ++it)
  {
    if (it.Get() != 0)
    {
      values[work.indexOf.at(it.Get())].push_back(image->GetPixel(it.GetIndex()));
    }
  }
  const auto median = [](std::vector<float> & v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return static_cast<double>(v[v.size() / 2]);
  };
  StructureIntensities intensities{ std::vector<double>(count, 0.0), std::vector<double>(count, 0.0) };
  for (std::size_t s = 0; s < count; ++s)
  {
    if (!values[s].empty())
    {
      intensities.centre[s] = median(values[s]);
      for (float & v : values[s])
      {
        v = static_cast<float>(std::abs(v - intensities.centre[s]));
      }
      intensities.sigma[s] = 1.4826 * median(values[s]);
    }
  }
  return intensities;
}

/** Contacts of the sample keep meeting across a thin gap that the image does not show: the empty voxels whose
 * centres lie within half a voxel of the segment between two contact masses go to the nearer mass's structure, when
 * their intensity fits it. */
void
FillContacts(const ModelType &            set,
             const std::vector<int> &     labels,
             const ImageType *            image,
             const StructureIntensities & intensities,
             SetWork &                    work,
             SMSMStructureSetResult &     result)
{
  const auto & spacing = image->GetSpacing();
  const double radius = 0.5 * std::max(spacing[0], std::max(spacing[1], spacing[2]));
  const auto   region = work.labelMap->GetLargestPossibleRegion();
  for (const ModelType::Contact & c : set.GetContacts())
  {
    const std::size_t a = work.indexOf.at(set.GetGroups()[set.GetMasses()[c.first].group].structure);
    const std::size_t b = work.indexOf.at(set.GetGroups()[set.GetMasses()[c.second].group].structure);
    const auto &      pa = work.deformed->GetMasses()[c.first].position;
    const auto &      pb = work.deformed->GetMasses()[c.second].position;
    const double      rest = set.GetMasses()[c.first].position.EuclideanDistanceTo(set.GetMasses()[c.second].position);
    if (pa.EuclideanDistanceTo(pb) > rest)
    {
      continue;
    }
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
    ImageRegion<3> ball = RegionAround(work.labelMap, corners);
    if (!ball.Crop(region))
    {
      continue;
    }
    const ModelType::VectorType along = pb - pa;
    const double                length2 = along.GetSquaredNorm();
    for (ImageRegionConstIteratorWithIndex<SMSMLabelMapType> it(work.labelMap, ball); !it.IsAtEnd(); ++it)
    {
      if (it.Get() != 0)
      {
        continue;
      }
      ModelType::PointType x;
      work.labelMap->TransformIndexToPhysicalPoint(it.GetIndex(), x);
      const double t = length2 > 0.0 ? std::clamp((x - pa) * along / length2, 0.0, 1.0) : 0.0;
      if (x.EuclideanDistanceTo(pa + along * t) > radius)
      {
        continue;
      }
      const std::size_t to = x.EuclideanDistanceTo(pa) <= x.EuclideanDistanceTo(pb) ? a : b;
      if (!intensities.Fits(image->GetPixel(it.GetIndex()), to))
      {
        continue;
      }
      work.labelMap->SetPixel(it.GetIndex(), static_cast<SMSMLabelMapType::PixelType>(labels[to]));
      ++result.structures[to].contactVoxels;
      ++result.contactVoxels;
    }
  }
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
  // 1. One placement for the set.
  PlaceSet(set, filter, result);

  SetWork work;
  work.labelMap = SMSMLabelMapType::New();
  work.labelMap->CopyInformation(image);
  work.labelMap->SetRegions(image->GetLargestPossibleRegion());
  work.labelMap->Allocate(true);
  work.deformed = StableMassSpringModel::New();
  work.deformed->DeepCopy(&set);
  work.quality.assign(set.GetNumberOfMasses(), 0.0f);
  // 2-3. Each structure adapts alone and claims its voxels.
  for (std::size_t s = 0; s < labels.size(); ++s)
  {
    work.indexOf[labels[s]] = s;
    result.structures.push_back(AdaptStructure(set, labels[s], filter, work, result));
  }
  // 4. Seams where the sample's structures met.
  const ImageRegion<3> box = SetBox(work);
  FillContacts(set, labels, image, MeasureIntensities(image, labels.size(), work, box), work, result);

  for (ImageRegionConstIteratorWithIndex<SMSMLabelMapType> it(work.labelMap, box); !it.IsAtEnd(); ++it)
  {
    if (it.Get() != 0)
    {
      ++result.structures[work.indexOf.at(it.Get())].voxels;
    }
  }
  work.deformed->SetMassQuality(work.quality);
  result.labels = work.labelMap;
  result.deformed = work.deformed;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}
} // end namespace itk
