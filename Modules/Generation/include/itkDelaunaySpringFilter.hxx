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
  const ModelType * input = this->GetModel();
  if (input == nullptr)
  {
    itkExceptionMacro("No input model: call SetInput() with the output of SensorCentroidThinningFilter.");
  }
  m_NumberOfDelaunayEdges = 0;
  m_NumberOfLongEdgesPruned = 0;
  m_NumberOfOutsideEdgesPruned = 0;
  m_NumberOfEdgesRestored = 0;
  m_NumberOfEdgesAddedForDegree = 0;
  const std::vector<PointType> points = this->CheckedPositions(input);
  SMSMUpdateProgressOrAbort(this, 0.0);
  const LabelImageType * regionImage = this->GetRegionImage();
  const LabelPixelType   label =
    m_RegionLabelSet ? m_RegionLabel : static_cast<LabelPixelType>(input->GetGroup(0).sourceLabel);
  const double step = this->RegionStep(regionImage, label, points);

  Edges edges;
  edges.edges = SMSMDelaunayEdges(points);
  m_NumberOfDelaunayEdges = edges.edges.size();
  SMSMUpdateProgressOrAbort(this, 0.4);
  this->MarkOutsideEdges(regionImage, label, step, points, edges);
  SMSMUpdateProgressOrAbort(this, 0.7);
  this->PruneEdges(points, edges);
  this->RestoreConnectivity(points.size(), edges);
  this->AddEdgesForDegree(points.size(), edges);
  SMSMUpdateProgressOrAbort(this, 0.9);
  this->FillOutput(input, edges, regionImage, label);
  this->UpdateProgress(1.0f);
}

/** The masses' positions: one group of masses without springs or faces, finite and pairwise distinct. */
template <typename TLabelImage>
auto
DelaunaySpringFilter<TLabelImage>::CheckedPositions(const ModelType * input) const -> std::vector<PointType>
{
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
  return points;
}

/** The sampling step of the in-region test (half the smallest spacing; 0 without a region image), after checking
 * that some mass lies in the region. */
template <typename TLabelImage>
double
DelaunaySpringFilter<TLabelImage>::RegionStep(const LabelImageType *         regionImage,
                                              LabelPixelType                 label,
                                              const std::vector<PointType> & points) const
{
  if (regionImage == nullptr)
  {
    return 0.0;
  }
  const auto spacing = regionImage->GetSpacing();
  bool       any = false;
  for (std::size_t i = 0; i < points.size() && !any; ++i)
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
  return 0.5 * std::min({ spacing[0], spacing[1], spacing[2] });
}

/** The edges' lengths, and which edges leave the region (in parallel, every edge alone). */
template <typename TLabelImage>
void
DelaunaySpringFilter<TLabelImage>::MarkOutsideEdges(const LabelImageType *         regionImage,
                                                    LabelPixelType                 label,
                                                    double                         step,
                                                    const std::vector<PointType> & points,
                                                    Edges &                        edges)
{
  const std::size_t m = edges.edges.size();
  edges.length.resize(m);
  for (std::size_t e = 0; e < m; ++e)
  {
    edges.length[e] = points[edges.edges[e].first].EuclideanDistanceTo(points[edges.edges[e].second]);
  }
  edges.outside.assign(m, 0);
  if (regionImage == nullptr)
  {
    return;
  }
  std::atomic<bool> aborted{ false };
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
      const auto & edge = edges.edges[e];
      edges.outside[e] =
        this->SegmentInRegion(regionImage, label, step, points[edge.first], points[edge.second]) ? 0 : 1;
    },
    nullptr);
}

/** Keeps the edges no longer than the prune factor times the mean local spacing of their ends (the shortest edge at
 * each mass) nor than the maximum spring length, and inside the region. */
template <typename TLabelImage>
void
DelaunaySpringFilter<TLabelImage>::PruneEdges(const std::vector<PointType> & points, Edges & edges)
{
  const std::size_t   m = edges.edges.size();
  std::vector<double> localSpacing(points.size(), std::numeric_limits<double>::infinity());
  for (std::size_t e = 0; e < m; ++e)
  {
    localSpacing[edges.edges[e].first] = std::min(localSpacing[edges.edges[e].first], edges.length[e]);
    localSpacing[edges.edges[e].second] = std::min(localSpacing[edges.edges[e].second], edges.length[e]);
  }
  edges.kept.assign(m, 0);
  const bool absolute = m_MaximumSpringLength > 0.0;
  for (std::size_t e = 0; e < m; ++e)
  {
    const double local = 0.5 * (localSpacing[edges.edges[e].first] + localSpacing[edges.edges[e].second]);
    const bool   tooLong =
      edges.length[e] > m_PruneFactor * local || (absolute && edges.length[e] > m_MaximumSpringLength);
    if (tooLong)
    {
      ++m_NumberOfLongEdgesPruned;
    }
    else if (edges.outside[e])
    {
      ++m_NumberOfOutsideEdgesPruned;
    }
    edges.kept[e] = !tooLong && !edges.outside[e];
  }
}

namespace DelaunaySpringDetail
{
/** The order in which pruned edges come back: inside the region first, then the shorter, then by their ends. */
template <typename TEdges>
std::vector<std::size_t>
ByOutsideLength(std::vector<std::size_t> candidates, const TEdges & edges)
{
  std::sort(candidates.begin(), candidates.end(), [&](std::size_t a, std::size_t b) {
    return std::make_tuple(edges.outside[a], edges.length[a], edges.edges[a]) <
           std::make_tuple(edges.outside[b], edges.length[b], edges.edges[b]);
  });
  return candidates;
}
} // namespace DelaunaySpringDetail

/** Connectivity: Kruskal over the kept edges, then the pruned ones (inside the region first, shortest first) until
 * the masses form one component. */
template <typename TLabelImage>
void
DelaunaySpringFilter<TLabelImage>::RestoreConnectivity(std::size_t numberOfMasses, Edges & edges)
{
  const std::size_t m = edges.edges.size();
  SMSMUnionFind     sets(numberOfMasses);
  std::size_t       components = numberOfMasses;
  for (std::size_t e = 0; e < m; ++e)
  {
    if (edges.kept[e] && sets.Unite(edges.edges[e].first, edges.edges[e].second))
    {
      --components;
    }
  }
  if (components <= 1)
  {
    return;
  }
  std::vector<std::size_t> candidates;
  for (std::size_t e = 0; e < m; ++e)
  {
    if (!edges.kept[e])
    {
      candidates.push_back(e);
    }
  }
  for (const std::size_t e : DelaunaySpringDetail::ByOutsideLength(std::move(candidates), edges))
  {
    if (components == 1)
    {
      break;
    }
    if (sets.Unite(edges.edges[e].first, edges.edges[e].second))
    {
      edges.kept[e] = 1;
      --components;
      ++m_NumberOfEdgesRestored;
    }
  }
}

/** Minimum degree: the shortest remaining in-region edges of each mass with too few springs. */
template <typename TLabelImage>
void
DelaunaySpringFilter<TLabelImage>::AddEdgesForDegree(std::size_t numberOfMasses, Edges & edges)
{
  const std::size_t         m = edges.edges.size();
  const bool                absolute = m_MaximumSpringLength > 0.0;
  std::vector<unsigned int> degree(numberOfMasses, 0);
  std::vector<std::size_t>  incidentStart(numberOfMasses + 1, 0);
  for (std::size_t e = 0; e < m; ++e)
  {
    degree[edges.edges[e].first] += edges.kept[e];
    degree[edges.edges[e].second] += edges.kept[e];
    ++incidentStart[edges.edges[e].first + 1];
    ++incidentStart[edges.edges[e].second + 1];
  }
  std::partial_sum(incidentStart.begin(), incidentStart.end(), incidentStart.begin());
  std::vector<std::size_t> incident(2 * m);
  std::vector<std::size_t> fill(incidentStart.begin(), incidentStart.end() - 1);
  for (std::size_t e = 0; e < m; ++e)
  {
    incident[fill[edges.edges[e].first]++] = e;
    incident[fill[edges.edges[e].second]++] = e;
  }
  for (std::size_t i = 0; i < numberOfMasses && m_MinimumDegree > 0; ++i)
  {
    if (degree[i] >= m_MinimumDegree)
    {
      continue;
    }
    std::vector<std::size_t> candidates;
    for (std::size_t k = incidentStart[i]; k < incidentStart[i + 1]; ++k)
    {
      const std::size_t e = incident[k];
      if (!edges.kept[e] && !edges.outside[e] && !(absolute && edges.length[e] > m_MaximumSpringLength))
      {
        candidates.push_back(e);
      }
    }
    candidates = DelaunaySpringDetail::ByOutsideLength(std::move(candidates), edges);
    for (std::size_t k = 0; k < candidates.size() && degree[i] < m_MinimumDegree; ++k)
    {
      const std::size_t e = candidates[k];
      edges.kept[e] = 1;
      ++degree[edges.edges[e].first];
      ++degree[edges.edges[e].second];
      ++m_NumberOfEdgesAddedForDegree;
    }
  }
}

/** The output: the input's masses and group, plus the kept edges as springs, anchored, with the parameters. */
template <typename TLabelImage>
void
DelaunaySpringFilter<TLabelImage>::FillOutput(const ModelType *      input,
                                              const Edges &          edges,
                                              const LabelImageType * regionImage,
                                              LabelPixelType         label)
{
  using DelaunaySpringDetail::ToText;
  ModelType * output = this->GetOutput();
  output->DeepCopy(input);
  std::size_t springs = 0;
  for (std::size_t e = 0; e < edges.edges.size(); ++e)
  {
    if (edges.kept[e])
    {
      output->AddSpring(edges.edges[e].first, edges.edges[e].second, m_Stiffness);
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
