/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkRegionMarkingFilter_hxx
#define itkRegionMarkingFilter_hxx

#include "itkRegionMarkingFilter.h"
#include "itkBinaryFillholeImageFilter.h"
#include "itkConnectedComponentImageFilter.h"
#include "itkImageRegionIterator.h"
#include "itkRelabelComponentImageFilter.h"
#include "detail/itkSMSMAbort.h"
#include "detail/itkSMSMBinaryInput.h"
#include "detail/itkSMSMConvexHull.h"
#include "detail/itkSMSMImageBuffer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <vector>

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
RegionMarkingFilter<TInputImage, TOutputImage>::NewMask() const -> typename MaskImageType::Pointer
{
  auto mask = MaskImageType::New();
  mask->CopyInformation(this->GetInput());
  mask->SetRegions(m_LabelledRegion);
  mask->Allocate(true);
  return mask;
}

template <typename TInputImage, typename TOutputImage>
auto
RegionMarkingFilter<TInputImage, TOutputImage>::RemoveSmallComponents(MaskImageType * mask) -> ComponentCount
{
  using ComponentImageType = Image<std::uint32_t, 3>;
  auto components = ConnectedComponentImageFilter<MaskImageType, ComponentImageType>::New();
  components->SetInput(mask);
  components->SetFullyConnected(m_FullyConnected);
  components->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  auto relabel = RelabelComponentImageFilter<ComponentImageType, ComponentImageType>::New();
  relabel->SetInput(components->GetOutput());
  relabel->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  relabel->Update();
  // The components sorted by decreasing size: the kept ones are labels 1 to kept.
  ComponentCount count;
  for (const auto voxels : relabel->GetSizeOfObjectsInPixels())
  {
    count.largestVoxels = std::max<SizeValueType>(count.largestVoxels, voxels);
    if (static_cast<double>(voxels) * m_VoxelVolume < m_MinimumComponentVolume)
    {
      ++count.removed;
      count.removedVoxels += voxels;
    }
    else
    {
      ++count.kept;
      count.keptVoxels += voxels;
    }
  }
  ImageRegionConstIterator<ComponentImageType> in(relabel->GetOutput(), m_LabelledRegion);
  ImageRegionIterator<MaskImageType>           out(mask, m_LabelledRegion);
  for (; !in.IsAtEnd(); ++in, ++out)
  {
    out.Set(in.Get() != 0 && in.Get() <= count.kept);
  }
  return count;
}

template <typename TInputImage, typename TOutputImage>
auto
RegionMarkingFilter<TInputImage, TOutputImage>::MarkFilledRegion(const MaskImageType * object) ->
  typename MaskImageType::Pointer
{
  // Outside the crop all is background connected to the image border, so the holes of the crop are those of the
  // image.
  auto fill = BinaryFillholeImageFilter<MaskImageType>::New();
  fill->SetInput(object);
  fill->SetForegroundValue(1);
  fill->SetFullyConnected(false);
  fill->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  fill->Update();
  typename MaskImageType::Pointer         inner = fill->GetOutput();
  ImageRegionConstIterator<MaskImageType> in(object, m_LabelledRegion);
  for (ImageRegionIterator<MaskImageType> out(inner, m_LabelledRegion); !out.IsAtEnd(); ++in, ++out)
  {
    out.Set(out.Get() != 0 && in.Get() == 0);
  }
  return inner;
}

template <typename TInputImage, typename TOutputImage>
auto
RegionMarkingFilter<TInputImage, TOutputImage>::CropIndex(SizeValueType i, SizeValueType j, SizeValueType k) const ->
  typename MaskImageType::IndexType
{
  typename MaskImageType::IndexType index = m_LabelledRegion.GetIndex();
  index[0] += static_cast<IndexValueType>(i);
  index[1] += static_cast<IndexValueType>(j);
  index[2] += static_cast<IndexValueType>(k);
  return index;
}

template <typename TInputImage, typename TOutputImage>
auto
RegionMarkingFilter<TInputImage, TOutputImage>::MarkHullRegion(const MaskImageType * object) ->
  typename MaskImageType::Pointer
{
  const std::vector<std::array<double, 3>> points = this->HullPoints(object);
  this->ProgressOrAbort(0.5);
  const SMSMConvexHull3D hull = SMSMComputeConvexHull3D(points);
  m_NumberOfHullPlanes = hull.planes.size();
  this->ProgressOrAbort(0.6);
  typename MaskImageType::Pointer inner = this->NewMask();
  if (hull.dimension < 3 || hull.planes.empty())
  {
    return inner; // A flat (or thinner) object encloses no volume.
  }
  const auto        slicePlanes = this->HullPlanesBySlice(object, hull);
  std::atomic<bool> stopped{ false };
  this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  this->GetMultiThreader()->ParallelizeArray(
    0,
    m_LabelledRegion.GetSize(2),
    [&](SizeValueType k) {
      if (stopped.load(std::memory_order_relaxed) || this->GetAbortGenerateData())
      {
        stopped = true;
        return;
      }
      this->MarkHullSlice(object, slicePlanes[k], k, inner);
    },
    nullptr);
  SMSMThrowIfAborted(this);
  return inner;
}

template <typename TInputImage, typename TOutputImage>
auto
RegionMarkingFilter<TInputImage, TOutputImage>::HullPoints(const MaskImageType * object) const
  -> std::vector<std::array<double, 3>>
{
  // The hull of the object's voxel centres is the hull of the first and last object voxel of each grid line.
  const SizeValueType  c0 = m_LabelledRegion.GetSize(0);
  const SizeValueType  c1 = m_LabelledRegion.GetSize(1);
  const SizeValueType  c2 = m_LabelledRegion.GetSize(2);
  const std::uint8_t * buffer = object->GetBufferPointer();
  // The first and last object voxel of each line (j, k); -1 for an empty line.
  std::vector<std::array<IndexValueType, 2>> ends(c1 * c2, { -1, -1 });
  for (SizeValueType k = 0; k < c2; ++k)
  {
    for (SizeValueType j = 0; j < c1; ++j)
    {
      const std::uint8_t * row = buffer + c0 * (j + c1 * k);
      const SizeValueType  first = SMSMFindInLine<true>(row, SizeValueType{ 0 }, c0, std::uint8_t{ 1 });
      if (first < c0)
      {
        ends[j + c1 * k] = { static_cast<IndexValueType>(first),
                             static_cast<IndexValueType>(
                               SMSMFindLastInLine<true>(row, SizeValueType{ 0 }, c0, std::uint8_t{ 1 })) };
      }
    }
  }
  // Only the extreme points shape the hull. A line end that lies between the ends of the two neighbouring lines
  // (along j or along k) and its own line's other end is a convex combination of other ends, so it is left out;
  // the hull stays the same polytope with far fewer points.
  const auto interior = [&](SizeValueType j, SizeValueType k, bool last) {
    const auto between = [&](std::size_t a, std::size_t b) {
      const auto & e = ends[j + c1 * k];
      const auto & p = ends[a];
      const auto & q = ends[b];
      if (p[0] < 0 || q[0] < 0)
      {
        return false;
      }
      if (last)
      {
        return 2 * e[1] <= p[1] + q[1];
      }
      return 2 * e[0] >= p[0] + q[0] && (e[1] > e[0] || 2 * e[0] <= p[1] + q[1]);
    };
    return (j > 0 && j + 1 < c1 && between(j - 1 + c1 * k, j + 1 + c1 * k)) ||
           (k > 0 && k + 1 < c2 && between(j + c1 * (k - 1), j + c1 * (k + 1)));
  };
  std::vector<std::array<double, 3>> points;
  const auto                         addPoint = [&](IndexValueType i, SizeValueType j, SizeValueType k) {
    typename MaskImageType::PointType p;
    object->TransformIndexToPhysicalPoint(this->CropIndex(static_cast<SizeValueType>(i), j, k), p);
    points.push_back({ p[0], p[1], p[2] });
  };
  for (SizeValueType k = 0; k < c2; ++k)
  {
    for (SizeValueType j = 0; j < c1; ++j)
    {
      const auto & e = ends[j + c1 * k];
      if (e[0] >= 0 && !interior(j, k, false))
      {
        addPoint(e[0], j, k);
      }
      if (e[1] > e[0] && !interior(j, k, true))
      {
        addPoint(e[1], j, k);
      }
    }
  }
  return points;
}

template <typename TInputImage, typename TOutputImage>
auto
RegionMarkingFilter<TInputImage, TOutputImage>::HullPlanesBySlice(const MaskImageType *    object,
                                                                  const SMSMConvexHull3D & hull) const
  -> std::vector<std::vector<std::array<double, 4>>>
{
  // A slice of the crop (a fixed third index) meets only the facets whose vertices lie within a slice of it;
  // the other facets bound the hull away from the slice, so each slice clips against its own planes.
  const SizeValueType        c2 = m_LabelledRegion.GetSize(2);
  std::vector<SizeValueType> vertexSlice(hull.vertices.size());
  for (std::size_t v = 0; v < hull.vertices.size(); ++v)
  {
    typename MaskImageType::PointType p;
    for (unsigned int a = 0; a < 3; ++a)
    {
      p[a] = hull.vertices[v][a];
    }
    const auto index = object->template TransformPhysicalPointToContinuousIndex<double>(p);
    vertexSlice[v] = static_cast<SizeValueType>(std::lround(index[2]) - m_LabelledRegion.GetIndex(2));
  }
  std::vector<std::array<SizeValueType, 2>> planeSlices(hull.planes.size(), { c2, 0 });
  for (std::size_t t = 0; t < hull.triangles.size(); ++t)
  {
    if (hull.trianglePlanes[t] == SMSMConvexHull3D::NoPlane)
    {
      continue;
    }
    auto & range = planeSlices[hull.trianglePlanes[t]];
    for (const std::size_t v : hull.triangles[t])
    {
      range = { std::min(range[0], vertexSlice[v]), std::max(range[1], vertexSlice[v]) };
    }
  }
  std::vector<std::vector<std::array<double, 4>>> slicePlanes(c2);
  for (std::size_t q = 0; q < hull.planes.size(); ++q)
  {
    const SizeValueType first = planeSlices[q][0] > 0 ? planeSlices[q][0] - 1 : 0;
    const SizeValueType last = std::min(c2 - 1, planeSlices[q][1] + 1);
    for (SizeValueType k = first; k <= last; ++k)
    {
      slicePlanes[k].push_back(hull.planes[q]);
    }
  }
  return slicePlanes;
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::MarkHullSlice(const MaskImageType *                      object,
                                                              const std::vector<std::array<double, 4>> & planes,
                                                              SizeValueType                              k,
                                                              MaskImageType *                            inner) const
{
  if (planes.empty())
  {
    return; // The slice misses the hull.
  }
  // On each line p(t) = p0 + t d (t: the first index) the voxels inside every facet's half-space n.x <= c, with a
  // tolerance so that voxel centres on a facet are inside.
  const IndexValueType        start0 = this->GetInput()->GetLargestPossibleRegion().GetIndex(0);
  const IndexValueType        s0 = m_LabelledRegion.GetIndex(0) - start0; // the crop's first position along lines
  const SizeValueType         c0 = m_LabelledRegion.GetSize(0);
  const SizeValueType         c1 = m_LabelledRegion.GetSize(1);
  const auto &                spacing = object->GetSpacing();
  const double                tolerance = 1e-6 * std::min({ spacing[0], spacing[1], spacing[2] });
  const double                parallel = 1e-12 * spacing[0];
  const auto &                direction = object->GetDirection();
  const std::array<double, 3> d{ direction[0][0] * spacing[0],
                                 direction[1][0] * spacing[0],
                                 direction[2][0] * spacing[0] };
  const std::uint8_t *        buffer = object->GetBufferPointer();
  std::uint8_t *              innerBuffer = inner->GetBufferPointer();
  for (SizeValueType j = 0; j < c1; ++j)
  {
    // p0: the centre of the line's voxel at the image's first index along the line.
    auto index = this->CropIndex(0, j, k);
    index[0] = start0;
    typename MaskImageType::PointType p0;
    object->TransformIndexToPhysicalPoint(index, p0);
    double tMin = static_cast<double>(s0);
    double tMax = static_cast<double>(s0 + static_cast<IndexValueType>(c0) - 1);
    for (const auto & q : planes)
    {
      const double a = q[0] * d[0] + q[1] * d[1] + q[2] * d[2];
      const double b = q[3] + tolerance - (q[0] * p0[0] + q[1] * p0[1] + q[2] * p0[2]);
      if (std::abs(a) <= parallel)
      {
        tMax = b < 0.0 ? -1.0 : tMax; // The line runs outside this plane.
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
    const std::size_t row = c0 * (j + c1 * k);
    for (auto t = static_cast<IndexValueType>(std::ceil(tMin)); t <= static_cast<IndexValueType>(std::floor(tMax)); ++t)
    {
      innerBuffer[row + static_cast<std::size_t>(t - s0)] = buffer[row + static_cast<std::size_t>(t - s0)] == 0;
    }
  }
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::ProgressOrAbort(double progress)
{
  SMSMUpdateProgressOrAbort(this, progress);
}

template <typename TInputImage, typename TOutputImage>
void
RegionMarkingFilter<TInputImage, TOutputImage>::GenerateData()
{
  m_NumberOfObjectVoxels = 0;
  m_NumberOfInnerVoxels = 0;
  m_NumberOfObjectComponents = 0;
  m_NumberOfInnerComponents = 0;
  m_NumberOfRemovedObjectComponents = 0;
  m_NumberOfRemovedInnerComponents = 0;
  m_NumberOfRemovedObjectVoxels = 0;
  m_NumberOfRemovedInnerVoxels = 0;
  m_NumberOfHullPlanes = 0;
  this->ProgressOrAbort(0.0);

  if (!(m_MinimumComponentVolume >= 0.0))
  {
    itkExceptionMacro("The minimum component volume must be a number >= 0 mm^3, not " << m_MinimumComponentVolume
                                                                                      << ".");
  }
  // 1. Checks, the object's label and bounding box; the crop is the box grown by one voxel within the image.
  const TInputImage * input = this->GetInput();
  this->GetMultiThreader()->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  const auto scan = SMSMScanSegmentation(
    input,
    m_InputObjectLabel,
    "RegionMarkingFilter",
    [&](double fraction) { this->ProgressOrAbort(0.1 * fraction); },
    this->GetMultiThreader());
  const typename TInputImage::RegionType region = input->GetLargestPossibleRegion();
  typename TOutputImage::IndexType       cropStart = region.GetIndex();
  typename TOutputImage::SizeType        cropSize;
  for (unsigned int d = 0; d < 3; ++d)
  {
    const SizeValueType lower = scan.lower[d] > 0 ? scan.lower[d] - 1 : 0;
    cropStart[d] += static_cast<IndexValueType>(lower);
    cropSize[d] = std::min<SizeValueType>(region.GetSize(d) - 1, scan.upper[d] + 1) - lower + 1;
  }
  m_LabelledRegion = typename TOutputImage::RegionType(cropStart, cropSize);
  const auto & spacing = input->GetSpacing();
  m_VoxelVolume = spacing[0] * spacing[1] * spacing[2];

  // The object's mask on the crop.
  typename MaskImageType::Pointer object = this->NewMask();
  {
    using InputPixelType = typename TInputImage::PixelType;
    const auto                            value = static_cast<InputPixelType>(scan.label); // a value of the image
    ImageRegionConstIterator<TInputImage> in(input, m_LabelledRegion);
    for (ImageRegionIterator<MaskImageType> out(object, m_LabelledRegion); !out.IsAtEnd(); ++in, ++out)
    {
      out.Set(in.Get() == value);
    }
  }
  this->ProgressOrAbort(0.3);
  // 2. Object specks go first: they must neither shape the hull nor leave holes in a filled region.
  const ComponentCount objectCount = this->RemoveSmallComponents(object);
  m_NumberOfObjectComponents = objectCount.kept;
  m_NumberOfRemovedObjectComponents = objectCount.removed;
  m_NumberOfRemovedObjectVoxels = objectCount.removedVoxels;
  m_NumberOfObjectVoxels = objectCount.keptVoxels;
  if (objectCount.kept == 0)
  {
    itkExceptionMacro("every object component is smaller than the minimum component volume ("
                      << m_MinimumComponentVolume << " mm^3; the largest has "
                      << static_cast<double>(objectCount.largestVoxels) * m_VoxelVolume
                      << " mm^3), so nothing is left; lower min_component (SetMinimumComponentVolume).");
  }
  this->ProgressOrAbort(0.4);
  // 3. The inner region, then 4. its specks.
  typename MaskImageType::Pointer inner;
  switch (m_InnerRegionMethod)
  {
    case InnerRegionEnum::None:
      break;
    case InnerRegionEnum::Fill:
      inner = this->MarkFilledRegion(object);
      break;
    case InnerRegionEnum::Hull:
      inner = this->MarkHullRegion(object);
      break;
  }
  this->ProgressOrAbort(0.7);
  if (inner)
  {
    const ComponentCount innerCount = this->RemoveSmallComponents(inner);
    m_NumberOfInnerComponents = innerCount.kept;
    m_NumberOfRemovedInnerComponents = innerCount.removed;
    m_NumberOfRemovedInnerVoxels = innerCount.removedVoxels;
    m_NumberOfInnerVoxels = innerCount.keptVoxels;
  }
  this->ProgressOrAbort(0.9);

  // 5. The output: the input's grid, zero (background) outside the crop.
  TOutputImage * output = this->GetOutput();
  output->SetBufferedRegion(output->GetRequestedRegion());
  SMSMAllocateZeroed(output);
  ImageRegionConstIterator<MaskImageType> o(object, m_LabelledRegion);
  ImageRegionIterator<TOutputImage>       out(output, m_LabelledRegion);
  for (; !out.IsAtEnd(); ++o, ++out)
  {
    out.Set(o.Get() != 0 ? ObjectLabel : BackgroundLabel);
  }
  if (inner)
  {
    ImageRegionConstIterator<MaskImageType> in(inner, m_LabelledRegion);
    for (out.GoToBegin(); !out.IsAtEnd(); ++in, ++out)
    {
      if (in.Get() != 0)
      {
        out.Set(InnerLabel);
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
  os << indent << "LabelledRegion: " << m_LabelledRegion << std::endl;
}

} // end namespace itk

#endif
