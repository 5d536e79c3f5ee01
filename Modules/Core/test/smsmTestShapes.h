/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef smsmTestShapes_h
#define smsmTestShapes_h

// Analytic test shapes for the tests and benchmarks: predicates in physical space (mm) and helpers that
// voxelise them on any grid (spacing, origin and direction cosines), so the same physical shape can be
// compared across grids. Header only, inline functions, no state.

#include "itkImage.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkMath.h"
#include "itkMatrix.h"
#include "itkPoint.h"
#include "itkVector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace smsmTest
{

using PointType = itk::Point<double, 3>;
using VectorType = itk::Vector<double, 3>;
using DirectionType = itk::Matrix<double, 3, 3>;
using LabelImageType = itk::Image<unsigned char, 3>;
using FloatImageType = itk::Image<float, 3>;
/** A shape: the label of a physical point (0 = background). */
using ShapeFunction = std::function<unsigned char(const PointType &)>;

inline PointType
MakePoint(double x, double y, double z)
{
  PointType p;
  p[0] = x;
  p[1] = y;
  p[2] = z;
  return p;
}

inline VectorType
MakeVector(double x, double y, double z)
{
  VectorType v;
  v[0] = x;
  v[1] = y;
  v[2] = z;
  return v;
}

/** Rotation matrix R = Rz(c) * Ry(b) * Rx(a), angles in degrees (orthonormal, determinant +1). */
inline DirectionType
RotationMatrix(double aDegrees, double bDegrees, double cDegrees)
{
  const double  a = aDegrees * itk::Math::pi / 180.0;
  const double  b = bDegrees * itk::Math::pi / 180.0;
  const double  c = cDegrees * itk::Math::pi / 180.0;
  DirectionType rx;
  DirectionType ry;
  DirectionType rz;
  rx.SetIdentity();
  ry.SetIdentity();
  rz.SetIdentity();
  rx(1, 1) = std::cos(a);
  rx(1, 2) = -std::sin(a);
  rx(2, 1) = std::sin(a);
  rx(2, 2) = std::cos(a);
  ry(0, 0) = std::cos(b);
  ry(0, 2) = std::sin(b);
  ry(2, 0) = -std::sin(b);
  ry(2, 2) = std::cos(b);
  rz(0, 0) = std::cos(c);
  rz(0, 1) = -std::sin(c);
  rz(1, 0) = std::sin(c);
  rz(1, 1) = std::cos(c);
  return rz * ry * rx;
}

/** An image of the given size, spacing, origin and direction, filled with zero. */
template <typename TImage = LabelImageType>
typename TImage::Pointer
MakeImage(const std::array<unsigned int, 3> & size,
          const std::array<double, 3> &       spacing,
          const PointType &                   origin,
          const DirectionType &               direction)
{
  auto                         image = TImage::New();
  typename TImage::RegionType  region;
  typename TImage::SpacingType sp;
  for (unsigned int d = 0; d < 3; ++d)
  {
    region.SetSize(d, size[d]);
    sp[d] = spacing[d];
  }
  image->SetRegions(region);
  image->SetSpacing(sp);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate(true);
  return image;
}

/** An image whose grid covers the physical axis-aligned box [centre - halfExtent, centre + halfExtent] in
 * any orientation: the grid axes are the columns of the direction matrix, the grid is centred on the box
 * centre and large enough to hold the box's rotated bounding box. */
template <typename TImage = LabelImageType>
typename TImage::Pointer
MakeImageAround(const PointType &             centre,
                const std::array<double, 3> & halfExtent,
                const std::array<double, 3> & spacing,
                const DirectionType &         direction = DirectionType::GetIdentity())
{
  std::array<unsigned int, 3> size{};
  for (unsigned int d = 0; d < 3; ++d)
  {
    // Half-extent of the box along grid axis d (the column d of the direction matrix).
    double h = 0.0;
    for (unsigned int k = 0; k < 3; ++k)
    {
      h += std::abs(direction(k, d)) * halfExtent[k];
    }
    size[d] = static_cast<unsigned int>(std::ceil(2.0 * h / spacing[d])) + 1;
  }
  // origin = centre - D * S * (size - 1) / 2, so the grid centre is the box centre.
  PointType origin = centre;
  for (unsigned int k = 0; k < 3; ++k)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      origin[k] -= direction(k, d) * spacing[d] * 0.5 * (size[d] - 1.0);
    }
  }
  return MakeImage<TImage>(size, spacing, origin, direction);
}

/** Sets every voxel to shape(physical centre of the voxel). Returns the number of non-zero voxels. */
inline std::size_t
Voxelise(LabelImageType * image, const ShapeFunction & shape)
{
  std::size_t                                       count = 0;
  itk::ImageRegionIteratorWithIndex<LabelImageType> it(image, image->GetBufferedRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const unsigned char v = shape(p);
    it.Set(v);
    count += (v != 0);
  }
  return count;
}

/** Label of the voxel nearest to p; 0 outside the image. */
inline unsigned char
LabelAt(const LabelImageType * image, const PointType & p)
{
  LabelImageType::IndexType index;
  if (!image->TransformPhysicalPointToIndex(p, index))
  {
    return 0;
  }
  return image->GetPixel(index);
}

/** \name Analytic shapes (membership of a physical point) */
///@{
/** Solid ellipsoid with axis-aligned semi-axes. */
inline bool
InEllipsoid(const PointType & p, const PointType & centre, const std::array<double, 3> & semiAxes)
{
  double s = 0.0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    const double t = (p[d] - centre[d]) / semiAxes[d];
    s += t * t;
  }
  return s <= 1.0;
}

/** Ellipsoid volume (mm^3). */
inline double
EllipsoidVolume(const std::array<double, 3> & semiAxes)
{
  return 4.0 / 3.0 * itk::Math::pi * semiAxes[0] * semiAxes[1] * semiAxes[2];
}

/** Ellipsoidal shell: inside the outer ellipsoid and outside the inner one (semi-axes minus thickness). */
inline bool
InEllipsoidShell(const PointType &             p,
                 const PointType &             centre,
                 const std::array<double, 3> & semiAxes,
                 double                        thickness)
{
  const std::array<double, 3> inner{ semiAxes[0] - thickness, semiAxes[1] - thickness, semiAxes[2] - thickness };
  return InEllipsoid(p, centre, semiAxes) && !InEllipsoid(p, centre, inner);
}

/** Box centred at centre with half-extents along the three axes of the rotation (columns of axes). */
inline bool
InBox(const PointType &             p,
      const PointType &             centre,
      const std::array<double, 3> & halfExtent,
      const DirectionType &         axes = DirectionType::GetIdentity())
{
  for (unsigned int d = 0; d < 3; ++d)
  {
    double t = 0.0;
    for (unsigned int k = 0; k < 3; ++k)
    {
      t += axes(k, d) * (p[k] - centre[k]);
    }
    if (std::abs(t) > halfExtent[d])
    {
      return false;
    }
  }
  return true;
}

/** Distance from p to the segment [a, b]. */
inline double
DistanceToSegment(const PointType & p, const PointType & a, const PointType & b)
{
  const VectorType ab = b - a;
  const double     l2 = ab.GetSquaredNorm();
  double           t = l2 > 0.0 ? ((p - a) * ab) / l2 : 0.0;
  t = std::min(1.0, std::max(0.0, t));
  return (p - (a + ab * t)).GetNorm();
}

/** Rod (capsule) of the given radius around the segment [a, b]. */
inline bool
InRod(const PointType & p, const PointType & a, const PointType & b, double radius)
{
  return DistanceToSegment(p, a, b) <= radius;
}

/** Horseshoe: a U-shaped tube of the given tube radius in the plane z = centre[2]. The bend is a half
 * circle of radius bendRadius around centre (in y >= centre[1]); two straight arms of armLength run from
 * its ends towards -y, at x = centre[0] -/+ bendRadius. The gap between the arms is 2 (bendRadius -
 * tubeRadius). */
inline bool
InHorseshoe(const PointType & p, const PointType & centre, double bendRadius, double tubeRadius, double armLength)
{
  const double x = p[0] - centre[0];
  const double y = p[1] - centre[1];
  const double z = p[2] - centre[2];
  double       distance = 0.0;
  if (y >= 0.0)
  {
    const double rho = std::sqrt(x * x + y * y);
    const double ring = rho - bendRadius;
    distance = std::sqrt(ring * ring + z * z);
  }
  else
  {
    const double yc = std::max(y, -armLength);
    const double dy = y - yc;
    const double dx = std::abs(x) - bendRadius;
    distance = std::sqrt(dx * dx + dy * dy + z * z);
  }
  return distance <= tubeRadius;
}

/** Union of spheres (blobs). */
inline bool
InBlobs(const PointType & p, const std::vector<PointType> & centres, const std::vector<double> & radii)
{
  for (std::size_t i = 0; i < centres.size(); ++i)
  {
    if (p.EuclideanDistanceTo(centres[i]) <= radii[i])
    {
      return true;
    }
  }
  return false;
}
///@}

/** \name Point-set measures */
///@{
/** Distance of every point to its nearest other point in the same set (brute force; for small tests). */
inline std::vector<double>
NearestNeighbourDistances(const std::vector<PointType> & points)
{
  std::vector<double> result(points.size(), 0.0);
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < points.size(); ++j)
    {
      if (j != i)
      {
        best = std::min(best, points[i].EuclideanDistanceTo(points[j]));
      }
    }
    result[i] = best;
  }
  return result;
}

/** Mean over the points of a of the distance to the nearest point of b (brute force). */
inline double
MeanDistanceToSet(const std::vector<PointType> & a, const std::vector<PointType> & b)
{
  if (a.empty() || b.empty())
  {
    return std::numeric_limits<double>::infinity();
  }
  double sum = 0.0;
  for (const auto & p : a)
  {
    double best = std::numeric_limits<double>::infinity();
    for (const auto & q : b)
    {
      best = std::min(best, p.EuclideanDistanceTo(q));
    }
    sum += best;
  }
  return sum / static_cast<double>(a.size());
}

/** The q-quantile (0..1) of the values (nearest rank on a sorted copy). */
inline double
Quantile(std::vector<double> values, double q)
{
  if (values.empty())
  {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  return values[static_cast<std::size_t>(std::lround(position))];
}
///@}

} // namespace smsmTest

#endif
