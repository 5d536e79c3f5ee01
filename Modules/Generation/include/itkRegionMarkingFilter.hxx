/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRegionMarkingFilter_hxx
#define itkRegionMarkingFilter_hxx

#include "itkRegionMarkingFilter.h"
#include "itkSMSMBinaryInput.h"
#include "itkSMSMConvexHull.h"
#include "itkMultiThreaderBase.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace itk
{

template <typename TInputImage, typename TOutputImage>
RegionMarkingFilter<TInputImage, TOutputImage>::RegionMarkingFilter()
{
  this->SetNumberOfRequiredInputs(1);
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * input = const_cast<TInputImage *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::EnlargeOutputRequestedRegion(DataObject * output)
{
  Superclass::EnlargeOutputRequestedRegion(output);
  output->SetRequestedRegionToLargestPossibleRegion();
}

template <typename TInputImage, typename TOutputImage>
auto
RegionMarkingFilter<TInputImage, TOutputImage>::RemoveSmallComponents(std::uint8_t * labels,
                                                                      std::uint8_t   label,
                                                                      double         progressStart,
                                                                      double         progressEnd) -> ComponentCount
{
  ComponentCount      count;
  const SizeValueType total = m_PaddedTotal;
  const auto          visited = static_cast<std::uint8_t>(label | VisitedBit);

  // Neighbour offsets in the padded buffer: the 6 face neighbours, or all 26.
  std::vector<std::ptrdiff_t> offsets;
  for (int dk = -1; dk <= 1; ++dk)
  {
    for (int dj = -1; dj <= 1; ++dj)
    {
      for (int di = -1; di <= 1; ++di)
      {
        const int manhattan = std::abs(di) + std::abs(dj) + std::abs(dk);
        if (manhattan == 1 || (m_FullyConnected && manhattan > 1))
        {
          offsets.push_back(di + dj * static_cast<std::ptrdiff_t>(m_PaddedStride[1]) +
                            dk * static_cast<std::ptrdiff_t>(m_PaddedStride[2]));
        }
      }
    }
  }

  // Breadth-first labelling in memory order; a visited voxel of the component carries VisitedBit. The list of
  // the current component's voxels is also the queue. Guard voxels never equal a label.
  std::vector<std::uint32_t> component;
  const double               voxelVolume = m_VoxelVolume;
  const double               minimumVolume = m_MinimumComponentVolume;
  SizeValueType              nextProgress = 0;
  const SizeValueType        progressStep = std::max<SizeValueType>(1, total / 50);
  for (SizeValueType seed = 0; seed < total; ++seed)
  {
    if (seed >= nextProgress)
    {
      this->UpdateProgress(static_cast<float>(
        progressStart + (progressEnd - progressStart) * static_cast<double>(seed) / static_cast<double>(total)));
      nextProgress += progressStep;
    }
    if (labels[seed] != label)
    {
      continue;
    }
    component.clear();
    component.push_back(static_cast<std::uint32_t>(seed));
    labels[seed] = visited;
    for (std::size_t head = 0; head < component.size(); ++head)
    {
      const std::ptrdiff_t v = component[head];
      for (const std::ptrdiff_t o : offsets)
      {
        const std::ptrdiff_t w = v + o;
        if (labels[w] == label)
        {
          labels[w] = visited;
          component.push_back(static_cast<std::uint32_t>(w));
        }
      }
    }
    count.largestVoxels = std::max<SizeValueType>(count.largestVoxels, component.size());
    if (static_cast<double>(component.size()) * voxelVolume < minimumVolume)
    {
      for (const std::uint32_t v : component)
      {
        labels[v] = static_cast<std::uint8_t>(BackgroundLabel);
      }
      ++count.removed;
      count.removedVoxels += component.size();
    }
    else
    {
      ++count.kept;
    }
  }
  for (SizeValueType v = 0; v < total; ++v)
  {
    if (labels[v] == visited)
    {
      labels[v] = label;
    }
  }
  return count;
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::MarkFilledRegion(std::uint8_t * labels)
{
  const SizeValueType  n0 = m_Size[0];
  const SizeValueType  n1 = m_Size[1];
  const SizeValueType  n2 = m_Size[2];
  const SizeValueType  total = m_PaddedTotal;
  const auto           background = static_cast<std::uint8_t>(BackgroundLabel);
  const auto           outside = static_cast<std::uint8_t>(BackgroundLabel | VisitedBit);
  const std::ptrdiff_t offsets[6] = { -1,
                                      1,
                                      -static_cast<std::ptrdiff_t>(m_PaddedStride[1]),
                                      static_cast<std::ptrdiff_t>(m_PaddedStride[1]),
                                      -static_cast<std::ptrdiff_t>(m_PaddedStride[2]),
                                      static_cast<std::ptrdiff_t>(m_PaddedStride[2]) };

  // Flood the background from the image border (the border counts as outside) with face connectivity;
  // flooded voxels carry VisitedBit.
  std::vector<std::uint32_t> queue;
  const auto                 push = [&](SizeValueType v) {
    if (labels[v] == background)
    {
      labels[v] = outside;
      queue.push_back(static_cast<std::uint32_t>(v));
    }
  };
  for (SizeValueType k = 0; k < n2; ++k)
  {
    for (SizeValueType j = 0; j < n1; ++j)
    {
      const bool          borderLine = (k == 0 || k + 1 == n2 || j == 0 || j + 1 == n1);
      const SizeValueType line = this->PaddedIndex(0, j, k);
      if (borderLine)
      {
        for (SizeValueType i = 0; i < n0; ++i)
        {
          push(line + i);
        }
      }
      else
      {
        push(line);
        push(line + n0 - 1);
      }
    }
  }
  for (std::size_t head = 0; head < queue.size(); ++head)
  {
    const std::ptrdiff_t v = queue[head];
    for (const std::ptrdiff_t o : offsets)
    {
      push(static_cast<SizeValueType>(v + o));
    }
  }
  for (SizeValueType v = 0; v < total; ++v)
  {
    if (labels[v] == background)
    {
      labels[v] = static_cast<std::uint8_t>(InnerLabel);
    }
    else if (labels[v] == outside)
    {
      labels[v] = background;
    }
  }
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::MarkHullRegion(std::uint8_t * labels, const ImageBase<3> * geometry)
{
  const SizeValueType n0 = m_Size[0];
  const SizeValueType n1 = m_Size[1];
  const SizeValueType n2 = m_Size[2];
  const auto          object = static_cast<std::uint8_t>(ObjectLabel);
  const auto          background = static_cast<std::uint8_t>(BackgroundLabel);

  // Voxel centre of grid position (i, j, k): origin + D * diag(spacing) * (start + (i, j, k)).
  const auto &                         direction = geometry->GetDirection();
  const auto &                         spacing = geometry->GetSpacing();
  const auto &                         origin = geometry->GetOrigin();
  const ImageBase<3>::IndexType        start = geometry->GetLargestPossibleRegion().GetIndex();
  std::array<std::array<double, 3>, 3> m; // m[row][column]
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      m[r][c] = direction[r][c] * spacing[c];
    }
  }
  const auto centre = [&](double i, double j, double k) {
    const double          g[3] = { static_cast<double>(start[0]) + i,
                                   static_cast<double>(start[1]) + j,
                                   static_cast<double>(start[2]) + k };
    std::array<double, 3> p;
    for (unsigned int r = 0; r < 3; ++r)
    {
      p[r] = origin[r] + m[r][0] * g[0] + m[r][1] * g[1] + m[r][2] * g[2];
    }
    return p;
  };

  // The hull of all object voxel centres is the hull of the first and last object voxel of each grid line.
  std::vector<std::array<double, 3>> points;
  SizeValueType                      jMin = n1, jMax = 0, kMin = n2, kMax = 0;
  for (SizeValueType k = 0; k < n2; ++k)
  {
    for (SizeValueType j = 0; j < n1; ++j)
    {
      const std::uint8_t * line = labels + this->PaddedIndex(0, j, k);
      SizeValueType        first = 0;
      while (first < n0 && line[first] != object)
      {
        ++first;
      }
      if (first == n0)
      {
        continue;
      }
      SizeValueType last = n0 - 1;
      while (line[last] != object)
      {
        --last;
      }
      points.push_back(centre(static_cast<double>(first), static_cast<double>(j), static_cast<double>(k)));
      if (last != first)
      {
        points.push_back(centre(static_cast<double>(last), static_cast<double>(j), static_cast<double>(k)));
      }
      jMin = std::min(jMin, j);
      jMax = std::max(jMax, j);
      kMin = std::min(kMin, k);
      kMax = std::max(kMax, k);
    }
  }
  this->UpdateProgress(0.5f);
  const SMSMConvexHull3D hull = SMSMComputeConvexHull3D(points);
  m_NumberOfHullPlanes = hull.planes.size();
  this->UpdateProgress(0.6f);
  if (hull.dimension < 3 || hull.planes.empty())
  {
    return; // A flat (or thinner) object encloses no volume.
  }

  // Each line of voxels along the first index axis, p(t) = p0 + t d (t: first index), is inside the hull for
  // t in the intersection of the intervals n.(p0 + t d) <= c + tolerance over all facet planes. The hull of
  // voxel centres lies within the object's lines [jMin, jMax] x [kMin, kMax] (j and k are affine in space).
  const double                       tolerance = 1e-6 * std::min({ spacing[0], spacing[1], spacing[2] });
  const std::array<double, 3>        d{ m[0][0], m[1][0], m[2][0] };
  std::vector<std::array<double, 2>> planeDirection(hull.planes.size()); // {n.d, c + tolerance}
  for (std::size_t p = 0; p < hull.planes.size(); ++p)
  {
    const auto & q = hull.planes[p];
    planeDirection[p] = { q[0] * d[0] + q[1] * d[1] + q[2] * d[2], q[3] + tolerance };
  }
  const double parallel = 1e-12 * spacing[0];
  const auto   markSlice = [&](SizeValueType k) {
    for (SizeValueType j = jMin; j <= jMax; ++j)
    {
      const std::array<double, 3> p0 = centre(0.0, static_cast<double>(j), static_cast<double>(k));
      double                      tMin = 0.0;
      double                      tMax = static_cast<double>(n0 - 1);
      for (std::size_t p = 0; p < hull.planes.size() && tMin <= tMax; ++p)
      {
        const auto & q = hull.planes[p];
        const double a = planeDirection[p][0];
        const double b = planeDirection[p][1] - (q[0] * p0[0] + q[1] * p0[1] + q[2] * p0[2]);
        if (std::abs(a) <= parallel)
        {
          if (b < 0.0)
          {
            tMax = -1.0; // The line runs outside this plane.
          }
        }
        else if (a > 0.0)
        {
          tMax = std::min(tMax, b / a);
        }
        else
        {
          tMin = std::max(tMin, b / a);
        }
      }
      if (!(tMin <= tMax) || tMax < 0.0)
      {
        continue;
      }
      const auto     first = static_cast<SizeValueType>(std::ceil(tMin));
      const auto     last = std::min<SizeValueType>(n0 - 1, static_cast<SizeValueType>(std::floor(tMax)));
      std::uint8_t * line = labels + this->PaddedIndex(0, j, k);
      for (SizeValueType i = first; i <= last; ++i)
      {
        if (line[i] == background)
        {
          line[i] = static_cast<std::uint8_t>(InnerLabel);
        }
      }
    }
  };
  // Slices are independent and write disjoint voxels: the result does not depend on the number of threads.
  this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  this->GetMultiThreader()->ParallelizeArray(
    kMin, kMax + 1, [&](SizeValueType k) { markSlice(k); }, nullptr);
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::GenerateData()
{
  const std::string who = "RegionMarkingFilter";
  m_NumberOfObjectVoxels = 0;
  m_NumberOfInnerVoxels = 0;
  m_NumberOfObjectComponents = 0;
  m_NumberOfInnerComponents = 0;
  m_NumberOfRemovedObjectComponents = 0;
  m_NumberOfRemovedInnerComponents = 0;
  m_NumberOfRemovedObjectVoxels = 0;
  m_NumberOfRemovedInnerVoxels = 0;
  m_NumberOfHullPlanes = 0;
  this->UpdateProgress(0.0f);

  if (!(m_MinimumComponentVolume >= 0.0))
  {
    itkExceptionMacro("The minimum component volume must be a number >= 0 mm^3, not " << m_MinimumComponentVolume
                                                                                      << ".");
  }
  const TInputImage *             input = this->GetInput();
  typename MaskImageType::Pointer mask =
    SMSMExtractObjectMask<TInputImage, MaskImageType>(input, m_InputObjectLabel, who);
  const typename MaskImageType::RegionType region = mask->GetBufferedRegion();
  const SizeValueType                      total = region.GetNumberOfPixels();
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_Size[d] = region.GetSize(d);
  }
  m_PaddedStride[0] = 1;
  m_PaddedStride[1] = m_Size[0] + 2;
  m_PaddedStride[2] = m_PaddedStride[1] * (m_Size[1] + 2);
  m_PaddedTotal = m_PaddedStride[2] * (m_Size[2] + 2);
  if (m_PaddedTotal >= static_cast<SizeValueType>(std::numeric_limits<std::uint32_t>::max()))
  {
    itkExceptionMacro("The image has " << total << " voxels; region marking handles up to about 4 * 10^9 voxels. "
                                       << "Crop or resample the segmentation.");
  }
  const auto & spacing = mask->GetSpacing();
  m_VoxelVolume = spacing[0] * spacing[1] * spacing[2];

  // The padded label buffer: guard voxels around the object mask.
  std::vector<std::uint8_t> labels(m_PaddedTotal, GuardValue);
  {
    const std::uint8_t * in = mask->GetBufferPointer();
    for (SizeValueType k = 0; k < m_Size[2]; ++k)
    {
      for (SizeValueType j = 0; j < m_Size[1]; ++j)
      {
        std::copy(in, in + m_Size[0], labels.data() + this->PaddedIndex(0, j, k));
        in += m_Size[0];
      }
    }
  }
  mask = nullptr;
  this->UpdateProgress(0.1f);

  // Object specks go first: they must neither shape the hull nor leave holes in a filled region.
  const ComponentCount objectCount =
    this->RemoveSmallComponents(labels.data(), static_cast<std::uint8_t>(ObjectLabel), 0.1, 0.4);
  m_NumberOfObjectComponents = objectCount.kept;
  m_NumberOfRemovedObjectComponents = objectCount.removed;
  m_NumberOfRemovedObjectVoxels = objectCount.removedVoxels;
  if (objectCount.kept == 0)
  {
    itkExceptionMacro("every object component is smaller than the minimum component volume ("
                      << m_MinimumComponentVolume << " mm^3; the largest has "
                      << static_cast<double>(objectCount.largestVoxels) * m_VoxelVolume
                      << " mm^3), so nothing is left; lower SetMinimumComponentVolume / --min-component.");
  }
  this->UpdateProgress(0.4f);

  switch (m_InnerRegionMethod)
  {
    case InnerRegionEnum::None:
      break;
    case InnerRegionEnum::Fill:
      this->MarkFilledRegion(labels.data());
      break;
    case InnerRegionEnum::Hull:
      this->MarkHullRegion(labels.data(), input);
      break;
  }
  this->UpdateProgress(0.7f);
  if (m_InnerRegionMethod != InnerRegionEnum::None)
  {
    const ComponentCount innerCount =
      this->RemoveSmallComponents(labels.data(), static_cast<std::uint8_t>(InnerLabel), 0.7, 0.95);
    m_NumberOfInnerComponents = innerCount.kept;
    m_NumberOfRemovedInnerComponents = innerCount.removed;
    m_NumberOfRemovedInnerVoxels = innerCount.removedVoxels;
  }

  // The output: same grid as the input.
  TOutputImage * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  output->Allocate();
  if (output->GetBufferedRegion() != region)
  {
    itkExceptionMacro("Internal error: the output region " << output->GetBufferedRegion()
                                                           << " differs from the input region " << region);
  }
  OutputPixelType * out = output->GetBufferPointer();
  for (SizeValueType k = 0; k < m_Size[2]; ++k)
  {
    for (SizeValueType j = 0; j < m_Size[1]; ++j)
    {
      const std::uint8_t * line = labels.data() + this->PaddedIndex(0, j, k);
      for (SizeValueType i = 0; i < m_Size[0]; ++i, ++out)
      {
        const std::uint8_t l = line[i];
        *out = static_cast<OutputPixelType>(l);
        m_NumberOfObjectVoxels += (l == static_cast<std::uint8_t>(ObjectLabel));
        m_NumberOfInnerVoxels += (l == static_cast<std::uint8_t>(InnerLabel));
      }
    }
  }
  this->UpdateProgress(1.0f);
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "InputObjectLabel: " << m_InputObjectLabel << std::endl;
  os << indent << "InnerRegionMethod: " << m_InnerRegionMethod << std::endl;
  os << indent << "MinimumComponentVolume: " << m_MinimumComponentVolume << " mm^3" << std::endl;
  os << indent << "FullyConnected: " << (m_FullyConnected ? "On" : "Off") << std::endl;
  os << indent << "NumberOfObjectVoxels: " << m_NumberOfObjectVoxels << std::endl;
  os << indent << "NumberOfInnerVoxels: " << m_NumberOfInnerVoxels << std::endl;
  os << indent << "NumberOfObjectComponents: " << m_NumberOfObjectComponents << std::endl;
  os << indent << "NumberOfInnerComponents: " << m_NumberOfInnerComponents << std::endl;
  os << indent << "NumberOfRemovedObjectComponents: " << m_NumberOfRemovedObjectComponents << std::endl;
  os << indent << "NumberOfRemovedInnerComponents: " << m_NumberOfRemovedInnerComponents << std::endl;
  os << indent << "NumberOfRemovedObjectVoxels: " << m_NumberOfRemovedObjectVoxels << std::endl;
  os << indent << "NumberOfRemovedInnerVoxels: " << m_NumberOfRemovedInnerVoxels << std::endl;
  os << indent << "NumberOfHullPlanes: " << m_NumberOfHullPlanes << std::endl;
  os << indent << "VoxelVolume: " << m_VoxelVolume << " mm^3" << std::endl;
  os << indent << "Size: " << m_Size[0] << " " << m_Size[1] << " " << m_Size[2] << std::endl;
  os << indent << "PaddedStride: " << m_PaddedStride[0] << " " << m_PaddedStride[1] << " " << m_PaddedStride[2]
     << std::endl;
  os << indent << "PaddedTotal: " << m_PaddedTotal << std::endl;
}

} // end namespace itk

#endif
