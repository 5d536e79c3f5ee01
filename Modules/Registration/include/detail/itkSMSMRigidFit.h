/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMRigidFit_h
#define itkSMSMRigidFit_h

// This header deliberately includes no ITK and no Eigen header: its implementation uses Eigen 3.4 and
// must include it before any ITK header (Debian's ITK bundles an older Eigen).
#include "detail/itkSMSMVectorMath.h"

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace itk
{

/** Root mean square distance of points from their centroid (mm); 0 for no points. */
inline double
SMSMRootMeanSquareRadius(const std::vector<SMSMVector3> & points)
{
  if (points.empty())
  {
    return 0.0;
  }
  SMSMVector3 centroid{ 0.0, 0.0, 0.0 };
  for (const SMSMVector3 & p : points)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      centroid[d] += p[d] / static_cast<double>(points.size());
    }
  }
  double sum = 0.0;
  for (const SMSMVector3 & p : points)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      sum += (p[d] - centroid[d]) * (p[d] - centroid[d]);
    }
  }
  return std::sqrt(sum / static_cast<double>(points.size()));
}

/** The rotation R (det R = +1) that maximises trace(R^T H), i.e. the best rotation of a point set onto
 * another when H = sum_i w_i (y_i - c_y)(x_i - c_x)^T is their cross-covariance (Kabsch; reflections are
 * fixed by flipping the axis of the smallest singular value). singularValues, when given, receives the
 * singular values of H in decreasing order. H must be finite; a zero H gives the identity.
 *
 * \par References
 * Kabsch W.: "A solution for the best rotation to relate two sets of vectors", Acta Cryst. A32, 1976.
 * \ingroup StableMassSpringModels */
SMSMMatrix3
SMSMNearestRotation(const SMSMMatrix3 & H, double * singularValues = nullptr);

/** \class SMSMSimilarityTransform
 * \brief y = scale * R x + translation.
 * \ingroup StableMassSpringModels */
struct SMSMSimilarityTransform
{
  SMSMMatrix3 rotation{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  double      scale{ 1.0 };
  SMSMVector3 translation{ 0, 0, 0 };

  SMSMVector3
  Apply(const SMSMVector3 & x) const
  {
    SMSMVector3 y;
    for (unsigned int r = 0; r < 3; ++r)
    {
      y[r] =
        scale * (rotation[3 * r] * x[0] + rotation[3 * r + 1] * x[1] + rotation[3 * r + 2] * x[2]) + translation[r];
    }
    return y;
  }
};

/** Least-squares similarity (or rigid motion when estimateScale is false) mapping source[i] onto target[i]
 * (Eigen::umeyama: Umeyama's method, reflections excluded). Throws an itk::ExceptionObject for fewer than 3 pairs, for
 * different counts, for non-finite coordinates, or when the source points are collinear (the rotation
 * about their line would be undetermined).
 *
 * \par References
 * Umeyama S.: "Least-squares estimation of transformation parameters between two point patterns",
 * IEEE TPAMI 13(4), 1991.
 * \ingroup StableMassSpringModels */
SMSMSimilarityTransform
SMSMFitSimilarity(const std::vector<SMSMVector3> & source,
                  const std::vector<SMSMVector3> & target,
                  bool                             estimateScale = true);

} // end namespace itk

#endif
