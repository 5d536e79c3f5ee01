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

#include "itkSMSMImageBuffer.h"

#include "itkMultiThreaderBase.h"
#include "itkNumericTraits.h"
#include "itkSMSMAbort.h"
#include "itkSMSMSurfaceMesh.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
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
  const IntensityImageType * intensity = this->GetIntensityImage();
  if (intensity == nullptr)
  {
    source = "default (no intensity image)";
    return 0;
  }
  const LabelImageType * label = this->GetLabelImage();
  const auto             region = label->GetBufferedRegion();
  // Voxels are visited in memory order of the box, which is the memory order of the whole image restricted to
  // the box; the box holds every voxel within two voxels of the region, so the layers below are those of the
  // whole image.
  const std::size_t nx = boxSize[0];
  const std::size_t ny = boxSize[1];
  const std::size_t nz = boxSize[2];
  const std::size_t nxy = nx * ny;
  // Layers: 1 = inner boundary voxels, 2 = second inner layer, 3 = outer shell voxels, 4 = second outer layer.
  std::vector<std::uint8_t> layer(mask.size(), 0);
  auto                      forNeighbours = [&](std::size_t i, auto && f) {
    const std::size_t x = i % nx;
    const std::size_t y = (i / nx) % ny;
    const std::size_t z = i / nxy;
    if (x > 0)
      f(i - 1);
    if (x + 1 < nx)
      f(i + 1);
    if (y > 0)
      f(i - nx);
    if (y + 1 < ny)
      f(i + nx);
    if (z > 0)
      f(i - nxy);
    if (z + 1 < nz)
      f(i + nxy);
  };
  std::vector<std::size_t> inner;
  std::vector<std::size_t> outer;
  // Memory order; the neighbours of a voxel in the order of forNeighbours. A voxel whose six neighbours are
  // all in the region touches no layer.
  for (std::size_t z = 0; z < nz; ++z)
  {
    for (std::size_t y = 0; y < ny; ++y)
    {
      const std::size_t rowStart = (z * ny + y) * nx;
      const bool        innerRow = y > 0 && y + 1 < ny && z > 0 && z + 1 < nz;
      for (std::size_t x = 0; x < nx; ++x)
      {
        const std::size_t i = rowStart + x;
        if (!mask[i])
        {
          continue;
        }
        if (innerRow && x > 0 && x + 1 < nx && mask[i - 1] && mask[i + 1] && mask[i - nx] && mask[i + nx] &&
            mask[i - nxy] && mask[i + nxy])
        {
          continue;
        }
        forNeighbours(i, [&](std::size_t j) {
          if (!mask[j] && layer[j] == 0)
          {
            layer[j] = 3;
            outer.push_back(j);
          }
          if (!mask[j] && layer[i] == 0)
          {
            layer[i] = 1;
            inner.push_back(i);
          }
        });
      }
    }
  }
  const std::size_t innerFirst = inner.size();
  const std::size_t outerFirst = outer.size();
  for (std::size_t k = 0; k < innerFirst; ++k)
  {
    forNeighbours(inner[k], [&](std::size_t j) {
      if (mask[j] && layer[j] == 0)
      {
        layer[j] = 2;
        inner.push_back(j);
      }
    });
  }
  for (std::size_t k = 0; k < outerFirst; ++k)
  {
    forNeighbours(outer[k], [&](std::size_t j) {
      if (!mask[j] && layer[j] == 0)
      {
        layer[j] = 4;
        outer.push_back(j);
      }
    });
  }
  // Same grid (size, spacing, origin, direction) for both images: the intensity voxel of a label voxel has
  // the same index (the physical round trip below gives it too), so it is read directly.
  const bool sameGrid = intensity->GetLargestPossibleRegion() == label->GetLargestPossibleRegion() &&
                        intensity->GetSpacing() == label->GetSpacing() &&
                        intensity->GetOrigin() == label->GetOrigin() &&
                        intensity->GetDirection() == label->GetDirection();
  const auto intensityRegion = intensity->GetBufferedRegion();
  auto       meanOf = [&](const std::vector<std::size_t> & voxels, std::size_t & count) {
    double                                   sum = 0.0;
    const typename LabelImageType::IndexType start = region.GetIndex();
    count = 0;
    for (std::size_t i : voxels)
    {
      typename LabelImageType::IndexType index;
      index[0] = start[0] + static_cast<IndexValueType>(boxStart[0] + i % nx);
      index[1] = start[1] + static_cast<IndexValueType>(boxStart[1] + (i / nx) % ny);
      index[2] = start[2] + static_cast<IndexValueType>(boxStart[2] + i / nxy);
      typename IntensityImageType::IndexType sampleIndex;
      bool                                   inside = false;
      if (sameGrid)
      {
        sampleIndex = index;
        inside = intensityRegion.IsInside(sampleIndex);
      }
      else
      {
        typename LabelImageType::PointType point;
        label->TransformIndexToPhysicalPoint(index, point);
        inside = intensity->TransformPhysicalPointToIndex(point, sampleIndex) && intensityRegion.IsInside(sampleIndex);
      }
      if (inside)
      {
        const double v = static_cast<double>(intensity->GetPixel(sampleIndex));
        if (std::isfinite(v))
        {
          sum += v;
          ++count;
        }
      }
    }
    return count > 0 ? sum / static_cast<double>(count) : 0.0;
  };
  std::size_t  innerCount = 0;
  std::size_t  outerCount = 0;
  const double innerMean = meanOf(inner, innerCount);
  const double outerMean = meanOf(outer, outerCount);
  if (innerCount == 0 || outerCount == 0)
  {
    source = "default (the intensity image does not cover both sides of the boundary)";
    return 0;
  }
  std::ostringstream os;
  os << "image (mean inside " << innerMean << ", outside " << outerMean << ")";
  source = os.str();
  return innerMean >= outerMean ? 1 : -1;
}

template <typename TLabelImage, typename TIntensityImage>
void
SurfaceSensorMeshFilter<TLabelImage, TIntensityImage>::GenerateData()
{
  using SurfaceSensorMeshFilterDetail::ToText;
  using PrintType = typename NumericTraits<LabelType>::PrintType;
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
  std::array<std::size_t, 3> searchLower{ { 0, 0, 0 } };
  std::array<std::size_t, 3> searchUpper{ { nx, ny, nz } }; // exclusive
  if (m_SearchRegion.GetNumberOfPixels() > 0)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      const auto start = static_cast<std::int64_t>(region.GetIndex(d));
      const auto first = static_cast<std::int64_t>(m_SearchRegion.GetIndex(d)) - start;
      const auto end = first + static_cast<std::int64_t>(m_SearchRegion.GetSize(d));
      searchLower[d] = static_cast<std::size_t>(std::clamp<std::int64_t>(first, 0, static_cast<std::int64_t>(size[d])));
      searchUpper[d] = static_cast<std::size_t>(
        std::clamp<std::int64_t>(end, static_cast<std::int64_t>(searchLower[d]), static_cast<std::int64_t>(size[d])));
    }
  }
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
      std::size_t first = searchLower[0];
      while (row[first] != regionLabel)
      {
        ++first;
      }
      std::size_t last = searchUpper[0] - 1;
      while (row[last] != regionLabel)
      {
        --last;
      }
      box = { { std::min(box[0], first), std::min(box[1], y), std::max(box[2], last), std::max(box[3], y) } };
    }
  };
  MultiThreaderBase * threader = this->GetMultiThreader();
  threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
  const std::size_t chunk = std::max<std::size_t>(1, (nz + 9) / 10);
  for (std::size_t z0 = 0; z0 < nz; z0 += chunk)
  {
    const std::size_t z1 = std::min(nz, z0 + chunk);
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
  std::vector<std::uint8_t> mask(boxSize[0] * boxSize[1] * boxSize[2], 0);
  for (std::size_t z = 0; z < boxSize[2]; ++z)
  {
    for (std::size_t y = 0; y < boxSize[1]; ++y)
    {
      const LabelType * row = buffer + ((z + boxStart[2]) * ny + (y + boxStart[1])) * nx + boxStart[0];
      std::uint8_t *    out = mask.data() + (z * boxSize[1] + y) * boxSize[0];
      for (std::size_t x = 0; x < boxSize[0]; ++x)
      {
        out[x] = static_cast<std::uint8_t>(row[x] == regionLabel);
      }
    }
  }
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
    SMSMComputeSurfaceMesh(mask.data(), boxSize, boxStart, matrix, origin, parameters, [this](double v) {
      SMSMUpdateProgressOrAbort(this, 0.05 + 0.85 * v);
    });

  std::string polaritySource = "parameter";
  int         polarity = m_Polarity;
  if (polarity == 0)
  {
    polarity = this->DerivePolarity(mask, boxStart, boxSize, polaritySource);
    if (polarity == 0)
    {
      polarity = 1;
    }
  }
  m_ComputedPolarity = polarity;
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
  m_Timings = surface.timings;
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
