/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMImageFeatures_h
#define itkSMSMImageFeatures_h

#include "itkMultiThreaderBase.h"
#include "detail/itkSMSMImageBlock.h"
#include "detail/itkSMSMVectorMath.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace itk
{

/** \class SMSMImageFeatures
 * \brief The image features the sensors of a Stable Mass-Spring Model read: the Gaussian-smoothed
 * intensities and their gradient (physical units: intensity per mm), computed once on a cropped block
 * of the image and sampled by trilinear interpolation at physical points.
 *
 * The block is given as a float buffer (first index fastest) with its geometry: size, the physical
 * position of its first voxel, the spacing, and the matrix that maps a physical offset to a continuous
 * index offset (the inverse of direction * diag(spacing)), so any orientation is honoured. Smoothing is
 * ITK's recursive Gaussian (RecursiveGaussianImageFilter, Deriche's approximation) of sigma mm along every axis
 * of at least four voxels; the gradient is the central difference of the smoothed block mapped to physical space (M^T
 * g). Points outside the block (beyond half a voxel from its outer voxel centres) are reported as not sampled, so
 * sensors ignore image regions they cannot see.
 *
 * Deterministic: the result does not depend on the number of threads.
 * \ingroup StableMassSpringModels
 */
class SMSMImageFeatures
{
public:
  /** Computes the features. sigma <= 0: no smoothing. threader may be null (serial). Without gradient, only
   * the smoothed intensities are computed: SampleGradient then samples nothing and the percentile is 0. */
  void
  Compute(std::vector<float>                 block,
          const std::array<std::size_t, 3> & size,
          const SMSMVector3 &                origin,
          const SMSMVector3 &                spacing,
          const SMSMMatrix3 &                physicalToIndex,
          double                             sigma,
          MultiThreaderBase *                threader = nullptr,
          bool                               gradient = true);

  /** The same for a block cut out of an image (SMSMExtractImageBlock). */
  void
  Compute(const SMSMImageBlock & block, double sigma, MultiThreaderBase * threader = nullptr, bool gradient = true)
  {
    this->Compute(
      block.values, block.size, block.origin, block.spacing, block.physicalToIndex, sigma, threader, gradient);
  }
  /** True when the block holds no voxel (the model lies outside the image). */
  bool
  IsEmpty() const
  {
    return m_NumberOfVoxels == 0;
  }

  /** Smoothed intensity at p; false (value untouched) outside the block. */
  bool
  SampleIntensity(const SMSMVector3 & p, double & value) const;

  /** Smoothed gradient (physical, per mm) at p; false outside the block. */
  bool
  SampleGradient(const SMSMVector3 & p, SMSMVector3 & gradient) const;

  /** Fast path for sensors that sample many points around one position: the continuous index of a
   * physical point, the index offset of a physical offset (both in the block's index space), and
   * sampling at a continuous index. SampleIntensity(p) equals SampleIntensityAtIndex(ToContinuousIndex(p))
   * up to rounding. */
  SMSMVector3
  ToContinuousIndex(const SMSMVector3 & p) const
  {
    const double d[3] = { p[0] - m_Origin[0], p[1] - m_Origin[1], p[2] - m_Origin[2] };
    return this->OffsetToIndex(SMSMVector3{ d[0], d[1], d[2] });
  }
  SMSMVector3
  OffsetToIndex(const SMSMVector3 & d) const
  {
    const SMSMMatrix3 & M = m_PhysicalToIndex;
    return { M[0] * d[0] + M[1] * d[1] + M[2] * d[2],
             M[3] * d[0] + M[4] * d[1] + M[5] * d[2],
             M[6] * d[0] + M[7] * d[1] + M[8] * d[2] };
  }
  bool
  SampleIntensityAtIndex(const SMSMVector3 & q, double & value) const
  {
    std::size_t v;
    double      f[3];
    if (!this->Locate(q, v, f))
    {
      return false;
    }
    value = Trilinear(m_Intensity.data() + v, m_Stride[0], m_Stride[1], m_Stride[2], f);
    return true;
  }
  bool
  SampleGradientAtIndex(const SMSMVector3 & q, SMSMVector3 & gradient) const
  {
    std::size_t v;
    double      f[3];
    if (m_Gradient.empty() || !this->Locate(q, v, f))
    {
      return false;
    }
    for (unsigned int r = 0; r < 3; ++r)
    {
      gradient[r] = Trilinear(m_Gradient.data() + 3 * v + r, 3 * m_Stride[0], 3 * m_Stride[1], 3 * m_Stride[2], f);
    }
    return true;
  }

  /** The 99th percentile of the gradient magnitude over the block (0 for an empty or constant block). */
  double
  GetGradientMagnitudePercentile99() const
  {
    return m_GradientP99;
  }

  const std::array<std::size_t, 3> &
  GetSize() const
  {
    return m_Size;
  }
  double
  GetMinimumSpacing() const
  {
    return std::min(m_Spacing[0], std::min(m_Spacing[1], m_Spacing[2]));
  }

private:
  /** Trilinear interpolation in the cell whose first value is p, the neighbours being sx, sy, sz values on. */
  static double
  Trilinear(const float * p, std::size_t sx, std::size_t sy, std::size_t sz, const double f[3])
  {
    const double c00 = p[0] + f[0] * (p[sx] - p[0]);
    const double c10 = p[sy] + f[0] * (p[sy + sx] - p[sy]);
    const double c01 = p[sz] + f[0] * (p[sz + sx] - p[sz]);
    const double c11 = p[sz + sy] + f[0] * (p[sz + sy + sx] - p[sz + sy]);
    const double c0 = c00 + f[1] * (c10 - c00);
    const double c1 = c01 + f[1] * (c11 - c01);
    return c0 + f[2] * (c1 - c0);
  }

  /** The first voxel of the interpolation cell and the fractions; false outside the block (beyond half a
   * voxel from its outer voxel centres). */
  bool
  Locate(const SMSMVector3 & q, std::size_t & first, double frac[3]) const
  {
    if (m_NumberOfVoxels == 0)
    {
      return false;
    }
    std::size_t b[3];
    for (unsigned int a = 0; a < 3; ++a)
    {
      if (!(q[a] >= -0.5 && q[a] <= m_Upper[a]))
      {
        return false;
      }
      const double c = std::clamp(q[a], 0.0, m_Last[a]);
      b[a] = static_cast<std::size_t>(c);
      if (b[a] + 1 >= m_Size[a])
      {
        b[a] = m_Size[a] >= 2 ? m_Size[a] - 2 : 0;
      }
      frac[a] = m_Size[a] >= 2 ? c - static_cast<double>(b[a]) : 0.0;
    }
    first = b[0] + b[1] * m_Size[0] + b[2] * m_Size[0] * m_Size[1];
    return true;
  }

  std::array<std::size_t, 3> m_Size{ { 0, 0, 0 } };
  std::size_t                m_NumberOfVoxels{ 0 };
  SMSMVector3                m_Origin{ 0, 0, 0 };
  SMSMVector3                m_Spacing{ 1, 1, 1 };
  SMSMMatrix3                m_PhysicalToIndex{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  std::vector<float>         m_Intensity;
  std::vector<float>         m_Gradient; // 3 per voxel, physical
  double                     m_GradientP99{ 0.0 };
  /** Per axis: size - 0.5 (the sampling bound), size - 1 (the last voxel), and the neighbour stride in
   * the interpolation cell (0 along an axis of one voxel). */
  std::array<double, 3>      m_Upper{ { 0, 0, 0 } };
  std::array<double, 3>      m_Last{ { 0, 0, 0 } };
  std::array<std::size_t, 3> m_Stride{ { 0, 0, 0 } };
};

} // end namespace itk

#endif
