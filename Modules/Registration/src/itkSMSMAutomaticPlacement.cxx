/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMAutomaticPlacement.h"

#include "detail/itkSMSMImageBlock.h"

#include "itkAffineTransform.h"
#include "itkImageMaskSpatialObject.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkImageRegionConstIterator.h"
#include "itkImageRegistrationMethodv4.h"
#include "itkMattesMutualInformationImageToImageMetricv4.h"
#include "itkMultiThreaderBase.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkRegistrationParameterScalesFromPhysicalShift.h"
#include "itkRegularStepGradientDescentOptimizerv4.h"
#include "itkSignedMaurerDistanceMapImageFilter.h"
#include "itkSimilarity3DTransform.h"
#include "itkSmoothingRecursiveGaussianImageFilter.h"
#include "itkVersor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <thread>

namespace itk
{
namespace
{
using FloatImageType = Image<float, 3>;
using MaskImageType = Image<unsigned char, 3>;
using SimilarityType = Similarity3DTransform<double>;
using AffineType = AffineTransform<double, 3>;
using Matrix3 = Matrix<double, 3, 3>;
using PointType = Point<double, 3>;
using VectorType = Vector<double, 3>;
using MattesType = MattesMutualInformationImageToImageMetricv4<FloatImageType, FloatImageType>;

/** Mattes mutual information on one work unit: its threaders otherwise split the samples into as many work units
 * as the global default, and the joint histogram's sum then depends on the number of threads. */
class OneWorkUnitMattesMetric : public MattesType
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OneWorkUnitMattesMetric);
  using Self = OneWorkUnitMattesMetric;
  using Superclass = MattesType;
  using Pointer = SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(OneWorkUnitMattesMetric, MattesType);

protected:
  OneWorkUnitMattesMetric()
  {
    this->m_DenseGetValueAndDerivativeThreader->SetNumberOfWorkUnits(1);
    this->m_SparseGetValueAndDerivativeThreader->SetNumberOfWorkUnits(1);
    this->SetMaximumNumberOfWorkUnits(1);
  }
  ~OneWorkUnitMattesMetric() override = default;
};
using MetricType = OneWorkUnitMattesMetric;
using MaskSpatialObjectType = ImageMaskSpatialObject<3>;

constexpr unsigned int SearchBins = 16;
constexpr double       MinimumOverlap = 0.7;
constexpr std::size_t  MaximumSearchPositions = 4096;
constexpr std::size_t  MaximumSearchPoints = 400;
/** Mutual information (nats) below which a placement is not trusted. */
constexpr double WeakMetric = 0.1;

/** The abort request of the placement running on this thread (SMSMAutomaticPlacementOptions::abortRequested):
 * polled only on the thread that called SMSMPlaceAutomatically, and true for good once it said so. */
struct AbortState
{
  std::function<bool()> requested;
  bool                  stopped{ false };
};
thread_local AbortState * t_Abort = nullptr;

/** Thrown on the calling thread when an abort is requested; SMSMPlaceAutomatically turns it into
 * itk::ProcessAborted. Not an ExceptionObject, so the steps that recover from a failed refinement let it pass. */
struct PlacementAborted
{};

/** True once an abort is requested (always false on worker threads). */
bool
AbortRequested()
{
  if (t_Abort == nullptr || t_Abort->stopped || !t_Abort->requested)
  {
    return t_Abort != nullptr && t_Abort->stopped;
  }
  t_Abort->stopped = t_Abort->requested();
  return t_Abort->stopped;
}

void
ThrowIfAbortRequested()
{
  if (AbortRequested())
  {
    throw PlacementAborted{};
  }
}

template <typename TImage>
typename TImage::Pointer
MakeImage(const StableMassSpringModel::PlacementImage & placement)
{
  auto                         image = TImage::New();
  typename TImage::SizeType    size;
  typename TImage::PointType   origin;
  typename TImage::SpacingType spacing;
  for (unsigned int d = 0; d < 3; ++d)
  {
    size[d] = placement.size[d];
    origin[d] = placement.origin[d];
    spacing[d] = placement.spacing[d];
  }
  image->SetRegions(typename TImage::RegionType(size));
  image->SetOrigin(origin);
  image->SetSpacing(spacing);
  image->SetDirection(placement.direction);
  image->Allocate();
  return image;
}

FloatImageType::Pointer
Smooth(const FloatImageType * image, double sigma)
{
  bool large = sigma > 0.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    large = large && image->GetLargestPossibleRegion().GetSize(d) >= 4;
  }
  auto copy = FloatImageType::New();
  if (!large)
  {
    copy->Graft(image);
    return copy;
  }
  auto smooth = SmoothingRecursiveGaussianImageFilter<FloatImageType, FloatImageType>::New();
  smooth->SetInput(image);
  smooth->SetSigma(sigma);
  smooth->SetNumberOfWorkUnits(1);
  smooth->Update();
  FloatImageType::Pointer result = smooth->GetOutput();
  result->DisconnectPipeline();
  return result;
}

/** Physical point to continuous index of an image: index = A (p - origin). */
struct IndexMap
{
  Matrix3   a;
  PointType origin;
  long      size[3]{ 0, 0, 0 };
  explicit IndexMap(const FloatImageType * image)
      : origin(image->GetOrigin())
  {
    const SMSMMatrix3 matrix = SMSMPhysicalToIndexMatrix(image);
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        a[r][c] = matrix[3 * r + c];
      }
      size[r] = static_cast<long>(image->GetLargestPossibleRegion().GetSize(r));
    }
  }
  bool
  Inside(const PointType & p) const
  {
    const VectorType q = a * (p - origin);
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!(q[d] >= -0.5 && q[d] <= size[d] - 0.5))
      {
        return false;
      }
    }
    return true;
  }
};

/** The value at the given quantile of an image's voxels. */
std::pair<double, double>
Range(std::vector<float> values)
{
  if (values.empty())
  {
    return { 0.0, 1.0 };
  }
  const auto lo = values.begin() + static_cast<std::ptrdiff_t>(0.01 * (values.size() - 1));
  std::nth_element(values.begin(), lo, values.end());
  const double low = *lo;
  const auto   hi = values.begin() + static_cast<std::ptrdiff_t>(0.99 * (values.size() - 1));
  std::nth_element(values.begin(), hi, values.end());
  const double high = *hi;
  return { low, high > low ? high : low + 1.0 };
}

unsigned int
Bin(double value, const std::pair<double, double> & range)
{
  const double t = (value - range.first) / (range.second - range.first);
  return static_cast<unsigned int>(std::clamp(t * SearchBins, 0.0, SearchBins - 1.0));
}

double
Entropy(const std::vector<unsigned int> & counts, double total)
{
  double h = 0.0;
  for (const unsigned int c : counts)
  {
    if (c > 0)
    {
      const double p = c / total;
      h -= p * std::log(p);
    }
  }
  return h;
}

/** A start of the global search: a rotation about the object's centre and where the centre goes. */
struct Candidate
{
  double       score{ -1.0 };
  unsigned int rotation{ 0 };
  PointType    centre;
};

std::vector<Matrix3>
CandidateRotations(double degrees)
{
  std::vector<Matrix3> rotations(1, Matrix3::GetIdentity());
  if (!(degrees > 0.0))
  {
    return rotations;
  }
  const double angle = degrees * itk::Math::pi / 180.0;
  const double directions[7][3] = { { 1, 0, 0 },  { 0, 1, 0 },  { 0, 0, 1 }, { 1, 1, 1 },
                                    { 1, 1, -1 }, { 1, -1, 1 }, { -1, 1, 1 } };
  for (const auto & d : directions)
  {
    VectorType axis;
    for (unsigned int k = 0; k < 3; ++k)
    {
      axis[k] = d[k];
    }
    axis.Normalize();
    for (const double sign : { 1.0, -1.0 })
    {
      Versor<double> versor;
      versor.Set(axis, sign * angle);
      rotations.push_back(versor.GetMatrix());
    }
  }
  return rotations;
}

/** Mattes mutual information of the placement image and the image under a transform, over the mask's voxels;
 * 0 when too few voxels land inside the image. */
double
EvaluateMetric(const FloatImageType *          fixed,
               const FloatImageType *          moving,
               const MaskSpatialObjectType *   mask,
               const Transform<double, 3, 3> * transform)
{
  auto metric = MetricType::New();
  metric->SetNumberOfHistogramBins(24);
  metric->SetUseMovingImageGradientFilter(false);
  metric->SetUseFixedImageGradientFilter(false);
  metric->SetMaximumNumberOfWorkUnits(1);
  metric->SetFixedImage(fixed);
  metric->SetMovingImage(moving);
  metric->SetFixedImageMask(mask);
  auto copy = transform->Clone();
  metric->SetMovingTransform(copy);
  try
  {
    metric->Initialize();
    return metric->GetValue();
  }
  catch (const ExceptionObject &)
  {
    return 0.0;
  }
}

/** Refines a transform in place with ImageRegistrationMethodv4: Mattes mutual information on the masked
 * placement image, regular-step gradient descent with scales from physical shifts. */
template <typename TTransform>
void
Refine(const FloatImageType *                fixed,
       const FloatImageType *                moving,
       const MaskSpatialObjectType *         mask,
       TTransform *                          transform,
       const std::vector<unsigned int> &     shrink,
       const std::vector<double> &           sigmas,
       unsigned int                          iterations,
       double                                maximumStep,
       const SMSMAutomaticPlacementOptions & options)
{
  using OptimizerType = RegularStepGradientDescentOptimizerv4<double>;
  using RegistrationType = ImageRegistrationMethodv4<FloatImageType, FloatImageType, TTransform>;
  using ScalesType = RegistrationParameterScalesFromPhysicalShift<MetricType>;
  auto metric = MetricType::New();
  metric->SetNumberOfHistogramBins(24);
  metric->SetUseMovingImageGradientFilter(false);
  metric->SetUseFixedImageGradientFilter(false);
  metric->SetMaximumNumberOfWorkUnits(1);
  metric->SetFixedImageMask(mask);
  auto scales = ScalesType::New();
  scales->SetMetric(metric);
  auto optimizer = OptimizerType::New();
  optimizer->SetScalesEstimator(scales);
  optimizer->SetDoEstimateLearningRateOnce(true);
  optimizer->SetMaximumStepSizeInPhysicalUnits(maximumStep);
  optimizer->SetLearningRate(1.0);
  optimizer->SetMinimumStepLength(1e-6);
  optimizer->SetRelaxationFactor(0.6);
  optimizer->SetGradientMagnitudeTolerance(1e-8);
  optimizer->SetNumberOfIterations(iterations);
  optimizer->SetNumberOfWorkUnits(1);
  auto registration = RegistrationType::New();
  registration->SetFixedImage(fixed);
  registration->SetMovingImage(moving);
  registration->SetMetric(metric);
  registration->SetOptimizer(optimizer);
  registration->SetInitialTransform(transform);
  registration->InPlaceOn();
  registration->SetNumberOfWorkUnits(1);
  const auto                                          levels = static_cast<unsigned int>(shrink.size());
  typename RegistrationType::ShrinkFactorsArrayType   shrinkFactors(levels);
  typename RegistrationType::SmoothingSigmasArrayType smoothingSigmas(levels);
  for (unsigned int l = 0; l < levels; ++l)
  {
    shrinkFactors[l] = shrink[l];
    smoothingSigmas[l] = sigmas[l];
  }
  registration->SetNumberOfLevels(levels);
  registration->SetShrinkFactorsPerLevel(shrinkFactors);
  registration->SetSmoothingSigmasPerLevel(smoothingSigmas);
  registration->SmoothingSigmasAreSpecifiedInPhysicalUnitsOn();
  registration->SetMetricSamplingStrategy(RegistrationType::MetricSamplingStrategyEnum::RANDOM);
  registration->SetMetricSamplingPercentage(0.4);
  registration->MetricSamplingReinitializeSeed(static_cast<int>(options.seed));
  // An abort request stops the optimizer at its next iteration (on every level), and the refinement then throws.
  ThrowIfAbortRequested();
  const auto stopWhenAborted = [raw = optimizer.GetPointer()](const EventObject &) {
    if (AbortRequested())
    {
      raw->StopOptimization();
    }
  };
  optimizer->AddObserver(IterationEvent(), stopWhenAborted);
  registration->Update();
  ThrowIfAbortRequested();
}

/** A placement copy as images: intensities, the object mask, and the region the metric is taken over with its
 * spatial object. */
struct PreparedCopy
{
  FloatImageType::Pointer        fixed;
  MaskImageType::Pointer         object;
  MaskImageType::Pointer         region;
  MaskSpatialObjectType::Pointer regionObject;
  double                         spacing{ 1.0 };
};

/** The images of a placement copy. The metric's region is the object mask dilated by 3 voxels for the tight copy,
 * and every voxel of the wide (context) copy, whose point is the anatomy around the object. */
PreparedCopy
PrepareCopy(const StableMassSpringModel::PlacementImage & placement, bool wholeRegion)
{
  PreparedCopy copy;
  copy.spacing = placement.spacing[0];
  copy.fixed = MakeImage<FloatImageType>(placement);
  std::copy(placement.intensities.begin(), placement.intensities.end(), copy.fixed->GetBufferPointer());
  copy.object = MakeImage<MaskImageType>(placement);
  std::copy(placement.mask.begin(), placement.mask.end(), copy.object->GetBufferPointer());
  copy.region = MakeImage<MaskImageType>(placement);
  if (wholeRegion)
  {
    copy.region->FillBuffer(1);
  }
  else
  {
    auto distance = SignedMaurerDistanceMapImageFilter<MaskImageType, FloatImageType>::New();
    distance->SetInput(copy.object);
    distance->SetUseImageSpacing(true);
    distance->SquaredDistanceOff();
    distance->InsideIsPositiveOff();
    distance->SetBackgroundValue(0);
    distance->SetNumberOfWorkUnits(1);
    distance->Update();
    const float *   d = distance->GetOutput()->GetBufferPointer();
    unsigned char * out = copy.region->GetBufferPointer();
    for (std::size_t i = 0; i < placement.GetNumberOfVoxels(); ++i)
    {
      out[i] = (placement.mask[i] != 0 || d[i] <= 3.0 * copy.spacing) ? 1 : 0;
    }
  }
  copy.regionObject = MaskSpatialObjectType::New();
  copy.regionObject->SetImage(copy.region);
  copy.regionObject->Update();
  return copy;
}

/** The physical points of a mask's voxels. */
std::vector<PointType>
MaskPoints(const MaskImageType * mask)
{
  std::vector<PointType> points;
  for (ImageRegionConstIteratorWithIndex<MaskImageType> it(mask, mask->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    if (it.Get() != 0)
    {
      PointType p;
      mask->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      points.push_back(p);
    }
  }
  return points;
}

/** The physical bounding box of an image's voxel centres. */
std::pair<PointType, PointType>
PhysicalBox(const FloatImageType * image)
{
  PointType lo;
  PointType hi;
  lo.Fill(1e300);
  hi.Fill(-1e300);
  const auto & size = image->GetLargestPossibleRegion().GetSize();
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    ContinuousIndex<double, 3> index;
    for (unsigned int d = 0; d < 3; ++d)
    {
      index[d] = ((corner >> d) & 1u) ? static_cast<double>(size[d]) - 1.0 : 0.0;
    }
    PointType p;
    image->TransformContinuousIndexToPhysicalPoint(index, p);
    for (unsigned int d = 0; d < 3; ++d)
    {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  return { lo, hi };
}

/** The voxels of the copy's region that the global search compares: every second voxel along each axis, thinned
 * evenly to at most MaximumSearchPoints. */
std::vector<MaskImageType::IndexType>
SearchIndices(const PreparedCopy & copy)
{
  std::vector<MaskImageType::IndexType> searchIndices;
  for (ImageRegionConstIteratorWithIndex<MaskImageType> it(copy.region, copy.region->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    const auto & index = it.GetIndex();
    if (it.Get() != 0 && index[0] % 2 == 0 && index[1] % 2 == 0 && index[2] % 2 == 0)
    {
      searchIndices.push_back(index);
    }
  }
  if (searchIndices.size() > MaximumSearchPoints)
  {
    const double                          stride = static_cast<double>(searchIndices.size()) / MaximumSearchPoints;
    std::vector<MaskImageType::IndexType> kept;
    for (std::size_t k = 0; k < MaximumSearchPoints; ++k)
    {
      kept.push_back(searchIndices[static_cast<std::size_t>(k * stride)]);
    }
    searchIndices.swap(kept);
  }
  return searchIndices;
}

/** The histogram bins of one smoothing level of the global search: of every image voxel and of the copy's search
 * points. */
struct SearchLevel
{
  std::vector<std::uint8_t> movingBins;
  std::vector<unsigned int> fixedBins;
};

SearchLevel
PrepareSearchLevel(const PreparedCopy &                          copy,
                   const FloatImageType *                        image,
                   const std::vector<MaskImageType::IndexType> & searchIndices,
                   double                                        sigma)
{
  SearchLevel                   level;
  const FloatImageType::Pointer fixedSmooth = Smooth(copy.fixed, sigma);
  const FloatImageType::Pointer movingSmooth = Smooth(image, sigma);
  const float *                 values = movingSmooth->GetBufferPointer();
  const std::size_t             count = movingSmooth->GetBufferedRegion().GetNumberOfPixels();
  // The range from every 7th voxel: a percentile needs no more.
  std::vector<float> sampled;
  sampled.reserve(count / 7 + 1);
  for (std::size_t i = 0; i < count; i += 7)
  {
    sampled.push_back(values[i]);
  }
  const auto movingRange = Range(std::move(sampled));
  level.movingBins.resize(count);
  for (std::size_t i = 0; i < count; ++i)
  {
    level.movingBins[i] = static_cast<std::uint8_t>(Bin(values[i], movingRange));
  }
  std::vector<float> fixedValues(searchIndices.size());
  for (std::size_t i = 0; i < searchIndices.size(); ++i)
  {
    fixedValues[i] = fixedSmooth->GetPixel(searchIndices[i]);
  }
  const auto fixedRange = Range(fixedValues);
  level.fixedBins.resize(fixedValues.size());
  for (std::size_t i = 0; i < fixedValues.size(); ++i)
  {
    level.fixedBins[i] = Bin(fixedValues[i], fixedRange);
  }
  return level;
}

/** The normalised mutual information of the search points and the image's bins from their joint histogram, or -1
 * when fewer than MinimumOverlap of the points land inside the image. */
double
SearchScore(const std::vector<unsigned int> & joint, std::size_t inside, std::size_t points)
{
  if (inside < MinimumOverlap * points || inside == 0)
  {
    return -1.0;
  }
  std::vector<unsigned int> marginalA(SearchBins);
  std::vector<unsigned int> marginalB(SearchBins);
  for (unsigned int a = 0; a < SearchBins; ++a)
  {
    for (unsigned int b = 0; b < SearchBins; ++b)
    {
      marginalA[a] += joint[a * SearchBins + b];
      marginalB[b] += joint[a * SearchBins + b];
    }
  }
  const double total = static_cast<double>(inside);
  const double hab = Entropy(joint, total);
  return hab > 0.0 ? (Entropy(marginalA, total) + Entropy(marginalB, total)) / hab : 1.0;
}

/** Appends to out the score of every position of the object's centre for one rotation of the search points. */
void
ScanPositions(const SearchLevel &            level,
              const IndexMap &               movingMap,
              const std::vector<PointType> & searchPoints,
              const PointType &              centre,
              const Matrix3 &                rotation,
              unsigned int                   r,
              const std::vector<PointType> & positions,
              std::vector<Candidate> &       out)
{
  const long nx = movingMap.size[0];
  const long ny = movingMap.size[1];
  const long nz = movingMap.size[2];
  // Index offsets of the rotated points relative to the centre's index, rounded to whole voxels (the search
  // images are smoothed over two voxels at least, so the rounding costs nothing that matters).
  const std::size_t n = searchPoints.size();
  std::vector<long> ox(n);
  std::vector<long> oy(n);
  std::vector<long> oz(n);
  std::vector<long> linear(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const VectorType offset = movingMap.a * (rotation * (searchPoints[i] - centre));
    ox[i] = std::lround(offset[0]);
    oy[i] = std::lround(offset[1]);
    oz[i] = std::lround(offset[2]);
    linear[i] = (oz[i] * ny + oy[i]) * nx + ox[i];
  }
  std::vector<unsigned int> joint(SearchBins * SearchBins);
  for (const PointType & position : positions)
  {
    if (AbortRequested())
    {
      return;
    }
    const VectorType base = movingMap.a * (position - movingMap.origin);
    const long       bx = std::lround(base[0]);
    const long       by = std::lround(base[1]);
    const long       bz = std::lround(base[2]);
    const long       bl = (bz * ny + by) * nx + bx;
    std::fill(joint.begin(), joint.end(), 0u);
    std::size_t inside = 0;
    for (std::size_t i = 0; i < n; ++i)
    {
      const long x = bx + ox[i];
      const long y = by + oy[i];
      const long z = bz + oz[i];
      if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz)
      {
        continue;
      }
      ++joint[level.fixedBins[i] * SearchBins + level.movingBins[static_cast<std::size_t>(bl + linear[i])]];
      ++inside;
    }
    const double score = SearchScore(joint, inside, n);
    if (score >= 0.0)
    {
      out.push_back({ score, r, position });
    }
  }
}

/** The lattice of positions of the object's centre over the image's physical box: the step grows from fineStep by
 * 10% until at most MaximumSearchPositions positions remain. */
std::vector<PointType>
SearchLattice(const FloatImageType * image, double fineStep, double & step)
{
  const auto [lo, hi] = PhysicalBox(image);
  step = fineStep;
  std::size_t counts[3];
  for (;;)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      counts[d] = static_cast<std::size_t>(std::floor((hi[d] - lo[d]) / step)) + 1;
    }
    if (counts[0] * counts[1] * counts[2] <= MaximumSearchPositions)
    {
      break;
    }
    step *= 1.1;
  }
  std::vector<PointType> positions;
  for (std::size_t k = 0; k < counts[2]; ++k)
  {
    for (std::size_t j = 0; j < counts[1]; ++j)
    {
      for (std::size_t i = 0; i < counts[0]; ++i)
      {
        PointType         p;
        const std::size_t ijk[3] = { i, j, k };
        for (unsigned int d = 0; d < 3; ++d)
        {
          p[d] = 0.5 * (lo[d] + hi[d]) + (static_cast<double>(ijk[d]) - 0.5 * (counts[d] - 1)) * step;
        }
        positions.push_back(p);
      }
    }
  }
  return positions;
}

/** The positions of a cube of (2 half + 1)^3 lattice points of the given step around a centre. */
std::vector<PointType>
LatticeAround(const PointType & centre, int half, double step)
{
  std::vector<PointType> around;
  for (int z = -half; z <= half; ++z)
  {
    for (int y = -half; y <= half; ++y)
    {
      for (int x = -half; x <= half; ++x)
      {
        PointType p = centre;
        p[0] += x * step;
        p[1] += y * step;
        p[2] += z * step;
        around.push_back(p);
      }
    }
  }
  return around;
}

/** At most count candidates, best first, none of the same rotation as a better one within distance. */
std::vector<Candidate>
DistinctCandidates(const std::vector<Candidate> & candidates, std::size_t count, double distance)
{
  std::vector<Candidate> seeds;
  for (const Candidate & c : candidates)
  {
    if (seeds.size() >= count)
    {
      break;
    }
    const bool close = std::any_of(seeds.begin(), seeds.end(), [&](const Candidate & other) {
      return other.rotation == c.rotation && other.centre.EuclideanDistanceTo(c.centre) < distance;
    });
    if (!close)
    {
      seeds.push_back(c);
    }
  }
  return seeds;
}

/** Runs scan(k, out) for k in [0, count) in parallel and gives all candidates found, best first (in the order of
 * k among equal scores, whatever the number of threads). */
std::vector<Candidate>
ScanInParallel(std::size_t count, const std::function<void(std::size_t, std::vector<Candidate> &)> & scan)
{
  std::vector<std::vector<Candidate>> found(count);
  MultiThreaderBase::New()->ParallelizeArray(
    0, static_cast<SizeValueType>(count), [&](SizeValueType k) { scan(k, found[k]); }, nullptr);
  ThrowIfAbortRequested();
  std::vector<Candidate> candidates;
  for (const auto & list : found)
  {
    candidates.insert(candidates.end(), list.begin(), list.end());
  }
  std::stable_sort(
    candidates.begin(), candidates.end(), [](const Candidate & a, const Candidate & b) { return a.score > b.score; });
  return candidates;
}

/** The global search: the normalised mutual information (16 bins) of the copy and the image, both smoothed, over
 * at most MaximumSearchPoints voxels of the copy's region, for the object's centre on a lattice over the image and
 * each candidate rotation, best first. A position counts when 70% of the points land inside the image. When the
 * image is large for the copy, the lattice is coarser than two copy voxels: it is searched on images smoothed over
 * half its step, then the best starts again on a fine lattice around them. step returns the final lattice step. */
std::vector<Candidate>
GlobalSearch(const PreparedCopy &         copy,
             const PointType &            centre,
             const FloatImageType *       image,
             const std::vector<Matrix3> & rotations,
             double &                     step)
{
  const auto             searchIndices = SearchIndices(copy);
  std::vector<PointType> searchPoints(searchIndices.size());
  for (std::size_t i = 0; i < searchIndices.size(); ++i)
  {
    copy.region->TransformIndexToPhysicalPoint(searchIndices[i], searchPoints[i]);
  }
  const IndexMap movingMap(image);
  const auto     scan = [&](const SearchLevel &            level,
                        unsigned int                   r,
                        const std::vector<PointType> & positions,
                        std::vector<Candidate> &       out) {
    ScanPositions(level, movingMap, searchPoints, centre, rotations[r], r, positions, out);
  };

  const double                 fineStep = 2.0 * copy.spacing;
  const std::vector<PointType> positions = SearchLattice(image, fineStep, step);
  const bool                   twoStages = step > 1.05 * fineStep;
  const SearchLevel            fine = PrepareSearchLevel(copy, image, searchIndices, fineStep);
  const SearchLevel coarse = twoStages ? PrepareSearchLevel(copy, image, searchIndices, 0.5 * step) : SearchLevel{};
  std::vector<Candidate> candidates =
    ScanInParallel(rotations.size(), [&](std::size_t r, std::vector<Candidate> & out) {
      scan(twoStages ? coarse : fine, static_cast<unsigned int>(r), positions, out);
    });
  if (!twoStages)
  {
    return candidates;
  }
  // The best distinct coarse starts, each searched again on a fine lattice of +-step around it.
  constexpr std::size_t        FineStarts = 16;
  const std::vector<Candidate> seeds = DistinctCandidates(candidates, FineStarts, 1.5 * step);
  const int                    half = std::min(4, static_cast<int>(std::ceil(step / fineStep)));
  const double                 localStep = step / half;
  candidates = ScanInParallel(seeds.size(), [&](std::size_t k, std::vector<Candidate> & out) {
    scan(fine, seeds[k].rotation, LatticeAround(seeds[k].centre, half, localStep), out);
  });
  step = localStep;
  return candidates;
}

/** The part of the image a pose can reach: the copy's box mapped by it, with a margin of half the box's size, so
 * that the smoothing of the refinement does not grow with the image. */
FloatImageType::ConstPointer
CropFor(const FloatImageType * image, const FloatImageType * fixed, const Transform<double, 3, 3> * pose)
{
  FloatImageType::ConstPointer moving = image;
  ContinuousIndex<double, 3>   first;
  ContinuousIndex<double, 3>   last;
  first.Fill(1e300);
  last.Fill(-1e300);
  const auto & size = fixed->GetLargestPossibleRegion().GetSize();
  double       extent = 0.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    extent = std::max(extent, size[d] * fixed->GetSpacing()[d]);
  }
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    ContinuousIndex<double, 3> index;
    for (unsigned int d = 0; d < 3; ++d)
    {
      index[d] = ((corner >> d) & 1u) ? static_cast<double>(size[d]) - 1.0 : 0.0;
    }
    PointType p;
    fixed->TransformContinuousIndexToPhysicalPoint(index, p);
    const PointType q = pose->TransformPoint(p);
    for (unsigned int sign = 0; sign < 8; ++sign)
    {
      PointType r = q;
      for (unsigned int d = 0; d < 3; ++d)
      {
        r[d] += ((sign >> d) & 1u) ? 0.5 * extent : -0.5 * extent;
      }
      ContinuousIndex<double, 3> c;
      image->TransformPhysicalPointToContinuousIndex(r, c);
      for (unsigned int d = 0; d < 3; ++d)
      {
        first[d] = std::min(first[d], c[d]);
        last[d] = std::max(last[d], c[d]);
      }
    }
  }
  const auto &               largest = image->GetLargestPossibleRegion();
  FloatImageType::RegionType crop;
  bool                       valid = true;
  for (unsigned int d = 0; d < 3; ++d)
  {
    const double lower = std::max<double>(largest.GetIndex(d), std::floor(first[d]));
    const double upper = std::min<double>(largest.GetUpperIndex()[d], std::ceil(last[d]));
    valid = valid && upper - lower >= 3.0;
    crop.SetIndex(d, static_cast<IndexValueType>(valid ? lower : largest.GetIndex(d)));
    crop.SetSize(d, valid ? static_cast<SizeValueType>(upper - lower + 1) : 1);
  }
  if (valid && crop.GetNumberOfPixels() < largest.GetNumberOfPixels())
  {
    auto roi = RegionOfInterestImageFilter<FloatImageType, FloatImageType>::New();
    roi->SetInput(image);
    roi->SetRegionOfInterest(crop);
    roi->Update();
    moving = roi->GetOutput();
  }
  return moving;
}

/** A refined start: its transform, its metric on the copy it was refined on, and how far it moves the object. */
struct Pose
{
  SimilarityType::Pointer transform;
  double                  metric{ 0.0 };
  double                  motion{ 0.0 };
  bool                    rest{ false };
};

/** How far a similarity moves the object (mm): the motion of its centre plus the arc length of the rotation and
 * the change of size at the object's radius. */
double
Motion(const SimilarityType * transform, const PointType & centre, double radius)
{
  const double angle = 2.0 * std::acos(std::min(1.0, std::abs(transform->GetVersor().GetW())));
  return transform->TransformPoint(centre).EuclideanDistanceTo(centre) + radius * angle +
         radius * std::abs(std::log(std::max(transform->GetScale(), 1e-6)));
}

bool
WithinBounds(const SimilarityType * transform, const SMSMAutomaticPlacementOptions & options)
{
  const double angle = 2.0 * std::acos(std::min(1.0, std::abs(transform->GetVersor().GetW()))) * 180.0 / itk::Math::pi;
  const double scale = transform->GetScale();
  return scale >= options.minimumScale && scale <= options.maximumScale && angle <= options.maximumRotationDegrees;
}

/** Each start refined on the coarse level of a copy (images smoothed by one copy voxel, shrunk by 2), with its
 * final metric; starts that leave the image are dropped. */
std::vector<Pose>
RefineStarts(const PreparedCopy &                                  copy,
             const FloatImageType *                                image,
             std::vector<std::pair<SimilarityType::Pointer, bool>> starts,
             const PointType &                                     centre,
             double                                                radius,
             const SMSMAutomaticPlacementOptions &                 options)
{
  const double                  s = copy.spacing;
  const FloatImageType::Pointer fixedCoarse = Smooth(copy.fixed, s);
  std::vector<Pose>             poses;
  for (auto & [start, rest] : starts)
  {
    const FloatImageType::Pointer movingCoarse = Smooth(CropFor(image, copy.fixed, start), s);
    try
    {
      Refine<SimilarityType>(
        fixedCoarse, movingCoarse, copy.regionObject, start.GetPointer(), { 2 }, { 0.0 }, 40, s, options);
    }
    catch (const ExceptionObject &)
    {
      continue; // the start drifted out of the image
    }
    Pose pose;
    pose.transform = start;
    pose.metric = EvaluateMetric(fixedCoarse, movingCoarse, copy.regionObject, start);
    pose.motion = Motion(start, centre, radius);
    pose.rest = rest;
    poses.push_back(pose);
  }
  return poses;
}

/** The pose to keep: among the poses within the bounds, those whose metric is within the metric's noise of the
 * best (a relative 2%), and of those the one that moves the object least. Null when no pose is within the
 * bounds. */
const Pose *
ChoosePose(const std::vector<Pose> & poses, const SMSMAutomaticPlacementOptions & options)
{
  double best = 0.0;
  for (const Pose & pose : poses)
  {
    if (WithinBounds(pose.transform, options))
    {
      best = std::min(best, pose.metric);
    }
  }
  if (!(best < 0.0))
  {
    return nullptr;
  }
  const Pose * chosen = nullptr;
  for (const Pose & pose : poses)
  {
    if (WithinBounds(pose.transform, options) && pose.metric <= best * (1.0 - options.metricTolerance) &&
        (chosen == nullptr || pose.motion < chosen->motion))
    {
      chosen = &pose;
    }
  }
  return chosen;
}

SimilarityType::Pointer
CopyOf(const SimilarityType * transform)
{
  auto copy = SimilarityType::New();
  copy->SetFixedParameters(transform->GetFixedParameters());
  copy->SetParameters(transform->GetParameters());
  return copy;
}

/** The winner refined on the tight copy: first its coarse level (when the winner comes from the wide copy),
 * then two levels. The wide copy vets each step: a refinement that leaves the limits, or that matches the
 * anatomy around the object worse than the metric's noise allows, is not kept (a low-contrast structure's tight
 * copy alone can pull the pose onto a look-alike). */
SimilarityType::Pointer
RefineOnTightCopy(SimilarityType::Pointer               winner,
                  const PreparedCopy &                  tight,
                  const PreparedCopy &                  wide,
                  bool                                  hasContext,
                  const FloatImageType *                image,
                  const SMSMAutomaticPlacementOptions & options)
{
  const auto wideMetric = [&](const SimilarityType * t) {
    return EvaluateMetric(wide.fixed, CropFor(image, wide.fixed, t), wide.regionObject, t);
  };
  double     vetted = hasContext ? wideMetric(winner) : 0.0;
  const auto accept = [&](const SimilarityType * candidate) {
    if (!WithinBounds(candidate, options))
    {
      return false;
    }
    if (!hasContext)
    {
      return true;
    }
    const double value = wideMetric(candidate);
    if (value <= vetted * (1.0 - options.metricTolerance))
    {
      vetted = std::min(vetted, value);
      return true;
    }
    return false;
  };
  if (hasContext)
  {
    auto start = CopyOf(winner);
    try
    {
      Refine<SimilarityType>(Smooth(tight.fixed, tight.spacing),
                             Smooth(CropFor(image, tight.fixed, start), tight.spacing),
                             tight.regionObject,
                             start.GetPointer(),
                             { 2 },
                             { 0.0 },
                             40,
                             tight.spacing,
                             options);
      if (accept(start))
      {
        winner = start;
      }
    }
    catch (const ExceptionObject &)
    {
      // keep the wide copy's pose
    }
  }
  auto refined = CopyOf(winner);
  try
  {
    Refine<SimilarityType>(tight.fixed,
                           CropFor(image, tight.fixed, refined),
                           tight.regionObject,
                           refined.GetPointer(),
                           { 2, 1 },
                           { tight.spacing, 0.0 },
                           30,
                           0.5 * tight.spacing,
                           options);
    if (accept(refined))
    {
      winner = refined;
    }
  }
  catch (const ExceptionObject &)
  {
    // keep the coarse result
  }
  return winner;
}

/** An affine refinement of the similarity `winner`, kept in `result` when it matches at least as well and its scale
 * is within the limits. */
void
RefineAffine(SMSMAutomaticPlacementResult &        result,
             const SimilarityType *                winner,
             const PointType &                     centre,
             const PreparedCopy &                  tight,
             const FloatImageType *                moving,
             const SMSMAutomaticPlacementOptions & options)
{
  auto affine = AffineType::New();
  affine->SetCenter(centre);
  affine->SetMatrix(winner->GetMatrix());
  affine->SetTranslation(winner->GetTranslation());
  try
  {
    Refine<AffineType>(
      tight.fixed, moving, tight.regionObject, affine, { 1 }, { 0.0 }, 30, 0.5 * tight.spacing, options);
    const double value = EvaluateMetric(tight.fixed, moving, tight.regionObject, affine);
    const double scale = std::cbrt(std::abs(vnl_determinant(affine->GetMatrix().GetVnlMatrix())));
    if (value <= result.metric && scale >= options.minimumScale && scale <= options.maximumScale)
    {
      result.metric = value;
      result.scale = scale;
      result.transform = affine.GetPointer();
    }
  }
  catch (const ExceptionObject &)
  {
    // keep the similarity
  }
}

/** The overlap of the placed object with the image and the strength of the match: a weak or partial placement is
 * not trusted, with a warning that says why. */
void
AssessReliability(SMSMAutomaticPlacementResult & result,
                  const std::vector<PointType> & objectPoints,
                  const IndexMap &               fullMap,
                  bool                           hasContext)
{
  std::size_t inside = 0;
  for (const PointType & p : objectPoints)
  {
    inside += fullMap.Inside(result.transform->TransformPoint(p)) ? 1 : 0;
  }
  result.overlap = static_cast<double>(inside) / static_cast<double>(objectPoints.size());
  std::ostringstream text;
  // The better of the two copies' matches: a structure of little contrast is recognised by its surroundings, one in
  // a uniform background by itself.
  const double evidence = std::max(-result.metric, hasContext ? -result.contextMetric : 0.0);
  if (evidence < WeakMetric)
  {
    result.trusted = false;
    text << "the placement's mutual information is weak (" << evidence << " nats, below " << WeakMetric
         << "): the image may not show the model's object; check the placement (place only, no iterations) or give "
            "an initial transform";
    result.warnings.push_back(text.str());
  }
  if (result.overlap < 0.9)
  {
    result.trusted = false;
    text.str("");
    text << "only " << std::lround(100 * result.overlap) << "% of the model's object lands inside the image";
    result.warnings.push_back(text.str());
  }
}

/** SMSMPlaceAutomatically without the handling of an abort request. */
SMSMAutomaticPlacementResult
PlaceAutomatically(const StableMassSpringModel::PlacementImage & placement,
                   const Image<float, 3> *                       image,
                   const SMSMAutomaticPlacementOptions &         options,
                   const StableMassSpringModel::PlacementImage & context)
{
  if (placement.IsEmpty())
  {
    itkGenericExceptionMacro("The model has no placement image, so it cannot place itself; place it at rest, or "
                             "give an initial transform or landmarks.");
  }
  if (image == nullptr || image->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
  {
    itkGenericExceptionMacro("No image to place the model in.");
  }
  StableMassSpringModel::ValidatePlacementImage(placement);
  StableMassSpringModel::ValidatePlacementImage(context);
  SMSMAutomaticPlacementResult result;

  // The copies: the tight one (object and a small margin) that the pose is refined on, and the wide one (the
  // object in its anatomy) that the global search and the choice among starts use; models without the wide copy
  // use the tight one throughout.
  const PreparedCopy           tight = PrepareCopy(placement, false);
  const bool                   hasContext = !context.IsEmpty();
  const PreparedCopy           wide = hasContext ? PrepareCopy(context, true) : tight;
  const std::vector<PointType> objectPoints = MaskPoints(tight.object);
  PointType                    centre;
  centre.Fill(0.0);
  for (const PointType & p : objectPoints)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      centre[d] += p[d] / static_cast<double>(objectPoints.size());
    }
  }
  double radius = 0.0;
  for (const PointType & p : objectPoints)
  {
    radius += p.SquaredEuclideanDistanceTo(centre) / static_cast<double>(objectPoints.size());
  }
  radius = std::max(std::sqrt(radius), tight.spacing);

  // 1. The global search over the image.
  const std::vector<Matrix3>   rotations = CandidateRotations(options.candidateRotationDegrees);
  double                       step = 0.0;
  const std::vector<Candidate> candidates = GlobalSearch(wide, centre, image, rotations, step);
  if (candidates.empty())
  {
    const auto [lo, hi] = PhysicalBox(image);
    const auto &       size = context.IsEmpty() ? placement.size : context.size;
    std::ostringstream msg;
    msg << "Automatic placement failed: the model's placement image (" << size[0] * wide.spacing << " x "
        << size[1] * wide.spacing << " x " << size[2] * wide.spacing << " mm) does not overlap the image ("
        << (hi[0] - lo[0]) << " x " << (hi[1] - lo[1]) << " x " << (hi[2] - lo[2]) << " mm) by " << 100 * MinimumOverlap
        << "% anywhere; place the model at rest or give an initial transform.";
    itkGenericExceptionMacro(<< msg.str());
  }

  // 2. The best distinct starts, and the rest position when the object lies in the image there.
  const auto makeStart = [&](const Matrix3 & rotation, const PointType & target) {
    auto transform = SimilarityType::New();
    transform->SetCenter(centre);
    Versor<double> versor;
    versor.Set(rotation);
    transform->SetRotation(versor);
    transform->SetTranslation(target - centre);
    return transform;
  };
  std::vector<std::pair<SimilarityType::Pointer, bool>> starts;
  std::vector<Candidate>                                chosen;
  for (const Candidate & c : candidates)
  {
    if (chosen.size() >= std::max(1u, options.refinedCandidates))
    {
      break;
    }
    const bool close = std::any_of(chosen.begin(), chosen.end(), [&](const Candidate & other) {
      return other.rotation == c.rotation && other.centre.EuclideanDistanceTo(c.centre) < 3.0 * step;
    });
    if (!close)
    {
      chosen.push_back(c);
      starts.emplace_back(makeStart(rotations[c.rotation], c.centre), false);
    }
  }
  const IndexMap fullMap(image);
  std::size_t    restInside = 0;
  for (const PointType & p : objectPoints)
  {
    restInside += fullMap.Inside(p) ? 1 : 0;
  }
  const bool restOverlaps = restInside >= MinimumOverlap * objectPoints.size();
  if (restOverlaps)
  {
    starts.emplace_back(makeStart(Matrix3::GetIdentity(), centre), true);
    result.restMetric = EvaluateMetric(tight.fixed, image, tight.regionObject, starts.back().first);
  }

  // 3. Every start refined on the wide copy's coarse level; the bounds are limits of the search, and among the
  // poses that match equally well the least motion wins.
  const std::vector<Pose> poses = RefineStarts(wide, image, starts, centre, radius, options);
  const Pose *            pose = ChoosePose(poses, options);
  SimilarityType::Pointer winner;
  if (pose == nullptr)
  {
    if (!restOverlaps)
    {
      std::ostringstream msg;
      msg << "Automatic placement failed: no pose within the search's limits (scale " << options.minimumScale << "-"
          << options.maximumScale << ", rotation up to " << options.maximumRotationDegrees
          << " degrees) matches the image, and the model's rest position lies outside it; place the model with an "
             "initial transform or landmarks, or check that the image shows the model's structure.";
      itkGenericExceptionMacro(<< msg.str());
    }
    result.trusted = false;
    result.fallback = "rest";
    result.warnings.push_back("no pose within the search's limits matches the image, so the model starts at its "
                              "rest position; check the result, or give an initial transform or landmarks");
    winner = makeStart(Matrix3::GetIdentity(), centre);
  }
  else
  {
    winner = CopyOf(pose->transform);
    result.atRest = pose->rest;
    // 4. The winner refined on the tight copy, vetted by the wide copy.
    winner = RefineOnTightCopy(winner, tight, wide, hasContext, image, options);
  }
  const FloatImageType::ConstPointer moving = CropFor(image, tight.fixed, winner);
  result.metric = EvaluateMetric(tight.fixed, moving, tight.regionObject, winner);
  if (hasContext)
  {
    result.contextMetric = EvaluateMetric(wide.fixed, CropFor(image, wide.fixed, winner), wide.regionObject, winner);
  }
  result.scale = winner->GetScale();
  result.rotationDegrees = 2.0 * std::acos(std::min(1.0, std::abs(winner->GetVersor().GetW()))) * 180.0 / itk::Math::pi;
  result.centreShift = winner->TransformPoint(centre).EuclideanDistanceTo(centre);
  result.transform = winner.GetPointer();

  // 5. Optionally an affine refinement.
  if (options.affine)
  {
    RefineAffine(result, winner, centre, tight, moving, options);
  }

  // 6. Reliability.
  AssessReliability(result, objectPoints, fullMap, hasContext);
  return result;
}
} // namespace

SMSMAutomaticPlacementResult
SMSMPlaceAutomatically(const StableMassSpringModel::PlacementImage & placement,
                       const Image<float, 3> *                       image,
                       const SMSMAutomaticPlacementOptions &         options,
                       const StableMassSpringModel::PlacementImage & context)
{
  AbortState         state{ options.abortRequested };
  AbortState * const outer = t_Abort;
  t_Abort = &state;
  try
  {
    ThrowIfAbortRequested();
    SMSMAutomaticPlacementResult result = PlaceAutomatically(placement, image, options, context);
    t_Abort = outer;
    return result;
  }
  catch (const PlacementAborted &)
  {
    t_Abort = outer;
    ProcessAborted aborted(__FILE__, __LINE__);
    aborted.SetDescription("Automatic placement: aborted on request (SMSMAutomaticPlacementOptions::abortRequested); "
                           "no placement was found.");
    throw aborted;
  }
  catch (...)
  {
    t_Abort = outer;
    throw;
  }
}

double
SMSMPlacementCopyMatch(const StableMassSpringModel::PlacementImage & copy,
                       bool                                          wholeRegion,
                       const Image<float, 3> *                       image,
                       const Transform<double, 3, 3> *               transform)
{
  if (copy.IsEmpty() || image == nullptr || transform == nullptr)
  {
    return 0.0;
  }
  const PreparedCopy prepared = PrepareCopy(copy, wholeRegion);
  return -EvaluateMetric(prepared.fixed, CropFor(image, prepared.fixed, transform), prepared.regionObject, transform);
}

} // end namespace itk
