/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkDelaunaySpringFilter_hxx
#define itkDelaunaySpringFilter_hxx

#include "itkDelaunaySpringFilter.h"

#include "itkMultiThreaderBase.h"
#include "detail/itkSMSMAbort.h"
#include "detail/itkSMSMDelaunay.h"
#include "detail/itkSMSMUnionFind.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numeric>
#include <sstream>
#include <tuple>

namespace itk
{

namespace DelaunaySpringDetail
{
inline std::string
ToText(double value)
{
  std::ostringstream os;
  os << std::setprecision(10) << value;
  return os.str();
}

} // namespace DelaunaySpringDetail

template <typename TLabelImage>
DelaunaySpringFilter<TLabelImage>::DelaunaySpringFilter()
{
  this->AddRequiredInputName("Model", 0);
  this->AddOptionalInputName("RegionImage", 1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

template <typename TLabelImage>
DataObject::Pointer
DelaunaySpringFilter<TLabelImage>::MakeOutput(DataObjectPointerArraySizeType)
{
  return ModelType::New().GetPointer();
}

template <typename TLabelImage>
auto
DelaunaySpringFilter<TLabelImage>::GetOutput() -> ModelType *
{
  return itkDynamicCastInDebugMode<ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TLabelImage>
auto
DelaunaySpringFilter<TLabelImage>::GetOutput() const -> const ModelType *
{
  return itkDynamicCastInDebugMode<const ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TLabelImage>
bool
DelaunaySpringFilter<TLabelImage>::SegmentInRegion(const LabelImageType * image,
                                                   LabelPixelType         label,
                                                   double                 step,
                                                   const PointType &      a,
                                                   const PointType &      b) const
{
  const double length = a.EuclideanDistanceTo(b);
  const auto   samples = static_cast<std::size_t>(std::ceil(length / step));
  const auto   region = image->GetBufferedRegion();
  for (std::size_t k = 0; k <= samples; ++k)
  {
    const double t = samples > 0 ? static_cast<double>(k) / static_cast<double>(samples) : 0.0;
    PointType    p;
    for (unsigned int d = 0; d < 3; ++d)
    {
      p[d] = a[d] + t * (b[d] - a[d]);
    }
    const auto index = image->TransformPhysicalPointToIndex(p);
    if (!region.IsInside(index) || image->GetPixel(index) != label)
    {
      return false;
    }
  }
  return true;
}

template <typename TLabelImage>
void
DelaunaySpringFilter<TLabelImage>::GenerateData()
{
  using namespace DelaunaySpringDetail;
  const ModelType * input = this->GetModel();
  if (input == nullptr)
  {
    itkExceptionMacro("No input model: call SetInput() with the output of SensorCentroidThinningFilter.");
  }
  if (input->GetNumberOfGroups() != 1)
  {
    itkExceptionMacro("The input model has " << input->GetNumberOfGroups()
                                             << " sensor groups; DelaunaySpringFilter links one volumetric "
                                                "submodel (one group) at a time.");
  }
  if (input->GetNumberOfSprings() > 0 || input->GetNumberOfFaces() > 0)
  {
    itkExceptionMacro("The input model already has " << input->GetNumberOfSprings() << " springs and "
                                                     << input->GetNumberOfFaces()
                                                     << " faces; DelaunaySpringFilter expects masses only (the "
                                                        "output of SensorCentroidThinningFilter).");
  }
  const std::size_t n = input->GetNumberOfMasses();
  if (n == 0)
  {
    itkExceptionMacro("The input model has no masses.");
  }
  m_NumberOfDelaunayEdges = 0;
  m_NumberOfLongEdgesPruned = 0;
  m_NumberOfOutsideEdgesPruned = 0;
  m_NumberOfEdgesRestored = 0;
  m_NumberOfEdgesAddedForDegree = 0;
  SMSMUpdateProgressOrAbort(this, 0.0);

  std::vector<PointType> points(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    points[i] = input->GetMass(static_cast<ModelType::MassIndexType>(i)).position;
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(points[i][d]))
      {
        itkExceptionMacro("Mass " << i << " has a non-finite position " << points[i] << ".");
      }
    }
  }
  {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{ 0 });
    const auto less = [&](std::size_t a, std::size_t b) {
      return std::lexicographical_compare(points[a].Begin(), points[a].End(), points[b].Begin(), points[b].End()) ||
             (points[a] == points[b] && a < b);
    };
    std::sort(order.begin(), order.end(), less);
    for (std::size_t k = 1; k < n; ++k)
    {
      if (points[order[k]] == points[order[k - 1]])
      {
        itkExceptionMacro("Masses " << order[k - 1] << " and " << order[k] << " are both at " << points[order[k]]
                                    << "; a spring cannot join coincident masses. Merge them first.");
      }
    }
  }

  // Region image and label.
  const LabelImageType * regionImage = this->GetRegionImage();
  const LabelPixelType   label =
    m_RegionLabelSet ? m_RegionLabel : static_cast<LabelPixelType>(input->GetGroup(0).sourceLabel);
  double step = 0.0;
  if (regionImage != nullptr)
  {
    const auto spacing = regionImage->GetSpacing();
    step = 0.5 * std::min({ spacing[0], spacing[1], spacing[2] });
    bool any = false;
    for (std::size_t i = 0; i < n && !any; ++i)
    {
      const auto index = regionImage->TransformPhysicalPointToIndex(points[i]);
      any = regionImage->GetBufferedRegion().IsInside(index) && regionImage->GetPixel(index) == label;
    }
    if (!any)
    {
      itkExceptionMacro("No mass lies in region label "
                        << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(label)
                        << " of the region image; give the region image and label the sensors were made from.");
    }
  }

  // Candidates: the Delaunay edges.
  const std::vector<EdgeType> edges = SMSMDelaunayEdges(points);
  const std::size_t           m = edges.size();
  m_NumberOfDelaunayEdges = m;
  SMSMUpdateProgressOrAbort(this, 0.4);
  std::vector<double> length(m);
  std::vector<double> localSpacing(n, std::numeric_limits<double>::infinity());
  for (std::size_t e = 0; e < m; ++e)
  {
    length[e] = points[edges[e].first].EuclideanDistanceTo(points[edges[e].second]);
    localSpacing[edges[e].first] = std::min(localSpacing[edges[e].first], length[e]);
    localSpacing[edges[e].second] = std::min(localSpacing[edges[e].second], length[e]);
  }
  std::vector<char> outside(m, 0);
  std::atomic<bool> aborted{ false };
  if (regionImage != nullptr)
  {
    this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
    this->GetMultiThreader()->ParallelizeArray(
      0,
      m,
      [&](SizeValueType e) {
        if ((e & 255U) == 0 && this->GetAbortGenerateData())
        {
          aborted = true;
        }
        if (aborted.load(std::memory_order_relaxed))
        {
          return;
        }
        outside[e] =
          this->SegmentInRegion(regionImage, label, step, points[edges[e].first], points[edges[e].second]) ? 0 : 1;
      },
      nullptr);
  }
  SMSMUpdateProgressOrAbort(this, 0.7);

  std::vector<char> kept(m, 0);
  const bool        absolute = m_MaximumSpringLength > 0.0;
  for (std::size_t e = 0; e < m; ++e)
  {
    const double local = 0.5 * (localSpacing[edges[e].first] + localSpacing[edges[e].second]);
    const bool   tooLong = length[e] > m_PruneFactor * local || (absolute && length[e] > m_MaximumSpringLength);
    if (tooLong)
    {
      ++m_NumberOfLongEdgesPruned;
    }
    else if (outside[e])
    {
      ++m_NumberOfOutsideEdgesPruned;
    }
    kept[e] = !tooLong && !outside[e];
  }

  // Connectivity: Kruskal over the pruned edges, inside the region first, then any.
  SMSMUnionFind sets(n);
  std::size_t   components = n;
  for (std::size_t e = 0; e < m; ++e)
  {
    if (kept[e] && sets.Unite(edges[e].first, edges[e].second))
    {
      --components;
    }
  }
  const auto byOutsideLength = [&](std::size_t a, std::size_t b) {
    return std::make_tuple(outside[a], length[a], edges[a]) < std::make_tuple(outside[b], length[b], edges[b]);
  };
  if (components > 1)
  {
    std::vector<std::size_t> candidates;
    for (std::size_t e = 0; e < m; ++e)
    {
      if (!kept[e])
      {
        candidates.push_back(e);
      }
    }
    std::sort(candidates.begin(), candidates.end(), byOutsideLength);
    for (const std::size_t e : candidates)
    {
      if (components == 1)
      {
        break;
      }
      if (sets.Unite(edges[e].first, edges[e].second))
      {
        kept[e] = 1;
        --components;
        ++m_NumberOfEdgesRestored;
      }
    }
  }

  // Minimum degree: the shortest remaining in-region edges of each mass with too few springs.
  std::vector<unsigned int> degree(n, 0);
  std::vector<std::size_t>  incidentStart(n + 1, 0);
  for (std::size_t e = 0; e < m; ++e)
  {
    degree[edges[e].first] += kept[e];
    degree[edges[e].second] += kept[e];
    ++incidentStart[edges[e].first + 1];
    ++incidentStart[edges[e].second + 1];
  }
  std::partial_sum(incidentStart.begin(), incidentStart.end(), incidentStart.begin());
  std::vector<std::size_t> incident(2 * m);
  {
    std::vector<std::size_t> fill(incidentStart.begin(), incidentStart.end() - 1);
    for (std::size_t e = 0; e < m; ++e)
    {
      incident[fill[edges[e].first]++] = e;
      incident[fill[edges[e].second]++] = e;
    }
  }
  for (std::size_t i = 0; i < n && m_MinimumDegree > 0; ++i)
  {
    if (degree[i] >= m_MinimumDegree)
    {
      continue;
    }
    std::vector<std::size_t> candidates;
    for (std::size_t k = incidentStart[i]; k < incidentStart[i + 1]; ++k)
    {
      const std::size_t e = incident[k];
      if (!kept[e] && !outside[e] && !(absolute && length[e] > m_MaximumSpringLength))
      {
        candidates.push_back(e);
      }
    }
    std::sort(candidates.begin(), candidates.end(), byOutsideLength);
    for (std::size_t k = 0; k < candidates.size() && degree[i] < m_MinimumDegree; ++k)
    {
      const std::size_t e = candidates[k];
      kept[e] = 1;
      ++degree[edges[e].first];
      ++degree[edges[e].second];
      ++m_NumberOfEdgesAddedForDegree;
    }
  }
  SMSMUpdateProgressOrAbort(this, 0.9);

  // Output: the input's masses and group, plus the springs, anchored.
  ModelType * output = this->GetOutput();
  output->DeepCopy(input);
  std::size_t springs = 0;
  for (std::size_t e = 0; e < m; ++e)
  {
    if (kept[e])
    {
      output->AddSpring(edges[e].first, edges[e].second, m_Stiffness);
      ++springs;
    }
  }
  output->Anchor();
  auto & parameters = output->GetGroup(0).parameters;
  parameters["PruneFactor"] = ToText(m_PruneFactor);
  parameters["MaximumSpringLength"] = ToText(m_MaximumSpringLength);
  parameters["MinimumDegree"] = std::to_string(m_MinimumDegree);
  parameters["Stiffness"] = ToText(m_Stiffness);
  parameters["SpringRegionLabel"] =
    regionImage != nullptr ? std::to_string(static_cast<typename NumericTraits<LabelPixelType>::PrintType>(label))
                           : std::string("none");
  parameters["DelaunayEdges"] = std::to_string(m_NumberOfDelaunayEdges);
  parameters["PrunedLong"] = std::to_string(m_NumberOfLongEdgesPruned);
  parameters["PrunedOutside"] = std::to_string(m_NumberOfOutsideEdgesPruned);
  parameters["RestoredForConnectivity"] = std::to_string(m_NumberOfEdgesRestored);
  parameters["AddedForDegree"] = std::to_string(m_NumberOfEdgesAddedForDegree);
  parameters["Springs"] = std::to_string(springs);
  output->Validate();
  this->UpdateProgress(1.0f);
}

template <typename TLabelImage>
void
DelaunaySpringFilter<TLabelImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "RegionLabel: " << static_cast<typename NumericTraits<LabelPixelType>::PrintType>(m_RegionLabel)
     << (m_RegionLabelSet ? "" : " (not set: the input group's source label is used)") << std::endl;
  os << indent << "RegionLabelSet: " << (m_RegionLabelSet ? "true" : "false") << std::endl;
  os << indent << "PruneFactor: " << m_PruneFactor << std::endl;
  os << indent << "MaximumSpringLength: " << m_MaximumSpringLength << std::endl;
  os << indent << "MinimumDegree: " << m_MinimumDegree << std::endl;
  os << indent << "Stiffness: " << m_Stiffness << std::endl;
  os << indent << "NumberOfDelaunayEdges: " << m_NumberOfDelaunayEdges << std::endl;
  os << indent << "NumberOfLongEdgesPruned: " << m_NumberOfLongEdgesPruned << std::endl;
  os << indent << "NumberOfOutsideEdgesPruned: " << m_NumberOfOutsideEdgesPruned << std::endl;
  os << indent << "NumberOfEdgesRestored: " << m_NumberOfEdgesRestored << std::endl;
  os << indent << "NumberOfEdgesAddedForDegree: " << m_NumberOfEdgesAddedForDegree << std::endl;
}

} // end namespace itk

#endif
