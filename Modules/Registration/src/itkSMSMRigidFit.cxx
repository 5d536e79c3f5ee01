/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Eigen 3.4 first: Debian's ITK bundles an older Eigen under the same header names.
#include <Eigen/Dense>

#include "detail/itkSMSMRigidFit.h"

#include "itkMacro.h"

#include <cmath>

namespace itk
{

namespace
{
Eigen::Matrix3d
ToEigen(const SMSMMatrix3 & m)
{
  Eigen::Matrix3d e;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      e(r, c) = m[3 * r + c];
    }
  }
  return e;
}

SMSMMatrix3
FromEigen(const Eigen::Matrix3d & e)
{
  SMSMMatrix3 m;
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      m[3 * r + c] = e(r, c);
    }
  }
  return m;
}

bool
AllFinite(const std::vector<SMSMVector3> & points)
{
  for (const auto & p : points)
  {
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    {
      return false;
    }
  }
  return true;
}
} // namespace

SMSMMatrix3
SMSMNearestRotation(const SMSMMatrix3 & H, double * singularValues)
{
  const Eigen::Matrix3d                   h = ToEigen(H);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (singularValues != nullptr)
  {
    for (unsigned int i = 0; i < 3; ++i)
    {
      singularValues[i] = svd.singularValues()(i);
    }
  }
  if (!(svd.singularValues()(0) > 0.0))
  {
    return SMSMMatrix3{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  }
  const Eigen::Matrix3d & U = svd.matrixU();
  const Eigen::Matrix3d & V = svd.matrixV();
  Eigen::Vector3d         d(1.0, 1.0, (U * V.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  return FromEigen(U * d.asDiagonal() * V.transpose());
}

SMSMSimilarityTransform
SMSMFitSimilarity(const std::vector<SMSMVector3> & source, const std::vector<SMSMVector3> & target, bool estimateScale)
{
  if (source.size() != target.size())
  {
    itkGenericExceptionMacro("Cannot fit a similarity transform: " << source.size() << " source points but "
                                                                   << target.size()
                                                                   << " target points; give them in pairs.");
  }
  if (source.size() < 3)
  {
    itkGenericExceptionMacro("Cannot fit a similarity transform from " << source.size()
                                                                       << " point pairs: at least 3 are needed.");
  }
  if (!AllFinite(source) || !AllFinite(target))
  {
    itkGenericExceptionMacro("Cannot fit a similarity transform: a point has a non-finite coordinate.");
  }
  Eigen::Matrix3Xd x(3, source.size());
  Eigen::Matrix3Xd y(3, target.size());
  for (std::size_t i = 0; i < source.size(); ++i)
  {
    x.col(static_cast<Eigen::Index>(i)) = Eigen::Vector3d(source[i][0], source[i][1], source[i][2]);
    y.col(static_cast<Eigen::Index>(i)) = Eigen::Vector3d(target[i][0], target[i][1], target[i][2]);
  }
  // Collinear points leave the rotation about their line undetermined (source) or map a volume onto a line
  // (target): the second largest eigenvalue of the spread must not vanish.
  const auto collinear = [](const Eigen::Matrix3Xd & points) {
    const Eigen::Matrix3Xd                               centred = points.colwise() - points.rowwise().mean();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(centred * centred.transpose());
    const Eigen::Vector3d                                ev = spread.eigenvalues(); // ascending
    return !(ev(2) > 0.0) || ev(1) < 1e-10 * ev(2);
  };
  if (collinear(x))
  {
    itkGenericExceptionMacro("Cannot fit a similarity transform: the " << source.size()
                                                                       << " source points are collinear (or coincide), "
                                                                          "so the rotation about their line is "
                                                                          "undetermined. Use points that span a plane "
                                                                          "or, better, a volume.");
  }
  if (collinear(y))
  {
    itkGenericExceptionMacro("Cannot fit a similarity transform: the "
                             << target.size()
                             << " target points are collinear (or coincide), so they cannot place a volume. Use "
                                "points that span a plane or, better, a volume.");
  }
  const Eigen::Matrix4d   fit = Eigen::umeyama(x, y, estimateScale);
  const Eigen::Matrix3d   scaledRotation = fit.topLeftCorner<3, 3>();
  const double            scale = std::cbrt(scaledRotation.determinant());
  SMSMSimilarityTransform result;
  if (!(scale > 0.0) || !std::isfinite(scale))
  {
    itkGenericExceptionMacro("Cannot fit a similarity transform: the fitted scale " << scale
                                                                                    << " is not positive; the point "
                                                                                       "pairs do not correspond.");
  }
  result.rotation = FromEigen(scaledRotation / scale);
  result.scale = estimateScale ? scale : 1.0;
  result.translation = { fit(0, 3), fit(1, 3), fit(2, 3) };
  return result;
}

} // end namespace itk
