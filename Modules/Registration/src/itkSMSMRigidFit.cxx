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
  const double    n = static_cast<double>(source.size());
  Eigen::Vector3d mx = Eigen::Vector3d::Zero();
  Eigen::Vector3d my = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i)
  {
    mx += Eigen::Vector3d(source[i][0], source[i][1], source[i][2]);
    my += Eigen::Vector3d(target[i][0], target[i][1], target[i][2]);
  }
  mx /= n;
  my /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d Cx = Eigen::Matrix3d::Zero();
  double          varianceX = 0.0;
  for (std::size_t i = 0; i < source.size(); ++i)
  {
    const Eigen::Vector3d x = Eigen::Vector3d(source[i][0], source[i][1], source[i][2]) - mx;
    const Eigen::Vector3d y = Eigen::Vector3d(target[i][0], target[i][1], target[i][2]) - my;
    H += y * x.transpose();
    Cx += x * x.transpose();
    varianceX += x.squaredNorm();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(Cx);
  const Eigen::Vector3d                                ev = spread.eigenvalues(); // ascending
  if (!(ev(2) > 0.0) || ev(1) < 1e-10 * ev(2))
  {
    itkGenericExceptionMacro("Cannot fit a similarity transform: the " << source.size()
                                                                       << " source points are collinear (or coincide), "
                                                                          "so the rotation about their line is "
                                                                          "undetermined. Use points that span a plane "
                                                                          "or, better, a volume.");
  }
  // The target side too: collinear target points map a volume onto a line (issue 17).
  {
    Eigen::Matrix3d Cy = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < target.size(); ++i)
    {
      const Eigen::Vector3d y = Eigen::Vector3d(target[i][0], target[i][1], target[i][2]) - my;
      Cy += y * y.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> targetSpread(Cy);
    const Eigen::Vector3d                                tv = targetSpread.eigenvalues(); // ascending
    if (!(tv(2) > 0.0) || tv(1) < 1e-10 * tv(2))
    {
      itkGenericExceptionMacro("Cannot fit a similarity transform: the "
                               << target.size()
                               << " target points are collinear (or coincide), so they cannot place a volume. Use "
                                  "points that span a plane or, better, a volume.");
    }
  }
  SMSMSimilarityTransform result;
  double                  sv[3];
  const SMSMMatrix3       R = SMSMNearestRotation(FromEigen(H), sv);
  const Eigen::Matrix3d   Re = ToEigen(R);
  double                  scale = 1.0;
  if (estimateScale)
  {
    // trace(D S): the smallest singular value counts negatively when a reflection was fixed.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double sign = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    scale = (sv[0] + sv[1] + sign * sv[2]) / varianceX;
    if (!(scale > 0.0) || !std::isfinite(scale))
    {
      itkGenericExceptionMacro("Cannot fit a similarity transform: the fitted scale " << scale
                                                                                      << " is not positive; the point "
                                                                                         "pairs do not correspond.");
    }
  }
  const Eigen::Vector3d t = my - scale * Re * mx;
  result.rotation = R;
  result.scale = scale;
  result.translation = { t(0), t(1), t(2) };
  return result;
}

void
SMSMThinPlateSpline::Fit(const std::vector<SMSMVector3> & centres, const std::vector<SMSMVector3> & displacements)
{
  if (centres.size() != displacements.size())
  {
    itkGenericExceptionMacro("Thin-plate spline: " << centres.size() << " centres but " << displacements.size()
                                                   << " displacements.");
  }
  if (!AllFinite(centres) || !AllFinite(displacements))
  {
    itkGenericExceptionMacro("Thin-plate spline: a centre or displacement has a non-finite coordinate.");
  }
  const std::size_t n = centres.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    for (std::size_t j = i + 1; j < n; ++j)
    {
      const double d =
        std::hypot(centres[i][0] - centres[j][0], centres[i][1] - centres[j][1], centres[i][2] - centres[j][2]);
      if (!(d > 1e-9))
      {
        itkGenericExceptionMacro("Thin-plate spline: centres " << i << " and " << j
                                                               << " coincide; landmarks must be distinct points.");
      }
    }
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 4, n + 4);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n + 4, 3);
  for (std::size_t i = 0; i < n; ++i)
  {
    for (std::size_t j = 0; j < n; ++j)
    {
      A(i, j) = std::hypot(centres[i][0] - centres[j][0], centres[i][1] - centres[j][1], centres[i][2] - centres[j][2]);
    }
    A(i, n) = 1.0;
    A(n, i) = 1.0;
    for (unsigned int c = 0; c < 3; ++c)
    {
      A(i, n + 1 + c) = centres[i][c];
      A(n + 1 + c, i) = centres[i][c];
      b(i, c) = displacements[i][c];
    }
  }
  const Eigen::MatrixXd x = A.completeOrthogonalDecomposition().solve(b);
  m_Centres = centres;
  m_Weights.assign(n, SMSMVector3{ 0, 0, 0 });
  for (std::size_t i = 0; i < n; ++i)
  {
    m_Weights[i] = { x(i, 0), x(i, 1), x(i, 2) };
  }
  for (unsigned int r = 0; r < 4; ++r)
  {
    m_Affine[r] = { x(n + r, 0), x(n + r, 1), x(n + r, 2) };
  }
}

SMSMVector3
SMSMThinPlateSpline::Evaluate(const SMSMVector3 & p) const
{
  SMSMVector3 d = m_Affine[0];
  for (unsigned int c = 0; c < 3; ++c)
  {
    for (unsigned int k = 0; k < 3; ++k)
    {
      d[k] += p[c] * m_Affine[1 + c][k];
    }
  }
  for (std::size_t i = 0; i < m_Centres.size(); ++i)
  {
    const double r = std::hypot(p[0] - m_Centres[i][0], p[1] - m_Centres[i][1], p[2] - m_Centres[i][2]);
    for (unsigned int k = 0; k < 3; ++k)
    {
      d[k] += r * m_Weights[i][k];
    }
  }
  return d;
}

} // end namespace itk
