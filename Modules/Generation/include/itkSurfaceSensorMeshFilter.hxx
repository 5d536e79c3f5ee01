/*=========================================================================
 *
 *  StableMassSpringModels: automatic generation of Stable Mass-Spring Models
 *  from one sample segmentation, and model-based segmentation with them.
 *
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSurfaceSensorMeshFilter_hxx
#define itkSurfaceSensorMeshFilter_hxx

#include "itkSurfaceSensorMeshFilter.h"

#include "detail/itkSMSMImageBuffer.h"

#include "itkMultiThreaderBase.h"
#include "itkNumericTraits.h"
#include "detail/itkSMSMAbort.h"
#include "detail/itkSMSMSurfaceMesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <set>
#include <sstream>

namespace itk
{

namespace SurfaceSensorMeshFilterDetail
{
inline std::string
ToText(double value)
{
  std::ostringstream os;
  os << std::setprecision(12) << value;
  return os.str();
}

/** Polarity of SurfaceSensorMeshFilter: the mean intensity in the two voxel layers inside the region's boundary
 * against the mean in the two layers outside (6-neighbourhood layers within the box); see DerivePolarity().
 *
 * The layers are those of every s-th slice of the box (s = max(1, slices / 32): every slice of boxes of up to 63
 * slices, at least 32 slices of larger ones), which samples the whole boundary evenly at a fraction of the cost;
 * for s > 1 the neighbours below are those within the slice (-x, +x, -y, +y), so only the sampled slices of the
 * intensity image are read (a voxel is still in inner layer 1 when its face neighbour in the next slice is out).
 * The layers: inner layer 1 = region voxels with a face neighbour outside the region, in memory order; outer
 * layer 1 = the outside neighbours of those voxels, in the order they are met (each inner layer 1 voxel in
 * memory order, its neighbours in the order -x, +x, -y, +y, -z, +z); the second layers = the unmet neighbours
 * (inside, resp. outside) of the first layers' voxels, in the order of the first layers and of the neighbours.
 * The means sum the
 * intensities in exactly that order, so the result does not depend on how the work is done.
 * Only the voxels near the boundary are visited: rows without region voxels are skipped. The inside and the
 * outside are then completed and averaged in parallel (two tasks of `threader`; inside and outside voxels are
 * disjoint). */
template <typename TLabelImage, typename TIntensityImage>
int
DerivePolarity(const TLabelImage *                label,
               const TIntensityImage *            intensity,
               const std::uint8_t *               mask,
               const std::array<std::size_t, 3> & boxStart,
               const std::array<std::size_t, 3> & boxSize,
               MultiThreaderBase *                threader,
               std::string &                      source)
{
  if (intensity == nullptr)
  {
    source = "default (no intensity image)";
    return 0;
  }
  const std::size_t nx = boxSize[0];
  const std::size_t ny = boxSize[1];
  const std::size_t nz = boxSize[2];
  const std::size_t nxy = nx * ny;
  const std::size_t voxels = nxy * nz;
  // Voxels met so far, one bit each; inside voxels in one set, outside voxels in the other, so that the two sides
  // can be completed at the same time.
  using BitSet = std::vector<std::uint64_t>;
  BitSet     metInside(voxels / 64 + 1, 0);
  BitSet     metOutside(voxels / 64 + 1, 0);
  const auto isMet = [](const BitSet & met, std::size_t i) { return ((met[i >> 6] >> (i & 63)) & 1u) != 0; };
  const auto setMet = [](BitSet & met, std::size_t i) { met[i >> 6] |= std::uint64_t{ 1 } << (i & 63); };
  struct Voxel
  {
    std::uint32_t x, y, z;
  };
  // The layers of every sliceStride-th slice of the box (all slices of boxes up to 63 slices; at least 32
  // slices otherwise): a sample of the boundary that is plenty for the means and a fraction of the reads. With
  // sampled slices the layers grow within their slices only, so that only those slices of the intensity image
  // are read.
  const std::size_t sliceStride = std::max<std::size_t>(1, nz / 32);
  const bool        acrossSlices = sliceStride == 1;
  const auto        forNeighbours = [&](const Voxel v, auto && f) { // v by value: f may grow the list v is in
    const std::size_t i = v.x + nx * (v.y + ny * static_cast<std::size_t>(v.z));
    if (v.x > 0)
      f(i - 1, Voxel{ v.x - 1, v.y, v.z });
    if (v.x + 1 < nx)
      f(i + 1, Voxel{ v.x + 1, v.y, v.z });
    if (v.y > 0)
      f(i - nx, Voxel{ v.x, v.y - 1, v.z });
    if (v.y + 1 < ny)
      f(i + nx, Voxel{ v.x, v.y + 1, v.z });
    if (acrossSlices && v.z > 0)
      f(i - nxy, Voxel{ v.x, v.y, v.z - 1 });
    if (acrossSlices && v.z + 1 < nz)
      f(i + nxy, Voxel{ v.x, v.y, v.z + 1 });
  };
  // The first layers.
  std::vector<Voxel>        inside;
  std::vector<Voxel>        outside;
  std::vector<std::uint8_t> boundary(nx);
  const std::uint8_t        one = 1;
  for (std::size_t z = 0; z < nz; z += sliceStride)
  {
    for (std::size_t y = 0; y < ny; ++y)
    {
      const std::uint8_t * row = mask + (z * ny + y) * nx;
      if (!SMSMLineHolds(row, std::size_t{ 0 }, nx, one))
      {
        continue;
      }
      // boundary[x]: a region voxel with a neighbour in the box outside the region (missing neighbours count as
      // inside). The mask holds 0 and 1 only.
      const std::uint8_t * down = y > 0 ? row - nx : row;
      const std::uint8_t * up = y + 1 < ny ? row + nx : row;
      const std::uint8_t * back = z > 0 ? row - nxy : row;
      const std::uint8_t * front = z + 1 < nz ? row + nxy : row;
      for (std::size_t x = 0; x < nx; ++x)
      {
        boundary[x] = static_cast<std::uint8_t>(row[x] & ((down[x] & up[x] & back[x] & front[x]) ^ 1u));
      }
      for (std::size_t x = 1; x + 1 < nx; ++x)
      {
        boundary[x] |= static_cast<std::uint8_t>(row[x] & ((row[x - 1] & row[x + 1]) ^ 1u));
      }
      if (nx > 1)
      {
        boundary[0] |= static_cast<std::uint8_t>(row[0] & (row[1] ^ 1u));
        boundary[nx - 1] |= static_cast<std::uint8_t>(row[nx - 1] & (row[nx - 2] ^ 1u));
      }
      for (std::size_t x = SMSMFindInLine<true>(boundary.data(), std::size_t{ 0 }, nx, one); x < nx;
           x = SMSMFindInLine<true>(boundary.data(), x + 1, nx, one))
      {
        const Voxel v{ static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), static_cast<std::uint32_t>(z) };
        setMet(metInside, x + nx * (y + ny * z));
        inside.push_back(v);
        forNeighbours(v, [&](std::size_t j, const Voxel & w) {
          if (!mask[j] && !isMet(metOutside, j))
          {
            setMet(metOutside, j);
            outside.push_back(w);
          }
        });
      }
    }
  }

  // Same grid (size, spacing, origin, direction) for both images: the intensity voxel of a label voxel has
  // the same index (the physical round trip below gives it too), so it is read directly from the buffer.
  const auto region = label->GetBufferedRegion();
  const bool sameGrid = intensity->GetLargestPossibleRegion() == label->GetLargestPossibleRegion() &&
                        intensity->GetSpacing() == label->GetSpacing() &&
                        intensity->GetOrigin() == label->GetOrigin() &&
                        intensity->GetDirection() == label->GetDirection();
  const auto                                intensityRegion = intensity->GetBufferedRegion();
  const typename TLabelImage::IndexType     start = region.GetIndex();
  const auto *                              intensityBuffer = intensity->GetBufferPointer();
  const typename TIntensityImage::IndexType intensityStart = intensityRegion.GetIndex();
  const std::size_t                         strideY = intensityRegion.GetSize(0);
  const std::size_t                         strideZ = strideY * intensityRegion.GetSize(1);
  // The intensity of a box voxel (NaN when the intensity image does not cover it).
  const auto sample = [&](const Voxel & v) {
    typename TLabelImage::IndexType index;
    index[0] = start[0] + static_cast<IndexValueType>(boxStart[0] + v.x);
    index[1] = start[1] + static_cast<IndexValueType>(boxStart[1] + v.y);
    index[2] = start[2] + static_cast<IndexValueType>(boxStart[2] + v.z);
    typename TIntensityImage::IndexType sampleIndex;
    bool                                inside = false;
    if (sameGrid)
    {
      sampleIndex = index;
      inside = intensityRegion.IsInside(sampleIndex);
    }
    else
    {
      typename TLabelImage::PointType point;
      label->TransformIndexToPhysicalPoint(index, point);
      inside = intensity->TransformPhysicalPointToIndex(point, sampleIndex) && intensityRegion.IsInside(sampleIndex);
    }
    if (!inside)
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    const std::size_t offset = static_cast<std::size_t>(sampleIndex[0] - intensityStart[0]) +
                               strideY * static_cast<std::size_t>(sampleIndex[1] - intensityStart[1]) +
                               strideZ * static_cast<std::size_t>(sampleIndex[2] - intensityStart[2]);
    return static_cast<double>(intensityBuffer[offset]);
  };
  // One side: its second layer, then the mean of both layers in list order.
  struct Side
  {
    std::vector<Voxel> * voxels;
    BitSet *             met;
    bool                 inRegion;
    double               mean{ 0.0 };
    std::size_t          count{ 0 };
  };
  std::array<Side, 2> sides{ { Side{ &inside, &metInside, true }, Side{ &outside, &metOutside, false } } };
  const auto          complete = [&](Side & side) {
    std::vector<Voxel> & list = *side.voxels;
    BitSet &             met = *side.met;
    const std::size_t    first = list.size();
    for (std::size_t k = 0; k < first; ++k)
    {
      forNeighbours(list[k], [&](std::size_t j, const Voxel & w) {
        if ((mask[j] != 0) == side.inRegion && !isMet(met, j))
        {
          setMet(met, j);
          list.push_back(w);
        }
      });
    }
    double sum = 0.0;
    side.count = 0;
    for (const Voxel & voxel : list)
    {
      const double v = sample(voxel);
      if (std::isfinite(v))
      {
        sum += v;
        ++side.count;
      }
    }
    side.mean = side.count > 0 ? sum / static_cast<double>(side.count) : 0.0;
  };
  if (threader != nullptr)
  {
    threader->ParallelizeArray(
      0, 2, [&](SizeValueType s) { complete(sides[s]); }, nullptr);
  }
  else
  {
    complete(sides[0]);
    complete(sides[1]);
  }
  if (sides[0].count == 0 || sides[1].count == 0)
  {
    source = "default (the intensity image does not cover both sides of the boundary)";
    return 0;
  }
  std::ostringstream os;
  os << "image (mean inside " << sides[0].mean << ", outside " << sides[1].mean << ")";
  source = os.str();
  return sides[0].mean >= sides[1].mean ? 1 : -1;
}
} // namespace SurfaceSensorMeshFilterDetail

template <typename TLabelImage, typename TIntensityImage>
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::SurfaceSensorMeshFilter()
{
  this->SetPrimaryInputName("LabelImage");
  this->AddOptionalInputName("IntensityImage", 1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
ProcessObject::DataObjectPointer
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::MakeOutput(DataObjectPointerArraySizeType)
{
  return ModelType::New().GetPointer();
}

template <typename TLabelImage, typename TIntensityImage>
auto
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::GetOutput() -> ModelType *
{
  return static_cast<ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
auto
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::GetOutput() const -> const ModelType *
{
  return static_cast<const ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TLabelImage, typename TIntensityImage>
void
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  // The whole region is meshed, and the polarity looks at the whole boundary.
  if (auto * label = const_cast<LabelImageType *>(this->GetLabelImage()))
  {
    label->SetRequestedRegionToLargestPossibleRegion();
  }
  if (auto * intensity = const_cast<IntensityImageType *>(this->GetIntensityImage()))
  {
    intensity->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TLabelImage, typename TIntensityImage>
int
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::DerivePolarity(const std::vector<std::uint8_t> &  mask,
                                                                      const std::array<std::size_t, 3> & boxStart,
                                                                      const std::array<std::size_t, 3> & boxSize,
                                                                      std::string &                      source) const
{
  // The layers are found with bit operations on 0/1 values.
  std::vector<std::uint8_t> binary(mask.size());
  std::transform(
    mask.begin(), mask.end(), binary.begin(), [](std::uint8_t v) { return static_cast<std::uint8_t>(v != 0); });
  return SurfaceSensorMeshFilterDetail::DerivePolarity(this->GetLabelImage(),
                                                       this->GetIntensityImage(),
                                                       binary.data(),
                                                       boxStart,
                                                       boxSize,
                                                       this->GetMultiThreader(),
                                                       source);
}

template <typename TLabelImage, typename TIntensityImage>
void
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::GenerateData()
{
  using SurfaceSensorMeshFilterDetail::ToText;
  using PrintType = typename NumericTraits<LabelType>::PrintType;
  const auto             start = std::chrono::steady_clock::now();
  const LabelImageType * input = this->GetLabelImage();
  if (input == nullptr)
  {
    itkExceptionMacro("No label image: set the region label image with SetLabelImage().");
  }
  if (!std::isfinite(m_TargetEdgeLength) || (m_TargetNumberOfFaces == 0 && !(m_TargetEdgeLength > 0.0)))
  {
    itkExceptionMacro("TargetEdgeLength is " << m_TargetEdgeLength
                                             << " mm; it must be positive and finite (or set TargetNumberOfFaces).");
  }
  if (!std::isfinite(m_MaximumEdgeLength) || m_MaximumEdgeLength < 0.0)
  {
    itkExceptionMacro("MaximumEdgeLength is " << m_MaximumEdgeLength
                                              << " mm; it must be finite and not negative (0 chooses 1.5 times the "
                                                 "target edge length).");
  }
  if (!std::isfinite(m_Stiffness) || m_Stiffness < 0.0)
  {
    itkExceptionMacro("Stiffness is " << m_Stiffness << "; it must be finite and not negative.");
  }

  const auto        region = input->GetBufferedRegion();
  const auto        size = region.GetSize();
  const std::size_t n = region.GetNumberOfPixels();
  if (n == 0)
  {
    itkExceptionMacro("The label image is empty (no voxels); there is no region to mesh.");
  }

  // Edges far below the voxel size cannot be resolved and would only multiply the faces (a 0.005 mm target on a
  // 1 mm grid asks for billions): refuse them up front.
  const double smallestSpacing = std::min({ input->GetSpacing()[0], input->GetSpacing()[1], input->GetSpacing()[2] });
  for (const double length : { m_TargetNumberOfFaces == 0 ? m_TargetEdgeLength : 0.0, m_MaximumEdgeLength })
  {
    if (length > 0.0 && length < 0.25 * smallestSpacing)
    {
      itkExceptionMacro("A surface edge length of "
                        << length << " mm is below a quarter of the smallest voxel spacing (" << smallestSpacing
                        << " mm); the surface cannot resolve it. Use at least " << 0.25 * smallestSpacing << " mm.");
    }
  }

  // The region's bounding box (one pass with flat row loops), then the 0/1 mask of the box grown by two voxels
  // (the polarity's outer layers), within the image.
  const LabelType * buffer = input->GetBufferPointer();
  const std::size_t nx = size[0];
  const std::size_t ny = size[1];
  const std::size_t nz = size[2];
  // Slices in parallel (each its own box), merged in slice order.
  // Only the search region is read (all of the buffered region without one).
  std::array<std::size_t, 3> searchLower;
  std::array<std::size_t, 3> searchUpper; // exclusive
  SMSMSearchBox(region, m_SearchRegion, searchLower, searchUpper);
  std::vector<std::array<std::size_t, 4>> sliceBoxes(nz, { { nx, ny, 0, 0 } }); // x0, y0, x1, y1
  const LabelType                         regionLabel = m_RegionLabel;
  const auto                              boxOfSlice = [&](std::size_t z) {
    std::array<std::size_t, 4> & box = sliceBoxes[z];
    if (z < searchLower[2] || z >= searchUpper[2])
    {
      return;
    }
    for (std::size_t y = searchLower[1]; y < searchUpper[1]; ++y)
    {
      const LabelType * row = buffer + (z * ny + y) * nx;
      if (!SMSMLineHolds(row, searchLower[0], searchUpper[0], regionLabel))
      {
        continue;
      }
      const std::size_t first = SMSMFindInLine<true>(row, searchLower[0], searchUpper[0], regionLabel);
      const std::size_t last = SMSMFindLastInLine<true>(row, searchLower[0], searchUpper[0], regionLabel);
      box = { { std::min(box[0], first), std::min(box[1], y), std::max(box[2], last), std::max(box[3], y) } };
    }
  };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  // Chunks of the search region's slices (at most 10, each of at least about 4 M voxels: a hand-off to the
  // threads costs more than scanning a small chunk), the abort checked after each.
  const std::size_t searchSlice = (searchUpper[0] - searchLower[0]) * (searchUpper[1] - searchLower[1]);
  const std::size_t minimumSlices =
    std::max<std::size_t>(1, (std::size_t{ 1 } << 22) / std::max<std::size_t>(1, searchSlice));
  const std::size_t chunk = std::max<std::size_t>(minimumSlices, (searchUpper[2] - searchLower[2] + 9) / 10);
  for (std::size_t z0 = searchLower[2]; z0 < searchUpper[2]; z0 += chunk)
  {
    const std::size_t z1 = std::min(searchUpper[2], z0 + chunk);
    threader->ParallelizeArray(
      z0, z1, [&](SizeValueType z) { boxOfSlice(z); }, nullptr);
    SMSMThrowIfAborted(this);
  }
  std::array<std::size_t, 3> lower{ { nx, ny, nz } };
  std::array<std::size_t, 3> upper{ { 0, 0, 0 } };
  for (std::size_t z = 0; z < nz; ++z)
  {
    const std::array<std::size_t, 4> & box = sliceBoxes[z];
    if (box[0] < nx)
    {
      lower = { { std::min(lower[0], box[0]), std::min(lower[1], box[1]), std::min(lower[2], z) } };
      upper = { { std::max(upper[0], box[2]), std::max(upper[1], box[3]), std::max(upper[2], z) } };
    }
  }
  if (lower[0] == nx)
  {
    std::set<LabelType> present;
    for (std::size_t i = 0; i < n && present.size() < 16; ++i)
    {
      present.insert(buffer[i]);
    }
    std::ostringstream labels;
    for (const LabelType & l : present)
    {
      labels << ' ' << static_cast<PrintType>(l);
    }
    itkExceptionMacro("Region label " << static_cast<PrintType>(m_RegionLabel)
                                      << " is not present in the label image (its region is empty); labels found:"
                                      << labels.str() << (present.size() >= 16 ? " ..." : "")
                                      << ". Set RegionLabel to one of them.");
  }
  std::array<std::size_t, 3> boxStart{};
  std::array<std::size_t, 3> boxSize{};
  for (unsigned int d = 0; d < 3; ++d)
  {
    boxStart[d] = lower[d] >= 2 ? lower[d] - 2 : 0;
    boxSize[d] = std::min<std::size_t>(size[d] - 1, upper[d] + 2) - boxStart[d] + 1;
  }
  // Every voxel of the mask is written below, so it is allocated uninitialised.
  const std::size_t               maskVoxels = boxSize[0] * boxSize[1] * boxSize[2];
  std::unique_ptr<std::uint8_t[]> mask(new std::uint8_t[maskVoxels]);
  for (std::size_t z = 0; z < boxSize[2]; ++z)
  {
    for (std::size_t y = 0; y < boxSize[1]; ++y)
    {
      const LabelType * row = buffer + ((z + boxStart[2]) * ny + (y + boxStart[1])) * nx + boxStart[0];
      std::uint8_t *    out = mask.get() + (z * boxSize[1] + y) * boxSize[0];
      for (std::size_t x = 0; x < boxSize[0]; ++x)
      {
        out[x] = static_cast<std::uint8_t>(row[x] == regionLabel);
      }
    }
  }
  const double maskSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  SMSMUpdateProgressOrAbort(this, 0.05);

  // Geometry: index step -> physical step (direction cosines times spacing), and the buffer's first voxel.
  std::array<double, 9> matrix{};
  const auto &          direction = input->GetDirection();
  const auto &          spacing = input->GetSpacing();
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      matrix[3 * r + c] = direction(r, c) * spacing[c];
    }
  }
  typename LabelImageType::PointType first;
  input->TransformIndexToPhysicalPoint(region.GetIndex(), first);
  const std::array<double, 3> origin{ { first[0], first[1], first[2] } };

  SMSMSurfaceMeshParameters parameters;
  parameters.targetNumberOfFaces = static_cast<std::size_t>(m_TargetNumberOfFaces);
  parameters.targetEdgeLength = m_TargetEdgeLength;
  parameters.maximumEdgeLength = m_MaximumEdgeLength;
  parameters.smoothingIterations = m_SmoothingIterations;
  parameters.allowDownsampling = m_AllowDownsampling;
  const SMSMSurfaceMeshResult surface =
    SMSMComputeSurfaceMesh(mask.get(), boxSize, boxStart, matrix, origin, parameters, [this](double v) {
      SMSMUpdateProgressOrAbort(this, 0.05 + 0.85 * v);
    });

  std::string polaritySource = "parameter";
  int         polarity = m_Polarity;
  const auto  polarityStart = std::chrono::steady_clock::now();
  if (polarity == 0)
  {
    polarity = SurfaceSensorMeshFilterDetail::DerivePolarity(
      input, this->GetIntensityImage(), mask.get(), boxStart, boxSize, threader, polaritySource);
    if (polarity == 0)
    {
      polarity = 1;
    }
  }
  m_ComputedPolarity = polarity;
  const double polaritySeconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - polarityStart).count();
  SMSMUpdateProgressOrAbort(this, 0.95);

  // The surface submodel.
  ModelType * output = this->GetOutput();
  output->Initialize();
  ModelType::SensorGroup group;
  std::ostringstream     defaultName;
  defaultName << "surface-" << static_cast<PrintType>(m_RegionLabel);
  group.name = m_GroupName.empty() ? defaultName.str() : m_GroupName;
  group.kind = ModelType::GroupKind::Surface;
  group.sourceLabel = static_cast<int>(m_RegionLabel);
  auto & p = group.parameters;
  p["generator"] = "SurfaceSensorMeshFilter";
  p["region-label"] = ToText(static_cast<double>(m_RegionLabel));
  p["target-number-of-faces"] = std::to_string(m_TargetNumberOfFaces);
  p["target-edge-length"] = ToText(m_TargetEdgeLength);
  p["effective-target-edge-length"] = ToText(surface.targetEdgeLength);
  p["maximum-edge-length"] = ToText(m_MaximumEdgeLength);
  p["effective-maximum-edge-length"] = ToText(surface.maximumEdgeLength);
  p["smoothing-iterations"] = std::to_string(m_SmoothingIterations);
  p["effective-smoothing-iterations"] = std::to_string(surface.smoothingIterations);
  p["smoothing-pass-band"] = ToText(parameters.smoothingPassBand);
  p["polarity"] = std::to_string(m_Polarity);
  p["effective-polarity"] = std::to_string(polarity);
  p["polarity-source"] = polaritySource;
  p["stiffness"] = ToText(m_Stiffness);
  p["allow-downsampling"] = m_AllowDownsampling ? "1" : "0";
  p["downsampling-factors"] = std::to_string(surface.downsamplingFactors[0]) + "x" +
                              std::to_string(surface.downsamplingFactors[1]) + "x" +
                              std::to_string(surface.downsamplingFactors[2]);
  p["simplification"] = "quadric error metric edge collapse (Garland-Heckbert plane quadrics)";
  p["dense-faces"] = std::to_string(surface.denseFaces);
  p["target-faces"] = std::to_string(surface.targetFaces);
  p["decimated-faces"] = std::to_string(surface.decimatedFaces);
  p["simplification-error-bound"] = ToText(surface.errorBound);
  p["kept-vertices"] = std::to_string(surface.keptVertices);
  p["faces"] = std::to_string(surface.finalFaces);
  p["dense-area"] = ToText(surface.denseArea);
  p["attempts"] = std::to_string(surface.attempts);
  p["components"] = std::to_string(surface.check.components);
  long euler = 0;
  for (long e : surface.check.componentEulerCharacteristics)
  {
    euler += e;
  }
  p["euler-characteristic"] = std::to_string(euler);
  p["enclosed-volume"] = ToText(surface.check.volume);
  std::ostringstream timings;
  timings << "label scan and mask " << maskSeconds << " s, " << surface.timings << "polarity " << polaritySeconds
          << " s";
  m_Timings = timings.str();
  if (!surface.notes.empty())
  {
    p["notes"] = surface.notes;
  }
  const ModelType::GroupIndexType g = output->AddGroup(group);

  const auto & points = surface.mesh.points;
  output->GetMasses().reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    ModelType::Mass mass;
    mass.position = ModelType::PointType(points[i].data());
    mass.group = g;
    mass.sensorKind = ModelType::SensorKind::Contour;
    mass.polarity = polarity;
    mass.normal = ModelType::VectorType(surface.normals[i].data());
    output->AddMass(mass);
  }
  // One spring per mesh edge, in sorted order.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(3 * surface.mesh.triangles.size());
  for (const auto & t : surface.mesh.triangles)
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      const std::uint32_t a = t[k];
      const std::uint32_t b = t[(k + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
    output->AddFace(t[0], t[1], t[2]);
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  output->GetSprings().reserve(edges.size());
  for (const auto & e : edges)
  {
    output->AddSpring(e.first, e.second, m_Stiffness);
  }
  output->Anchor();
  output->Validate();
  this->UpdateProgress(1.0F);
}

template <typename TLabelImage, typename TIntensityImage>
void
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  using PrintType = typename NumericTraits<LabelType>::PrintType;
  Superclass::PrintSelf(os, indent);
  os << indent << "RegionLabel: " << static_cast<PrintType>(m_RegionLabel) << std::endl;
  os << indent << "TargetNumberOfFaces: " << m_TargetNumberOfFaces << std::endl;
  os << indent << "TargetEdgeLength: " << m_TargetEdgeLength << std::endl;
  os << indent << "MaximumEdgeLength: " << m_MaximumEdgeLength << std::endl;
  os << indent << "SmoothingIterations: " << m_SmoothingIterations << std::endl;
  os << indent << "Polarity: " << m_Polarity << std::endl;
  os << indent << "Stiffness: " << m_Stiffness << std::endl;
  os << indent << "AllowDownsampling: " << (m_AllowDownsampling ? "On" : "Off") << std::endl;
  os << indent << "GroupName: " << (m_GroupName.empty() ? "(default)" : m_GroupName) << std::endl;
  os << indent << "SearchRegion: " << m_SearchRegion << std::endl;
  os << indent << "ComputedPolarity: " << m_ComputedPolarity << std::endl;
  os << indent << "Timings: " << m_Timings << std::endl;
}

} // end namespace itk

#endif // itkSurfaceSensorMeshFilter_hxx
