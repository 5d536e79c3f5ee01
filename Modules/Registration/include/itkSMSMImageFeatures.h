/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMImageFeatures_h
#define itkSMSMImageFeatures_h

#include "itkMultiThreaderBase.h"
#include "itkSMSMRigidFit.h"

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
 * a separable, truncated (4 sigma) and normalised Gaussian with per-axis widths sigma / spacing; the
 * gradient is the central difference of the smoothed block mapped to physical space (M^T g). Points
 * outside the block (beyond half a voxel from its outer voxel centres) are reported as not sampled, so
 * sensors ignore image regions they cannot see.
 *
 * Deterministic: the result does not depend on the number of threads.
 * \ingroup StableMassSpringModels
 */
class SMSMImageFeatures
{
public:
  /** Computes the features. sigma <= 0: no smoothing. threader may be null (serial). */
  void
  Compute(std::vector<float>                 block,
          const std::array<std::size_t, 3> & size,
          const SMSMVector3 &                origin,
          const SMSMVector3 &                spacing,
          const SMSMMatrix3 &                physicalToIndex,
          double                             sigma,
          MultiThreaderBase *                threader = nullptr);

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
  bool
  ToIndex(const SMSMVector3 & p, std::size_t base[3], double frac[3]) const;

  std::array<std::size_t, 3> m_Size{ { 0, 0, 0 } };
  std::size_t                m_NumberOfVoxels{ 0 };
  SMSMVector3                m_Origin{ 0, 0, 0 };
  SMSMVector3                m_Spacing{ 1, 1, 1 };
  SMSMMatrix3                m_PhysicalToIndex{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  std::vector<float>         m_Intensity;
  std::vector<float>         m_Gradient; // 3 per voxel, physical
  double                     m_GradientP99{ 0.0 };
};

} // end namespace itk

#endif
