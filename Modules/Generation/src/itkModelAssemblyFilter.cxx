/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkModelAssemblyFilter.h"

#include "detail/itkSMSMAbort.h"
#include "detail/itkSMSMPointLocator.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace itk
{

namespace
{
using ModelType = StableMassSpringModel;
using PointType = ModelType::PointType;
using IndexType = ModelType::MassIndexType;

/** Positions and model indices of one group's masses, with a locator over them. */
struct GroupPoints
{
  std::vector<IndexType> masses;
  SMSMPointLocator       locator;
  double                 spacing{ 0.0 };
};

/** Median distance from each mass to its nearest neighbour in the same group (0 for fewer than 2 masses). */
double
MedianNearestNeighbourSpacing(const std::vector<PointType> & points, const SMSMPointLocator & locator)
{
  if (points.size() < 2)
  {
    return 0.0;
  }
  std::vector<double> distances;
  distances.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    const auto j = locator.FindClosest(points[i], [i](SMSMPointLocator::IndexType k) { return k != i; });
    distances.push_back(points[i].EuclideanDistanceTo(points[j]));
  }
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  return distances[distances.size() / 2];
}

GroupPoints
CollectGroup(const ModelType & model, ModelType::GroupIndexType group)
{
  GroupPoints            result;
  std::vector<PointType> points;
  for (std::size_t i = 0; i < model.GetNumberOfMasses(); ++i)
  {
    if (model.GetMasses()[i].group == group)
    {
      result.masses.push_back(static_cast<IndexType>(i));
      points.push_back(model.GetMasses()[i].position);
    }
  }
  if (points.empty())
  {
    return result;
  }
  // A first locator with a cell size from the bounding box gives the spacing; the final one uses the spacing.
  PointType lo = points.front();
  PointType hi = lo;
  for (const PointType & p : points)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  const double extent = std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-6 });
  const double cell = extent / std::max(1.0, std::cbrt(static_cast<double>(points.size())));
  result.locator.Build(points, cell);
  result.spacing = MedianNearestNeighbourSpacing(points, result.locator);
  if (result.spacing > 0.0)
  {
    result.locator.Build(points, result.spacing);
  }
  return result;
}

/** The springs of a model as ordered pairs of masses, so that a link never duplicates a spring. */
class SpringSet
{
public:
  explicit SpringSet(ModelType * model)
      : m_Model(model)
  {
    for (const auto & s : model->GetSprings())
    {
      m_Pairs.emplace(std::min(s.first, s.second), std::max(s.first, s.second));
    }
  }

  /** Adds the spring a-b unless a == b or the two are joined already; true when added. */
  bool
  Link(IndexType a, IndexType b, double stiffness)
  {
    if (a == b || !m_Pairs.emplace(std::min(a, b), std::max(a, b)).second)
    {
      return false;
    }
    m_Model->AddSpring(a, b, stiffness);
    return true;
  }

private:
  ModelType *                               m_Model;
  std::set<std::pair<IndexType, IndexType>> m_Pairs;
};

/** The links of two volumetric groups: every sensor's closest sensor in the other group is a border sensor, linked
 * to its own closest partner back in the first group when they are at most `adjacency` apart (any distance for 0). */
std::set<std::pair<IndexType, IndexType>>
BorderLinks(const ModelType & model, const GroupPoints & a, const GroupPoints & b, double adjacency)
{
  const auto &                              masses = model.GetMasses();
  std::set<std::pair<IndexType, IndexType>> links;
  for (int direction = 0; direction < 2; ++direction)
  {
    const GroupPoints & from = direction == 0 ? a : b;
    const GroupPoints & to = direction == 0 ? b : a;
    std::set<IndexType> border; // border sensors of `to` (model indices)
    for (IndexType m : from.masses)
    {
      border.insert(to.masses[to.locator.FindClosest(masses[m].position)]);
    }
    for (IndexType s : border)
    {
      const IndexType partner = from.masses[from.locator.FindClosest(masses[s].position)];
      if (masses[s].position.EuclideanDistanceTo(masses[partner].position) <= adjacency || adjacency <= 0.0)
      {
        links.emplace(std::min(s, partner), std::max(s, partner));
      }
    }
  }
  return links;
}

/** The volumetric group that surface group gs links to: the one with the same source label, else the one whose
 * sensors are nearest to the surface's on average; the number of groups when there is none. */
ModelType::GroupIndexType
SurfacePartner(const ModelType &                model,
               const std::vector<GroupPoints> & groups,
               const std::vector<bool> &        volumetric,
               ModelType::GroupIndexType        gs)
{
  const auto numberOfGroups = static_cast<ModelType::GroupIndexType>(groups.size());
  for (ModelType::GroupIndexType gv = 0; gv < numberOfGroups; ++gv)
  {
    if (volumetric[gv] && !groups[gv].masses.empty() &&
        model.GetGroup(gv).sourceLabel == model.GetGroup(gs).sourceLabel)
    {
      return gv;
    }
  }
  const auto &              masses = model.GetMasses();
  ModelType::GroupIndexType partner = numberOfGroups;
  double                    best = NumericTraits<double>::max();
  for (ModelType::GroupIndexType gv = 0; gv < numberOfGroups; ++gv)
  {
    if (!volumetric[gv] || groups[gv].masses.empty())
    {
      continue;
    }
    double sum = 0.0;
    for (IndexType m : groups[gs].masses)
    {
      sum += masses[m].position.EuclideanDistanceTo(
        masses[groups[gv].masses[groups[gv].locator.FindClosest(masses[m].position)]].position);
    }
    if (sum < best)
    {
      best = sum;
      partner = gv;
    }
  }
  return partner;
}
} // namespace

ModelAssemblyFilter::ModelAssemblyFilter()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

ProcessObject::DataObjectPointer
ModelAssemblyFilter::MakeOutput(DataObjectPointerArraySizeType)
{
  return ModelType::New().GetPointer();
}

void
ModelAssemblyFilter::SetInput(unsigned int index, const ModelType * model)
{
  this->ProcessObject::SetNthInput(index, const_cast<ModelType *>(model));
}

void
ModelAssemblyFilter::AddInput(const ModelType * model)
{
  this->SetInput(static_cast<unsigned int>(this->GetNumberOfIndexedInputs()), model);
}

const StableMassSpringModel *
ModelAssemblyFilter::GetInput(unsigned int index) const
{
  return static_cast<const ModelType *>(this->ProcessObject::GetInput(index));
}

StableMassSpringModel *
ModelAssemblyFilter::GetOutput()
{
  return static_cast<ModelType *>(this->ProcessObject::GetOutput(0));
}

void
ModelAssemblyFilter::GenerateData()
{
  ModelType * output = this->GetOutput();
  output->Initialize();
  SMSMUpdateProgressOrAbort(this, 0.0);
  m_NumberOfVolumetricLinks = 0;
  m_NumberOfSurfaceLinks = 0;

  std::ostringstream inputsText;
  for (unsigned int i = 0; i < this->GetNumberOfIndexedInputs(); ++i)
  {
    const ModelType * input = this->GetInput(i);
    if (input == nullptr)
    {
      continue;
    }
    if (input->GetNumberOfMasses() == 0)
    {
      itkExceptionMacro("Submodel " << i << " has no masses; every submodel needs at least one sensor.");
    }
    input->Validate();
    output->Append(*input);
    for (const auto & entry : input->GetGenerationParameters())
    {
      output->SetGenerationParameter(entry.first, entry.second);
    }
  }
  if (output->GetNumberOfMasses() == 0)
  {
    itkExceptionMacro("No submodels to assemble: set at least one input model.");
  }

  const auto               numberOfGroups = static_cast<ModelType::GroupIndexType>(output->GetNumberOfGroups());
  std::vector<GroupPoints> groups(numberOfGroups);
  std::vector<bool>        volumetric(numberOfGroups, false);
  for (ModelType::GroupIndexType g = 0; g < numberOfGroups; ++g)
  {
    groups[g] = CollectGroup(*output, g);
    volumetric[g] = output->GetGroup(g).kind == ModelType::GroupKind::Volumetric;
  }
  SpringSet springs(output);

  // Volumetric groups: border sensors and their closest partners, for every adjacent pair, in group order.
  const std::size_t steps = numberOfGroups * (numberOfGroups - 1) / 2 + numberOfGroups + 1;
  std::size_t       step = 0;
  for (ModelType::GroupIndexType ga = 0; ga < numberOfGroups; ++ga)
  {
    for (ModelType::GroupIndexType gb = ga + 1; gb < numberOfGroups; ++gb)
    {
      SMSMUpdateProgressOrAbort(this, static_cast<double>(++step) / static_cast<double>(steps));
      if (!volumetric[ga] || !volumetric[gb] || groups[ga].masses.empty() || groups[gb].masses.empty())
      {
        continue;
      }
      const double adjacency =
        m_AdjacencyDistance > 0.0 ? m_AdjacencyDistance : 2.5 * std::max(groups[ga].spacing, groups[gb].spacing);
      for (const auto & l : BorderLinks(*output, groups[ga], groups[gb], adjacency))
      {
        m_NumberOfVolumetricLinks += springs.Link(l.first, l.second, m_VolumetricLinkStiffness) ? 1 : 0;
      }
    }
  }

  // Surface groups: every surface sensor to the closest sensor of its volumetric group.
  const auto & masses = output->GetMasses();
  for (ModelType::GroupIndexType gs = 0; gs < numberOfGroups; ++gs)
  {
    if (volumetric[gs] || groups[gs].masses.empty())
    {
      continue;
    }
    const ModelType::GroupIndexType partner = SurfacePartner(*output, groups, volumetric, gs);
    SMSMUpdateProgressOrAbort(this, static_cast<double>(++step) / static_cast<double>(steps));
    if (partner == numberOfGroups)
    {
      // A surface on its own (no volumetric group): nothing to link it to.
      continue;
    }
    for (IndexType m : groups[gs].masses)
    {
      const IndexType closest = groups[partner].masses[groups[partner].locator.FindClosest(masses[m].position)];
      m_NumberOfSurfaceLinks += springs.Link(m, closest, m_SurfaceLinkStiffness) ? 1 : 0;
    }
  }

  output->SetTorsionFrame(m_TorsionFrame);
  output->SetGenerationParameter("assembly.torsion_frame", ToString(m_TorsionFrame));
  output->SetGenerationParameter("assembly.adjacency_distance_mm", std::to_string(m_AdjacencyDistance));
  output->SetGenerationParameter("assembly.volumetric_link_stiffness", std::to_string(m_VolumetricLinkStiffness));
  output->SetGenerationParameter("assembly.surface_link_stiffness", std::to_string(m_SurfaceLinkStiffness));
  output->Anchor();
  output->Validate();
  this->UpdateProgress(1.0f);
}

void
ModelAssemblyFilter::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "AdjacencyDistance: " << m_AdjacencyDistance << std::endl;
  os << indent << "VolumetricLinkStiffness: " << m_VolumetricLinkStiffness << std::endl;
  os << indent << "SurfaceLinkStiffness: " << m_SurfaceLinkStiffness << std::endl;
  os << indent << "TorsionFrame: " << m_TorsionFrame << std::endl;
  os << indent << "NumberOfVolumetricLinks: " << m_NumberOfVolumetricLinks << std::endl;
  os << indent << "NumberOfSurfaceLinks: " << m_NumberOfSurfaceLinks << std::endl;
}

} // end namespace itk
