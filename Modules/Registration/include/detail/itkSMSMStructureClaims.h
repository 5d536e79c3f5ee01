/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMStructureClaims_h
#define itkSMSMStructureClaims_h

#include "itkImage.h"

namespace itk
{
/** \brief The claim of one adapted structure of a set on the voxels of its voxelised surface (step 3 of
 * SMSMSegmentStructureSet).
 *
 * d_s(x) is the depth of voxel centre x in the structure's voxelised surface V_s: the distance to the nearest voxel
 * centre outside V_s (one voxel spacing on V_s's border). z_s(x) = |I(x) - m_s| / sigma_s is how far the voxel's
 * intensity lies from the structure's intensities in this image, with m_s the median of I over V_s and sigma_s =
 * 1.4826 MAD (the median absolute deviation as a standard deviation). A voxel inside V_A and V_B goes to
 *
 *     A   if d_A(x) > d_B(x),  or  d_A(x) = d_B(x) and z_A(x) < z_B(x)      (Wins(A, B, x)),
 *
 * the deeper structure, and where both are equally deep (the thin lens where two surfaces cross, one or two voxels
 * wide, is mostly so) the one whose intensities the voxel fits. Both keys depend only on the structure and x, so
 * the winner among several claimants does not depend on their order.
 * \ingroup StableMassSpringModels */
class SMSMStructureClaim
{
public:
  using MaskType = Image<unsigned char, 3>;
  using DepthType = Image<float, 3>;

  /** mask: V_s (non-zero inside) on the image's grid; region: the part of it that holds V_s; image: the image
   * segmented (on the mask's grid). */
  SMSMStructureClaim(const MaskType * mask, const ImageRegion<3> & region, const Image<float, 3> * image);

  /** d_s(x) (mm); 0 outside the region. */
  double
  Depth(const Image<float, 3>::PointType & x) const;
  /** z_s for an intensity. */
  double
  Misfit(double intensity) const;
  double
  GetMedian() const
  {
    return m_Median;
  }
  double
  GetSigma() const
  {
    return m_Sigma;
  }

  /** True when claim a takes voxel x (intensity I) from claim b. */
  static bool
  Wins(const SMSMStructureClaim & a, const SMSMStructureClaim & b, const Image<float, 3>::PointType & x, double I);

private:
  DepthType::Pointer m_Depth;
  double             m_Median{ 0.0 };
  double             m_Sigma{ 0.0 };
  double             m_Tie{ 0.0 };
};
} // end namespace itk

#endif
