/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMPhantom.h"

#include "itkDiscreteGaussianImageFilter.h"
#include "itkMacro.h"
#include "itkMath.h"
#include "itkMultiThreaderBase.h"
#include "itkSMSMImageIO.h"
#include "itkSmoothingRecursiveGaussianImageFilter.h"
#include "itksys/SystemTools.hxx"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <new>
#include <random>
#include <sstream>

namespace itk
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------------------
// Portable random numbers: std::mt19937 is fully specified by the standard, and so is std::seed_seq; the
// distributions below are our own, so the same seed gives the same numbers with any standard library.
enum class Stream : std::uint32_t
{
  Deformation = 1,
  Gaps = 2,
  Noise = 3
};

std::mt19937
MakeEngine(std::uint32_t seed, Stream stream)
{
  std::seed_seq sequence{ seed, static_cast<std::uint32_t>(stream), 0x534d534dU };
  return std::mt19937(sequence);
}

/** Uniform in [0, 1) with 53 random bits. */
double
Uniform(std::mt19937 & engine)
{
  const std::uint64_t a = static_cast<std::uint64_t>(engine()) >> 5;
  const std::uint64_t b = static_cast<std::uint64_t>(engine()) >> 6;
  return static_cast<double>((a << 26) | b) * (1.0 / 9007199254740992.0);
}

double
Uniform(std::mt19937 & engine, double low, double high)
{
  return low + (high - low) * Uniform(engine);
}

/** Box-Muller on two 32-bit draws: two independent standard normal numbers. */
void
NormalPair(std::mt19937 & engine, double & n0, double & n1)
{
  const double u1 = (static_cast<double>(engine()) + 0.5) * (1.0 / 4294967296.0); // in (0, 1)
  const double u2 = (static_cast<double>(engine()) + 0.5) * (1.0 / 4294967296.0);
  const double radius = std::sqrt(-2.0 * std::log(u1));
  n0 = radius * std::cos(2.0 * Pi * u2);
  n1 = radius * std::sin(2.0 * Pi * u2);
}

// ---------------------------------------------------------------------------------------------------------
// Canonical shapes (mm).
namespace ventricle
{
constexpr double OuterRadius = 25.0;
constexpr double OuterHalfLength = 40.0;
constexpr double InnerRadius = 16.0;
constexpr double InnerHalfLength = 32.0;
constexpr double BaseZ = 12.0;
constexpr double WallIntensity = 100.0;
constexpr double PoolIntensity = 20.0;
constexpr double OutsideIntensity = 10.0;
constexpr double DefaultBlurFWHM = 8.0;
constexpr double DefaultNoise = 0.1;
constexpr double BoundingRadius = 40.0; // the whole shape is within this distance of the origin (the apex)
} // namespace ventricle

namespace cartilage
{
// The shield opens posteriorly (+y; anterior is -y as in LPS world coordinates); superior is +z.
constexpr double       ApexY = -18.0;          // anterior midline, centre of the plate thickness
constexpr double       HalfAngle = Pi / 4.0;   // each plate leaves the midline at 45 degrees (90 between them)
constexpr double       PlateWidth = 27.0;      // along the plate
constexpr double       PlateThickness = 2.5;   //
constexpr double       PlateBottom = -11.0;    // plates span z in [-11, 11]
constexpr double       PlateTop = 11.0;        //
constexpr double       NotchDepth = 4.0;       // V-shaped notch at the top midline
constexpr double       NotchHalfWidth = 7.0;   // in x
constexpr double       UpperHornRadius = 1.75; // 3.5 mm thick
constexpr double       UpperHornTip = 26.0;    // 15 mm above the plate top
constexpr double       LowerHornRadius = 1.5;  // 3 mm thick
constexpr double       LowerHornTip = -19.0;   // 8 mm below the plate bottom
constexpr double       HornRoot = 9.0;         // horns start 2 mm inside the plate (|z| = 9)
constexpr double       CartilageIntensity = 300.0;
constexpr double       TissueIntensity = 40.0;
constexpr double       DefaultBlurFWHM = 1.0;
constexpr double       DefaultNoise = 0.2;
constexpr unsigned int MaximumGaps = 32;
constexpr double       BoundingRadius = 34.0; // the horn tips are 33.4 mm from the origin, the rest nearer

/** Unit vector along plate `side` (-1 left, +1 right) in the xy plane. */
inline void
PlateDirection(int side, double & ux, double & uy)
{
  ux = side * std::sin(HalfAngle);
  uy = std::cos(HalfAngle);
}

/** Posterior end of the centre line of plate `side`, in the xy plane. */
inline void
PosteriorEnd(int side, double & ex, double & ey)
{
  double ux, uy;
  PlateDirection(side, ux, uy);
  ex = PlateWidth * ux;
  ey = ApexY + PlateWidth * uy;
}

/** Coordinates of (x, y) in the frame of plate `side`: s along the plate from the apex, t across it. */
inline void
PlateCoordinates(int side, double x, double y, double & s, double & t)
{
  double ux, uy;
  PlateDirection(side, ux, uy);
  const double dx = x;
  const double dy = y - ApexY;
  s = dx * ux + dy * uy;
  t = dx * uy - dy * ux;
}

inline bool
InsidePlate(int side, double x, double y, double z)
{
  const double top = PlateTop - NotchDepth * std::max(0.0, 1.0 - std::abs(x) / NotchHalfWidth);
  if (z < PlateBottom || z > top)
  {
    return false;
  }
  double s, t;
  PlateCoordinates(side, x, y, s, t);
  const double sc = std::min(std::max(s, 0.0), PlateWidth); // closest point of the centre segment
  const double half = 0.5 * PlateThickness;
  return (s - sc) * (s - sc) + t * t <= half * half;
}

/** Vertical capsule (a rod with rounded ends) around the segment from z0 to z1 at (cx, cy). */
inline bool
InsideRod(double x, double y, double z, double cx, double cy, double z0, double z1, double radius)
{
  const double zc = std::min(std::max(z, std::min(z0, z1)), std::max(z0, z1));
  const double dx = x - cx;
  const double dy = y - cy;
  const double dz = z - zc;
  return dx * dx + dy * dy + dz * dz <= radius * radius;
}

inline bool
Inside(double x, double y, double z)
{
  for (int side = -1; side <= 1; side += 2)
  {
    if (InsidePlate(side, x, y, z))
    {
      return true;
    }
    double ex, ey;
    PosteriorEnd(side, ex, ey);
    if (InsideRod(x, y, z, ex, ey, HornRoot, UpperHornTip - UpperHornRadius, UpperHornRadius) ||
        InsideRod(x, y, z, ex, ey, -HornRoot, LowerHornTip + LowerHornRadius, LowerHornRadius))
    {
      return true;
    }
  }
  return false;
}

struct Gap
{
  int    side{ 1 };
  double s{ 0.0 };
  double z{ 0.0 };
  double radius{ 3.5 };
};

std::vector<Gap>
DrawGaps(std::uint32_t seed, unsigned int count)
{
  std::vector<Gap> gaps;
  if (count == 0)
  {
    return gaps;
  }
  std::mt19937 engine = MakeEngine(seed, Stream::Gaps);
  for (unsigned int g = 0; g < count; ++g)
  {
    Gap gap;
    for (unsigned int attempt = 0; attempt < 100; ++attempt)
    {
      gap.side = (engine() & 1U) ? 1 : -1;
      gap.radius = Uniform(engine, 3.0, 4.0);
      // Away from the edges: 3 mm from the midline and the posterior border, 2 mm from top and bottom
      // (the notch reaches down to z = 9.8 at s = 7).
      gap.s = Uniform(engine, 3.0 + gap.radius, PlateWidth - 3.0 - gap.radius);
      gap.z = Uniform(engine, PlateBottom + 2.0 + gap.radius, PlateTop - 2.0 - gap.radius);
      bool overlaps = false;
      for (const Gap & other : gaps)
      {
        const double ds = gap.s - other.s;
        const double dz = gap.z - other.z;
        if (other.side == gap.side && std::sqrt(ds * ds + dz * dz) < gap.radius + other.radius + 1.0)
        {
          overlaps = true;
        }
      }
      if (!overlaps)
      {
        break;
      }
    }
    gaps.push_back(gap);
  }
  return gaps;
}

inline bool
InsideGap(const std::vector<Gap> & gaps, double x, double y, double z)
{
  for (const Gap & gap : gaps)
  {
    double s, t;
    PlateCoordinates(gap.side, x, y, s, t);
    const double ds = s - gap.s;
    const double dz = z - gap.z;
    if (ds * ds + dz * dz <= gap.radius * gap.radius && std::abs(t) <= PlateThickness)
    {
      return true;
    }
  }
  return false;
}

Point<double, 3>
GapCentre(const Gap & gap)
{
  double ux, uy;
  PlateDirection(gap.side, ux, uy);
  Point<double, 3> c;
  c[0] = gap.s * ux;
  c[1] = ApexY + gap.s * uy;
  c[2] = gap.z;
  return c;
}
} // namespace cartilage

inline unsigned char
VentricleLabel(double x, double y, double z)
{
  using namespace ventricle;
  if (z > BaseZ)
  {
    return 0;
  }
  const double r2 = x * x + y * y;
  const double inner = r2 / (InnerRadius * InnerRadius) + z * z / (InnerHalfLength * InnerHalfLength);
  if (inner < 1.0)
  {
    return 2;
  }
  const double outer = r2 / (OuterRadius * OuterRadius) + z * z / (OuterHalfLength * OuterHalfLength);
  return outer <= 1.0 ? 1 : 0;
}

// ---------------------------------------------------------------------------------------------------------
std::string
Text(double value)
{
  std::ostringstream out;
  out << std::setprecision(12) << value;
  return out.str();
}

template <typename TArray>
std::string
TextList(const TArray & values, unsigned int n)
{
  std::ostringstream out;
  out << std::setprecision(12);
  for (unsigned int i = 0; i < n; ++i)
  {
    out << (i ? "," : "") << values[i];
  }
  return out.str();
}

std::string
Json(const std::string & s)
{
  std::ostringstream out;
  out << '"';
  for (const char c : s)
  {
    if (c == '"' || c == '\\')
    {
      out << '\\' << c;
    }
    else if (static_cast<unsigned char>(c) < 0x20)
    {
      out << "\\u" << std::hex << std::setw(4) << std::setfill('0') << static_cast<int>(c) << std::dec
          << std::setfill(' ');
    }
    else
    {
      out << c;
    }
  }
  out << '"';
  return out.str();
}

bool
Finite(double v)
{
  return std::isfinite(v);
}

void
Validate(const SMSMPhantomParameters & p)
{
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (p.size[d] == 0 || p.size[d] > 1024)
    {
      itkGenericExceptionMacro("Phantom size " << p.size[d] << " along axis " << d
                                               << " is out of range: give 1 to 1024 voxels per axis.");
    }
    if (!Finite(p.spacing[d]) || p.spacing[d] <= 0.0)
    {
      itkGenericExceptionMacro("Phantom spacing " << p.spacing[d] << " along axis " << d
                                                  << " is invalid: give a positive, finite spacing in mm.");
    }
  }
  const auto & m = p.gridDirection;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      if (!Finite(m[r][c]))
      {
        itkGenericExceptionMacro("Phantom grid direction has a non-finite entry: give an orthonormal matrix.");
      }
      double dot = 0.0;
      for (unsigned int k = 0; k < 3; ++k)
      {
        dot += m[k][r] * m[k][c];
      }
      if (std::abs(dot - (r == c ? 1.0 : 0.0)) > 1e-4)
      {
        itkGenericExceptionMacro("Phantom grid direction is not orthonormal (column "
                                 << r << " . column " << c << " = " << dot
                                 << "): give direction cosines with unit, orthogonal columns.");
      }
    }
  }
  if (!Finite(p.scale) || p.scale <= 0.0)
  {
    itkGenericExceptionMacro("Phantom scale " << p.scale << " is invalid: give a positive, finite scale.");
  }
  if (!Finite(p.rotationDegrees))
  {
    itkGenericExceptionMacro("Phantom rotation angle is not finite: give an angle in degrees.");
  }
  const double axisNorm = p.rotationAxis.GetNorm();
  if (!Finite(axisNorm) || !(axisNorm > 1e-12))
  {
    itkGenericExceptionMacro("Phantom rotation axis " << p.rotationAxis
                                                      << " is zero or not finite: give a non-zero direction.");
  }
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (!Finite(p.translation[d]))
    {
      itkGenericExceptionMacro("Phantom translation " << p.translation << " is not finite.");
    }
  }
  if (!Finite(p.deformation) || p.deformation < 0.0)
  {
    itkGenericExceptionMacro("Phantom deformation " << p.deformation
                                                    << " is invalid: give an amplitude >= 0 mm (0: none).");
  }
  if (!Finite(p.defectFraction) || p.defectFraction < 0.0 || p.defectFraction >= 1.0)
  {
    itkGenericExceptionMacro("Phantom defect fraction " << p.defectFraction
                                                        << " is out of range: give a fraction in [0, 1).");
  }
  if (std::isnan(p.noise) || std::isinf(p.noise))
  {
    itkGenericExceptionMacro("Phantom noise level is not finite: give a level >= 0 (negative: the default).");
  }
  if (std::isnan(p.blurFWHM) || std::isinf(p.blurFWHM))
  {
    itkGenericExceptionMacro("Phantom blur FWHM is not finite: give a FWHM in mm >= 0 (negative: the default).");
  }
  if (p.gaps > cartilage::MaximumGaps)
  {
    itkGenericExceptionMacro("Phantom gap count " << p.gaps << " is too large: give at most " << cartilage::MaximumGaps
                                                  << " gaps.");
  }
}

double
ResolvedNoise(const SMSMPhantomParameters & p)
{
  if (p.noise >= 0.0)
  {
    return p.noise;
  }
  return p.kind == SMSMPhantomKind::Ventricle ? ventricle::DefaultNoise : cartilage::DefaultNoise;
}

double
ResolvedBlur(const SMSMPhantomParameters & p)
{
  if (p.blurFWHM >= 0.0)
  {
    return p.blurFWHM;
  }
  return p.kind == SMSMPhantomKind::Ventricle ? ventricle::DefaultBlurFWHM : cartilage::DefaultBlurFWHM;
}

template <typename TImage>
typename TImage::Pointer
AllocateOnGrid(const SMSMPhantomParameters & p)
{
  auto                           image = TImage::New();
  typename TImage::SizeType      size;
  typename TImage::SpacingType   spacing;
  typename TImage::DirectionType direction;
  Vector<double, 3>              halfExtent;
  for (unsigned int d = 0; d < 3; ++d)
  {
    size[d] = p.size[d];
    spacing[d] = p.spacing[d];
    halfExtent[d] = 0.5 * (p.size[d] - 1.0) * p.spacing[d];
    for (unsigned int c = 0; c < 3; ++c)
    {
      direction[d][c] = p.gridDirection[d][c];
    }
  }
  const Vector<double, 3>    centreOffset = p.gridDirection * halfExtent;
  typename TImage::PointType origin;
  for (unsigned int d = 0; d < 3; ++d)
  {
    origin[d] = -centreOffset[d];
  }
  typename TImage::RegionType region;
  region.SetSize(size);
  image->SetRegions(region);
  image->SetSpacing(spacing);
  image->SetDirection(direction);
  image->SetOrigin(origin);
  image->Allocate();
  return image;
}

/** Gaussian blur with a physical-space FWHM. The recursive (Deriche) filter is linear in the voxels but
 * needs sigma of about a voxel or more and 4 voxels per line; finer blurs use the sampled kernel. */
SMSMPhantomImageType::Pointer
Blur(SMSMPhantomImageType * input, double fwhm)
{
  const double sigma = fwhm / (2.0 * std::sqrt(2.0 * std::log(2.0)));
  const auto & spacing = input->GetSpacing();
  const auto & size = input->GetLargestPossibleRegion().GetSize();
  bool         recursive = true;
  double       widest = 0.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    recursive = recursive && sigma >= spacing[d] && size[d] >= 4;
    widest = std::max(widest, sigma / spacing[d]);
  }
  if (recursive)
  {
    auto filter = SmoothingRecursiveGaussianImageFilter<SMSMPhantomImageType, SMSMPhantomImageType>::New();
    filter->SetInput(input);
    filter->SetSigma(sigma);
    filter->SetNormalizeAcrossScale(false);
    filter->Update();
    return filter->GetOutput();
  }
  auto filter = DiscreteGaussianImageFilter<SMSMPhantomImageType, SMSMPhantomImageType>::New();
  filter->SetInput(input);
  filter->SetVariance(sigma * sigma);
  filter->SetUseImageSpacing(true);
  filter->SetMaximumError(0.001);
  filter->SetMaximumKernelWidth(static_cast<int>(2.0 * std::ceil(4.0 * widest) + 3.0));
  filter->Update();
  return filter->GetOutput();
}

std::vector<Point<double, 3>>
ToWorld(const SMSMPhantom & phantom, const std::vector<Point<double, 3>> & canonical)
{
  std::vector<Point<double, 3>> world;
  world.reserve(canonical.size());
  for (const auto & c : canonical)
  {
    world.push_back(phantom.CanonicalToWorld(c));
  }
  return world;
}

Point<double, 3>
MakePoint(double x, double y, double z)
{
  Point<double, 3> p;
  p[0] = x;
  p[1] = y;
  p[2] = z;
  return p;
}
} // namespace

// ---------------------------------------------------------------------------------------------------------
std::string
SMSMPhantomKindName(SMSMPhantomKind kind)
{
  return kind == SMSMPhantomKind::Ventricle ? "ventricle" : "cartilage";
}

Matrix<double, 3, 3>
SMSMPhantomIdentityDirection()
{
  Matrix<double, 3, 3> m;
  m.SetIdentity();
  return m;
}

Vector<double, 3>
SMSMPhantomVector(double x, double y, double z)
{
  Vector<double, 3> v;
  v[0] = x;
  v[1] = y;
  v[2] = z;
  return v;
}

// ---------------------------------------------------------------------------------------------------------
SMSMPhantomTransform::SMSMPhantomTransform(const SMSMPhantomParameters & p)
{
  if (!Finite(p.scale) || p.scale <= 0.0)
  {
    itkGenericExceptionMacro("Phantom scale " << p.scale << " is invalid: give a positive, finite scale.");
  }
  const double axisNorm = p.rotationAxis.GetNorm();
  if (!Finite(axisNorm) || !(axisNorm > 1e-12) || !Finite(p.rotationDegrees))
  {
    itkGenericExceptionMacro("Phantom rotation (axis " << p.rotationAxis << ", angle " << p.rotationDegrees
                                                       << ") is invalid: give a non-zero axis and a finite angle.");
  }
  if (!Finite(p.deformation) || p.deformation < 0.0)
  {
    itkGenericExceptionMacro("Phantom deformation " << p.deformation
                                                    << " is invalid: give an amplitude >= 0 mm (0: none).");
  }
  for (unsigned int d = 0; d < 3; ++d)
  {
    if (!Finite(p.translation[d]))
    {
      itkGenericExceptionMacro("Phantom translation " << p.translation << " is not finite.");
    }
  }
  m_Scale = p.scale;
  m_Translation = p.translation;
  // Rodrigues' formula: R = cos a I + sin a [k]x + (1 - cos a) k k^T.
  const Vector<double, 3> k = p.rotationAxis / axisNorm;
  const double            angle = p.rotationDegrees * Pi / 180.0;
  const double            ca = std::cos(angle);
  const double            sa = std::sin(angle);
  const double            cross[3][3] = { { 0.0, -k[2], k[1] }, { k[2], 0.0, -k[0] }, { -k[1], k[0], 0.0 } };
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      m_Rotation[r][c] = (r == c ? ca : 0.0) + sa * cross[r][c] + (1.0 - ca) * k[r] * k[c];
    }
  }

  if (p.deformation > 0.0)
  {
    std::mt19937 engine = MakeEngine(p.seed, Stream::Deformation);
    m_Modes.resize(3 * ModesPerAxis);
    double amplitudeSum[3] = { 0.0, 0.0, 0.0 };
    double gradientSum[3] = { 0.0, 0.0, 0.0 };
    for (unsigned int axis = 0; axis < 3; ++axis)
    {
      for (unsigned int m = 0; m < ModesPerAxis; ++m)
      {
        Mode & mode = m_Modes[axis * ModesPerAxis + m];
        // Uniform direction on the sphere.
        const double cz = Uniform(engine, -1.0, 1.0);
        const double azimuth = Uniform(engine, 0.0, 2.0 * Pi);
        const double sz = std::sqrt(std::max(0.0, 1.0 - cz * cz));
        const double wavelength = Uniform(engine, 60.0, 80.0);
        const double wavenumber = 2.0 * Pi / wavelength;
        mode.wavenumber[0] = wavenumber * sz * std::cos(azimuth);
        mode.wavenumber[1] = wavenumber * sz * std::sin(azimuth);
        mode.wavenumber[2] = wavenumber * cz;
        mode.phase = Uniform(engine, 0.0, 2.0 * Pi);
        mode.amplitude = Uniform(engine, 0.5, 1.0);
        amplitudeSum[axis] += mode.amplitude;
        gradientSum[axis] += mode.amplitude * wavenumber;
      }
    }
    // |D| <= sqrt(sum_axis (sum_modes a)^2): scale the amplitudes so that this bound is the deformation.
    const double rawBound = std::sqrt(amplitudeSum[0] * amplitudeSum[0] + amplitudeSum[1] * amplitudeSum[1] +
                                      amplitudeSum[2] * amplitudeSum[2]);
    const double amplitudeScale = p.deformation / rawBound;
    // The Frobenius norm of grad D is at most sqrt(sum_axis (sum_modes a |k|)^2); keep it below 0.45 by
    // stretching the wavelengths when the amplitude is large.
    const double rawGradient =
      amplitudeScale *
      std::sqrt(gradientSum[0] * gradientSum[0] + gradientSum[1] * gradientSum[1] + gradientSum[2] * gradientSum[2]);
    const double stretch = std::max(1.0, rawGradient / 0.45);
    for (Mode & mode : m_Modes)
    {
      mode.amplitude *= amplitudeScale;
      for (double & w : mode.wavenumber)
      {
        w /= stretch;
      }
    }
    m_DisplacementBound = p.deformation;
    m_GradientBound = rawGradient / stretch;
  }
  m_Initialized = true;
}

SMSMPhantomTransform::VectorType
SMSMPhantomTransform::Displacement(const PointType & world) const
{
  VectorType d;
  d.Fill(0.0);
  for (unsigned int axis = 0; axis < 3 && !m_Modes.empty(); ++axis)
  {
    double sum = 0.0;
    for (unsigned int m = 0; m < ModesPerAxis; ++m)
    {
      const Mode & mode = m_Modes[axis * ModesPerAxis + m];
      sum += mode.amplitude * std::sin(mode.wavenumber[0] * world[0] + mode.wavenumber[1] * world[1] +
                                       mode.wavenumber[2] * world[2] + mode.phase);
    }
    d[axis] = sum;
  }
  return d;
}

SMSMPhantomTransform::PointType
SMSMPhantomTransform::WorldToCanonical(const PointType & world) const
{
  return SimilarityToCanonical(world - Displacement(world));
}

SMSMPhantomTransform::PointType
SMSMPhantomTransform::SimilarityToCanonical(const PointType & world) const
{
  const PointType shifted = world - m_Translation;
  PointType       canonical;
  for (unsigned int r = 0; r < 3; ++r)
  {
    double sum = 0.0;
    for (unsigned int c = 0; c < 3; ++c)
    {
      sum += m_Rotation[c][r] * shifted[c]; // R^T
    }
    canonical[r] = sum / m_Scale;
  }
  return canonical;
}

SMSMPhantomTransform::PointType
SMSMPhantomTransform::CanonicalToWorld(const PointType & canonical) const
{
  PointType similar;
  for (unsigned int r = 0; r < 3; ++r)
  {
    double sum = 0.0;
    for (unsigned int c = 0; c < 3; ++c)
    {
      sum += m_Rotation[r][c] * canonical[c];
    }
    similar[r] = m_Scale * sum + m_Translation[r];
  }
  if (m_Modes.empty())
  {
    return similar;
  }
  // p = S(c) + D(p): a contraction with factor |grad D| < 0.5, so the error halves (at least) each step.
  PointType world = similar;
  for (unsigned int iteration = 0; iteration < 200; ++iteration)
  {
    const PointType next = similar + Displacement(world);
    const double    change = next.EuclideanDistanceTo(world);
    world = next;
    if (change < 1e-13 * (1.0 + m_DisplacementBound))
    {
      break;
    }
  }
  return world;
}

// ---------------------------------------------------------------------------------------------------------
Point<double, 3>
SMSMPhantom::CanonicalToWorld(const Point<double, 3> & canonical) const
{
  if (transform.IsInitialized())
  {
    return transform.CanonicalToWorld(canonical);
  }
  return SMSMPhantomTransform(configuration).CanonicalToWorld(canonical);
}

Point<double, 3>
SMSMPhantom::WorldToCanonical(const Point<double, 3> & world) const
{
  if (transform.IsInitialized())
  {
    return transform.WorldToCanonical(world);
  }
  return SMSMPhantomTransform(configuration).WorldToCanonical(world);
}

unsigned char
SMSMPhantomCanonicalLabel(SMSMPhantomKind kind, const Point<double, 3> & c)
{
  if (kind == SMSMPhantomKind::Ventricle)
  {
    return VentricleLabel(c[0], c[1], c[2]);
  }
  return cartilage::Inside(c[0], c[1], c[2]) ? 1 : 0;
}

namespace
{
SMSMPhantom
MakePhantom(const SMSMPhantomParameters & parameters)
{
  SMSMPhantom phantom;
  phantom.configuration = parameters;
  phantom.transform = SMSMPhantomTransform(parameters);
  const SMSMPhantomTransform &      transform = phantom.transform;
  const bool                        isVentricle = parameters.kind == SMSMPhantomKind::Ventricle;
  const double                      noise = ResolvedNoise(parameters);
  const double                      blur = ResolvedBlur(parameters);
  const std::vector<cartilage::Gap> gaps =
    isVentricle ? std::vector<cartilage::Gap>() : cartilage::DrawGaps(parameters.seed, parameters.gaps);
  const double defectAngle = 2.0 * Pi * parameters.defectFraction;

  auto raw = AllocateOnGrid<SMSMPhantomImageType>(parameters);
  phantom.regions = AllocateOnGrid<SMSMPhantomLabelImageType>(parameters);
  phantom.segmentation = AllocateOnGrid<SMSMPhantomLabelImageType>(parameters);

  // Ground truth and noise-free intensities, voxel by voxel (each voxel on its own: thread-count free).
  const SizeValueType               nx = parameters.size[0];
  const SizeValueType               ny = parameters.size[1];
  const SizeValueType               nz = parameters.size[2];
  float *                           rawBuffer = raw->GetBufferPointer();
  unsigned char *                   regionBuffer = phantom.regions->GetBufferPointer();
  unsigned char *                   segmentationBuffer = phantom.segmentation->GetBufferPointer();
  const SMSMPhantomLabelImageType * grid = phantom.regions.GetPointer();
  const double                      farAway = (isVentricle ? ventricle::BoundingRadius : cartilage::BoundingRadius) +
                         transform.GetMaximumDisplacementBound() / transform.GetScale() + 1.0;
  const double farAway2 = farAway * farAway;
  const double background = isVentricle ? ventricle::OutsideIntensity : cartilage::TissueIntensity;
  MultiThreaderBase::New()->ParallelizeArray(
    0,
    nz,
    [&](SizeValueType k) {
      SMSMPhantomLabelImageType::IndexType index;
      index[2] = static_cast<IndexValueType>(k);
      Point<double, 3> world;
      for (SizeValueType j = 0; j < ny; ++j)
      {
        index[1] = static_cast<IndexValueType>(j);
        for (SizeValueType i = 0; i < nx; ++i)
        {
          index[0] = static_cast<IndexValueType>(i);
          grid->TransformIndexToPhysicalPoint(index, world);
          const SizeValueType offset = (k * ny + j) * nx + i;
          // Far from the shape even with the largest displacement: background, without evaluating D.
          if (transform.SimilarityToCanonical(world).GetVectorFromOrigin().GetSquaredNorm() > farAway2)
          {
            regionBuffer[offset] = 0;
            segmentationBuffer[offset] = 0;
            rawBuffer[offset] = static_cast<float>(background);
            continue;
          }
          const Point<double, 3> c = transform.WorldToCanonical(world);
          unsigned char          label;
          double                 value;
          if (isVentricle)
          {
            label = VentricleLabel(c[0], c[1], c[2]);
            value = label == 2 ? ventricle::PoolIntensity : ventricle::OutsideIntensity;
            if (label == 1)
            {
              double azimuth = std::atan2(c[1], c[0]);
              if (azimuth < 0.0)
              {
                azimuth += 2.0 * Pi;
              }
              value = azimuth < defectAngle ? ventricle::OutsideIntensity : ventricle::WallIntensity;
            }
          }
          else
          {
            label = cartilage::Inside(c[0], c[1], c[2]) ? 1 : 0;
            value = (label == 1 && !cartilage::InsideGap(gaps, c[0], c[1], c[2])) ? cartilage::CartilageIntensity
                                                                                  : cartilage::TissueIntensity;
          }
          regionBuffer[offset] = label;
          segmentationBuffer[offset] = label == 1 ? 1 : 0;
          rawBuffer[offset] = static_cast<float>(value);
        }
      }
    },
    nullptr);

  SMSMPhantomImageType::Pointer image = raw;
  if (blur > 0.0)
  {
    image = Blur(raw, blur);
    image->DisconnectPipeline();
  }

  // Noise in one fixed order over the buffer, from the seed only.
  if (noise > 0.0)
  {
    std::mt19937        engine = MakeEngine(parameters.seed, Stream::Noise);
    float *             buffer = image->GetBufferPointer();
    const SizeValueType count = nx * ny * nz;
    double              normal[2] = { 0.0, 0.0 };
    for (SizeValueType n = 0; n < count; ++n)
    {
      if ((n & 1) == 0)
      {
        NormalPair(engine, normal[0], normal[1]);
      }
      const double value = buffer[n];
      const double z = normal[n & 1];
      if (isVentricle)
      {
        const double noisy = value + noise * std::sqrt(100.0 * std::max(0.0, value)) * z;
        buffer[n] = static_cast<float>(std::max(0.0, noisy));
      }
      else
      {
        buffer[n] = static_cast<float>(value + noise * 100.0 * z);
      }
    }
  }
  phantom.image = image;

  // Every parameter used, defaults resolved.
  auto & text = phantom.parameters;
  text["generator"] = "itk::MakeSMSMPhantom";
  text["kind"] = SMSMPhantomKindName(parameters.kind);
  text["seed"] = std::to_string(parameters.seed);
  text["size"] = TextList(parameters.size, 3);
  text["spacing_mm"] = TextList(parameters.spacing, 3);
  text["origin_mm"] = TextList(phantom.image->GetOrigin(), 3);
  {
    std::ostringstream direction;
    direction << std::setprecision(12);
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        direction << (r + c ? "," : "") << parameters.gridDirection[r][c];
      }
    }
    text["grid_direction_row_major"] = direction.str();
  }
  text["scale"] = Text(parameters.scale);
  text["rotation_degrees"] = Text(parameters.rotationDegrees);
  text["rotation_axis"] = TextList(parameters.rotationAxis / parameters.rotationAxis.GetNorm(), 3);
  text["translation_mm"] = TextList(parameters.translation, 3);
  text["deformation_mm"] = Text(parameters.deformation);
  text["deformation_gradient_bound"] = Text(transform.GetMaximumGradientBound());
  text["noise"] = Text(noise);
  text["blur_fwhm_mm"] = Text(blur);
  if (isVentricle)
  {
    text["defect_fraction"] = Text(parameters.defectFraction);
    text["noise_model"] = "gaussian, std = noise * sqrt(100 * value), clamped at 0";
    text["intensity_wall"] = Text(ventricle::WallIntensity);
    text["intensity_blood_pool"] = Text(ventricle::PoolIntensity);
    text["intensity_outside"] = Text(ventricle::OutsideIntensity);
    text["intensity_defect"] = Text(ventricle::OutsideIntensity);
  }
  else
  {
    text["gaps"] = std::to_string(parameters.gaps);
    text["noise_model"] = "additive gaussian, std = noise * 100";
    text["intensity_cartilage"] = Text(cartilage::CartilageIntensity);
    text["intensity_soft_tissue"] = Text(cartilage::TissueIntensity);
  }
  text["labels"] = isVentricle ? "regions: 0 background, 1 wall, 2 blood pool; segmentation: 1 wall"
                               : "regions: 0 background, 1 cartilage; segmentation: 1 cartilage";
  return phantom;
}
[[noreturn]] void
ReportOutOfMemory(const SMSMPhantomParameters & parameters)
{
  const double voxels = static_cast<double>(parameters.size[0]) * parameters.size[1] * parameters.size[2];
  itkGenericExceptionMacro("Not enough memory for a phantom of "
                           << parameters.size[0] << "x" << parameters.size[1] << "x" << parameters.size[2]
                           << " voxels (it needs about " << voxels * 14.0 / 1e9 << " GB): give a smaller size.");
}
} // namespace

SMSMPhantom
MakeSMSMPhantom(const SMSMPhantomParameters & parameters)
{
  Validate(parameters);
  try
  {
    return MakePhantom(parameters);
  }
  catch (const std::bad_alloc &)
  {
    ReportOutOfMemory(parameters);
  }
  catch (const MemoryAllocationError &)
  {
    ReportOutOfMemory(parameters);
  }
  return {};
}

std::vector<std::string>
SMSMPhantomLandmarkNames(SMSMPhantomKind kind)
{
  if (kind == SMSMPhantomKind::Ventricle)
  {
    return { "apex", "base_centre", "base_rim_0deg", "base_rim_90deg", "base_rim_180deg", "base_rim_270deg" };
  }
  return { "anterior_notch",      "left_upper_horn_tip",  "right_upper_horn_tip",
           "left_lower_horn_tip", "right_lower_horn_tip", "anterior_bottom_midline" };
}

std::vector<Point<double, 3>>
SMSMPhantomLandmarks(const SMSMPhantom & phantom)
{
  std::vector<Point<double, 3>> canonical;
  if (phantom.configuration.kind == SMSMPhantomKind::Ventricle)
  {
    using namespace ventricle;
    const double rim = OuterRadius * std::sqrt(1.0 - (BaseZ * BaseZ) / (OuterHalfLength * OuterHalfLength));
    canonical = { MakePoint(0.0, 0.0, -OuterHalfLength),
                  MakePoint(0.0, 0.0, BaseZ),
                  MakePoint(rim, 0.0, BaseZ),
                  MakePoint(0.0, rim, BaseZ),
                  MakePoint(-rim, 0.0, BaseZ),
                  MakePoint(0.0, -rim, BaseZ) };
  }
  else
  {
    using namespace cartilage;
    double lx, ly, rx, ry;
    PosteriorEnd(-1, lx, ly);
    PosteriorEnd(1, rx, ry);
    canonical = { MakePoint(0.0, ApexY, PlateTop - NotchDepth),
                  MakePoint(lx, ly, UpperHornTip),
                  MakePoint(rx, ry, UpperHornTip),
                  MakePoint(lx, ly, LowerHornTip),
                  MakePoint(rx, ry, LowerHornTip),
                  MakePoint(0.0, ApexY, PlateBottom) };
  }
  return ToWorld(phantom, canonical);
}

std::vector<Point<double, 3>>
SMSMPhantomGapCentres(const SMSMPhantom & phantom)
{
  std::vector<Point<double, 3>> canonical;
  if (phantom.configuration.kind == SMSMPhantomKind::Cartilage)
  {
    for (const auto & gap : cartilage::DrawGaps(phantom.configuration.seed, phantom.configuration.gaps))
    {
      canonical.push_back(cartilage::GapCentre(gap));
    }
  }
  return ToWorld(phantom, canonical);
}

void
WriteSMSMPhantom(const SMSMPhantom & phantom, const std::string & directory)
{
  if (phantom.image.IsNull() || phantom.segmentation.IsNull() || phantom.regions.IsNull())
  {
    itkGenericExceptionMacro("Cannot write the phantom: it has no images (make it with MakeSMSMPhantom).");
  }
  if (directory.empty())
  {
    itkGenericExceptionMacro("Cannot write the phantom: no output folder given.");
  }
  if (!itksys::SystemTools::FileIsDirectory(directory) && !itksys::SystemTools::MakeDirectory(directory))
  {
    itkGenericExceptionMacro("Cannot create the phantom output folder '" << directory << "'.");
  }
  SMSMWriteImage(phantom.image.GetPointer(), directory + "/image.nii.gz");
  SMSMWriteImage(phantom.segmentation.GetPointer(), directory + "/segmentation.nii.gz");
  SMSMWriteImage(phantom.regions.GetPointer(), directory + "/regions.nii.gz");

  const std::string  jsonName = directory + "/parameters.json";
  std::ostringstream json;
  json << std::setprecision(12);
  json << "{\n  \"parameters\": {";
  bool first = true;
  for (const auto & entry : phantom.parameters)
  {
    json << (first ? "\n    " : ",\n    ") << Json(entry.first) << ": " << Json(entry.second);
    first = false;
  }
  json << "\n  },\n  \"landmarks_mm\": {";
  const auto names = SMSMPhantomLandmarkNames(phantom.configuration.kind);
  const auto landmarks = SMSMPhantomLandmarks(phantom);
  for (std::size_t i = 0; i < landmarks.size(); ++i)
  {
    json << (i ? ",\n    " : "\n    ") << Json(names[i]) << ": [" << landmarks[i][0] << ", " << landmarks[i][1] << ", "
         << landmarks[i][2] << "]";
  }
  json << "\n  },\n  \"gap_centres_mm\": [";
  const auto gaps = SMSMPhantomGapCentres(phantom);
  for (std::size_t i = 0; i < gaps.size(); ++i)
  {
    json << (i ? ", " : "") << "[" << gaps[i][0] << ", " << gaps[i][1] << ", " << gaps[i][2] << "]";
  }
  json << "]\n}\n";
  SMSMWriteFileContents(jsonName, json.str(), "the phantom's parameters");
}

SMSMPhantomParameters
SMSMAnotherPatient(const SMSMPhantomParameters & sample)
{
  SMSMPhantomParameters patient = sample;
  patient.seed = sample.seed + 6;
  if (sample.kind == SMSMPhantomKind::Cartilage)
  {
    patient.scale = 1.05;
    patient.rotationDegrees = 6.0;
    patient.rotationAxis = SMSMPhantomVector(0.0, 0.0, 1.0);
    patient.translation = sample.translation + SMSMPhantomVector(1.5, -1.0, 1.0);
    patient.deformation = 1.0;
    patient.gaps = 4;
  }
  else
  {
    patient.scale = 1.1;
    patient.rotationDegrees = 10.0;
    patient.rotationAxis = SMSMPhantomVector(1.0, 1.0, 0.0);
    patient.translation = sample.translation + SMSMPhantomVector(4.0, 0.0, 0.0);
    patient.deformation = 2.0;
    patient.defectFraction = 0.25;
  }
  return patient;
}

} // end namespace itk
