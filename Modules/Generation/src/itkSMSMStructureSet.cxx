/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMStructureSet.h"

#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkPointSet.h"
#include "itkPointsLocator.h"
#include "itkSMSMPlacementImage.h"
#include "itkSMSMStructures.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

namespace itk
{
namespace
{
using ModelType = StableMassSpringModel;
using LabelImageType = Image<float, 3>;

/** Voxel counts of the labels of a label image; throws for a value that is not a label. */
std::map<int, std::size_t>
CountLabels(const LabelImageType * labels)
{
  std::map<int, std::size_t> counts;
  const std::size_t          n = labels->GetLargestPossibleRegion().GetNumberOfPixels();
  const float *              buffer = labels->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i)
  {
    const float v = buffer[i];
    if (v == 0.0f)
    {
      continue;
    }
    if (!(v >= 1.0f && v <= 65535.0f) || v != std::floor(v))
    {
      itkGenericExceptionMacro("The sample segmentation holds the value "
                               << v
                               << ", which is not a label (a whole number from 1 to 65535): give a label map for a "
                                  "model of several structures.");
    }
    ++counts[static_cast<int>(v)];
  }
  return counts;
}

double
VoxelVolume(const LabelImageType * image)
{
  const auto & s = image->GetSpacing();
  return s[0] * s[1] * s[2];
}

/** The physical box of a mask's voxels (the corners of its index box, grown by one voxel as the generator does). */
std::pair<SMSMVector3, SMSMVector3>
MaskBox(const Image<unsigned char, 3> * mask)
{
  using IndexType = Image<unsigned char, 3>::IndexType;
  IndexType lower;
  IndexType upper;
  lower.Fill(NumericTraits<IndexValueType>::max());
  upper.Fill(NumericTraits<IndexValueType>::NonpositiveMin());
  for (ImageRegionConstIteratorWithIndex<Image<unsigned char, 3>> it(mask, mask->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    if (it.Get() != 0)
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        lower[a] = std::min(lower[a], it.GetIndex()[a]);
        upper[a] = std::max(upper[a], it.GetIndex()[a]);
      }
    }
  }
  const auto & spacing = mask->GetSpacing();
  const double voxel = std::cbrt(spacing[0] * spacing[1] * spacing[2]);
  SMSMVector3  boxLower{ { 1e300, 1e300, 1e300 } };
  SMSMVector3  boxUpper{ { -1e300, -1e300, -1e300 } };
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    IndexType index;
    for (unsigned int a = 0; a < 3; ++a)
    {
      index[a] = ((corner >> a) & 1u) ? upper[a] : lower[a];
    }
    Image<unsigned char, 3>::PointType p;
    mask->TransformIndexToPhysicalPoint(index, p);
    for (unsigned int a = 0; a < 3; ++a)
    {
      boxLower[a] = std::min(boxLower[a], p[a] - voxel);
      boxUpper[a] = std::max(boxUpper[a], p[a] + voxel);
    }
  }
  return { boxLower, boxUpper };
}

/** The contacts of the assembled set: each surface mass of a structure with a voxel of another structure of the set
 * in the 3 x 3 x 3 neighbourhood of its sample voxel, paired with that structure's nearest surface mass. */
std::vector<ModelType::Contact>
FindContacts(const ModelType & set, const LabelImageType * sampleLabels)
{
  using PointSetType = PointSet<float, 3>;
  using LocatorType = PointsLocator<PointSetType::PointsContainer>;
  const std::vector<int> labels = set.GetStructureLabels();
  // The surface masses of each structure, and a locator over them.
  std::map<int, std::vector<ModelType::MassIndexType>> surface;
  for (ModelType::MassIndexType i = 0; i < set.GetNumberOfMasses(); ++i)
  {
    const ModelType::SensorGroup & g = set.GetGroups()[set.GetMasses()[i].group];
    if (g.kind == ModelType::GroupKind::Surface)
    {
      surface[g.structure].push_back(i);
    }
  }
  std::map<int, LocatorType::Pointer> locators;
  for (const auto & entry : surface)
  {
    auto points = PointSetType::PointsContainer::New();
    points->Reserve(entry.second.size());
    for (std::size_t k = 0; k < entry.second.size(); ++k)
    {
      points->SetElement(k, set.GetMasses()[entry.second[k]].position);
    }
    auto locator = LocatorType::New();
    locator->SetPoints(points);
    locator->Initialize();
    locators[entry.first] = locator;
  }
  const auto                      region = sampleLabels->GetLargestPossibleRegion();
  std::vector<ModelType::Contact> contacts;
  for (const auto & entry : surface)
  {
    for (const ModelType::MassIndexType i : entry.second)
    {
      const auto &                    position = set.GetMasses()[i].position;
      const LabelImageType::IndexType centre = sampleLabels->TransformPhysicalPointToIndex(position);
      std::vector<int>                touched;
      for (int dz = -1; dz <= 1; ++dz)
      {
        for (int dy = -1; dy <= 1; ++dy)
        {
          for (int dx = -1; dx <= 1; ++dx)
          {
            LabelImageType::IndexType index = centre;
            index[0] += dx;
            index[1] += dy;
            index[2] += dz;
            if (!region.IsInside(index))
            {
              continue;
            }
            const int value = static_cast<int>(sampleLabels->GetPixel(index));
            if (value != 0 && value != entry.first && locators.count(value) != 0 &&
                std::find(touched.begin(), touched.end(), value) == touched.end())
            {
              touched.push_back(value);
            }
          }
        }
      }
      std::sort(touched.begin(), touched.end());
      for (const int other : touched)
      {
        const auto nearest = locators[other]->FindClosestPoint(position);
        contacts.push_back({ i, surface[other][nearest] });
      }
    }
  }
  return contacts;
}
} // namespace

std::vector<int>
SMSMLabelsInImage(const Image<float, 3> * labels, double minimumVolume)
{
  if (labels == nullptr)
  {
    itkGenericExceptionMacro("No label image given.");
  }
  const double     voxel = VoxelVolume(labels);
  std::vector<int> result;
  for (const auto & entry : CountLabels(labels))
  {
    if (entry.second * voxel >= minimumVolume)
    {
      result.push_back(entry.first);
    }
  }
  return result;
}

StableMassSpringModel::Pointer
SMSMGenerateStructureSet(SMSMStructureGeneratorType *        generator,
                         const std::vector<int> &            labels,
                         std::vector<SMSMStructureSummary> * summaries)
{
  if (generator == nullptr || generator->GetSegmentation() == nullptr)
  {
    itkGenericExceptionMacro("No generator, or no sample segmentation given to it.");
  }
  if (labels.size() < 2)
  {
    itkGenericExceptionMacro("A model of several structures needs at least two labels; " << labels.size() << " given.");
  }
  const LabelImageType * segmentation = generator->GetSegmentation();
  const auto             counts = CountLabels(segmentation);
  for (std::size_t s = 0; s < labels.size(); ++s)
  {
    if (counts.count(labels[s]) == 0)
    {
      itkGenericExceptionMacro("The sample segmentation has no voxel of label " << labels[s]
                                                                                << ": give labels it holds.");
    }
    if (std::count(labels.begin(), labels.end(), labels[s]) > 1)
    {
      itkGenericExceptionMacro("The label " << labels[s] << " is given twice: give each structure once.");
    }
  }
  const bool withPlacementImage = generator->GetStorePlacementImage();
  // Each structure places itself with the set, from the union's placement image: its own copy is not needed.
  generator->StorePlacementImageOff();
  std::vector<StableMassSpringModel::Pointer> models;
  std::vector<SMSMStructureSummary>           summary(labels.size());
  for (std::size_t s = 0; s < labels.size(); ++s)
  {
    const auto start = std::chrono::steady_clock::now();
    generator->SetInputObjectLabel(labels[s]);
    try
    {
      generator->Update();
    }
    catch (const ProcessAborted &)
    {
      generator->SetStorePlacementImage(withPlacementImage);
      throw;
    }
    catch (const ExceptionObject & e)
    {
      generator->SetStorePlacementImage(withPlacementImage);
      itkGenericExceptionMacro("Structure " << SMSMStructureName(labels[s]) << ": " << e.GetDescription());
    }
    auto model = StableMassSpringModel::New();
    model->DeepCopy(generator->GetOutput());
    models.push_back(model);
    const auto stats = model->ComputeStatistics();
    summary[s].label = labels[s];
    summary[s].volume = counts.at(labels[s]) * VoxelVolume(segmentation);
    summary[s].sensors = stats.sensors;
    summary[s].springs = stats.springs;
    summary[s].faces = stats.faces;
    summary[s].fidelity = generator->GetFidelity();
    summary[s].seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  generator->SetStorePlacementImage(withPlacementImage);
  auto set = SMSMAssembleStructureSet(models, labels, segmentation, generator->GetIntensityImage(), withPlacementImage);
  for (const ModelType::Contact & c : set->GetContacts())
  {
    const int label = set->GetGroups()[set->GetMasses()[c.first].group].structure;
    for (auto & entry : summary)
    {
      entry.contacts += entry.label == label ? 1 : 0;
    }
  }
  if (summaries != nullptr)
  {
    *summaries = summary;
  }
  return set;
}

StableMassSpringModel::Pointer
SMSMAssembleStructureSet(const std::vector<StableMassSpringModel::Pointer> & models,
                         const std::vector<int> &                            labels,
                         const Image<float, 3> *                             sampleLabels,
                         const Image<float, 3> *                             sampleImage,
                         bool                                                withPlacementImage)
{
  if (models.size() != labels.size() || models.size() < 2 || sampleLabels == nullptr)
  {
    itkGenericExceptionMacro("A model of several structures needs at least two models, one label each, and the "
                             "sample label image.");
  }
  auto set = StableMassSpringModel::New();
  // The set's generation parameters: those every structure shares; each structure keeps its own in its first group.
  ModelType::ParameterMap common = models[0]->GetGenerationParameters();
  for (std::size_t s = 0; s < models.size(); ++s)
  {
    StableMassSpringModel & model = *models[s];
    const auto &            own = model.GetGenerationParameters();
    for (auto it = common.begin(); it != common.end();)
    {
      const auto found = own.find(it->first);
      it = (found == own.end() || found->second != it->second) ? common.erase(it) : std::next(it);
    }
    auto copy = StableMassSpringModel::New();
    copy->DeepCopy(&model);
    copy->RemovePlacementImage();
    const ModelType::ProfileSettings profiles = copy->GetProfileSettings();
    for (std::size_t g = 0; g < copy->GetNumberOfGroups(); ++g)
    {
      ModelType::SensorGroup & group = copy->GetGroup(static_cast<ModelType::GroupIndexType>(g));
      group.structure = labels[s];
      group.name = SMSMStructureName(labels[s]) + " " + group.name;
      std::ostringstream scale;
      scale.precision(17);
      scale << profiles.intensityScale;
      group.parameters[SMSMStructureProfileScaleKey] = scale.str();
      if (g == 0)
      {
        for (const auto & entry : own)
        {
          group.parameters[SMSMStructureParameterPrefix + entry.first] = entry.second;
        }
      }
    }
    const ModelType::ProfileSettings & first = set->GetProfileSettings();
    if (s > 0 &&
        (first.IsEnabled() != profiles.IsEnabled() ||
         (profiles.IsEnabled() && (first.step != profiles.step || first.sigma != profiles.sigma ||
                                   first.halfLength != profiles.halfLength || first.levels != profiles.levels))))
    {
      itkGenericExceptionMacro("The structures' contour profiles were sampled differently (structure "
                               << SMSMStructureName(labels[s])
                               << "); generate every structure with the same settings.");
    }
    set->Append(*copy);
  }
  std::ostringstream list;
  for (std::size_t s = 0; s < labels.size(); ++s)
  {
    list << (s ? "," : "") << labels[s];
  }
  common["generator.structures"] = list.str();
  double fidelity = 1.0;
  for (const auto & model : models)
  {
    const auto found = model->GetGenerationParameters().find("generator.fidelity_dice");
    if (found != model->GetGenerationParameters().end())
    {
      fidelity = std::min(fidelity, std::stod(found->second));
      common["generator.fidelity_dice"] = std::to_string(fidelity);
    }
  }
  set->SetGenerationParameters(common);
  set->SetContacts(FindContacts(*set, sampleLabels));

  if (withPlacementImage)
  {
    // The union of the structures, as the generator's region image (1 inside), gives the placement copies.
    auto union_ = Image<unsigned char, 3>::New();
    union_->CopyInformation(sampleLabels);
    union_->SetRegions(sampleLabels->GetLargestPossibleRegion());
    union_->Allocate();
    const std::size_t n = sampleLabels->GetLargestPossibleRegion().GetNumberOfPixels();
    const float *     in = sampleLabels->GetBufferPointer();
    unsigned char *   out = union_->GetBufferPointer();
    for (std::size_t i = 0; i < n; ++i)
    {
      out[i] =
        (in[i] != 0.0f && std::find(labels.begin(), labels.end(), static_cast<int>(in[i])) != labels.end()) ? 1 : 0;
    }
    const auto box = MaskBox(union_);
    set->SetPlacementImage(SMSMMakePlacementImage(sampleImage, union_, box.first, box.second));
    set->SetPlacementContext(SMSMMakePlacementImage(sampleImage, union_, box.first, box.second, 40, 1.0, 20.0));
  }
  set->Validate();
  return set;
}

} // end namespace itk
