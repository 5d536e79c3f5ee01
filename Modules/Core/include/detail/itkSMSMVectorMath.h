/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMVectorMath_h
#define itkSMSMVectorMath_h

#include <array>
#include <cmath>

namespace itk
{
/** A 3-vector and a row-major 3x3 matrix as plain arrays (millimetres for points): the module's internal point and
 * matrix types, shared by generation and registration. Not API.
 * \ingroup StableMassSpringModels */
using SMSMVector3 = std::array<double, 3>;
using SMSMMatrix3 = std::array<double, 9>;

/** The few 3-vector operations the mesh and dynamics code needs on plain std::array<double, 3> (the module's
 * internal point type: trivially copyable, no ITK template instantiations in hot loops). Not API.
 * \ingroup StableMassSpringModels */
namespace SMSMVectorMath
{
using Vec3 = std::array<double, 3>;

inline Vec3
Sub(const Vec3 & a, const Vec3 & b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}

inline Vec3
Cross(const Vec3 & a, const Vec3 & b)
{
  return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
}

inline double
Dot(const Vec3 & a, const Vec3 & b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

inline double
Norm(const Vec3 & a)
{
  return std::sqrt(Dot(a, a));
}
} // namespace SMSMVectorMath
} // end namespace itk

#endif
