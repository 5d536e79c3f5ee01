/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMImageFeatures.h"

#include "itkImage.h"
#include "itkMacro.h"
#include "itkRecursiveGaussianImageFilter.h"

#include <algorithm>
#include <cmath>

namespace itk
{

namespace
{
/** Smooths the block in place with ITK's recursive Gaussian (Deriche), sigma in mm, along every axis of at least
 * four voxels (the filter's minimum) whose sigma is more than a tenth of a voxel. */
void
SmoothBlock(std::vector<float> &               data,
            const std::array<std::size_t, 3> & size,
            const SMSMVector3 &                spacing,
            double                             sigma,
            MultiThreaderBase *                threader)
{
  using ImageType = Image<float, 3>;
  using GaussianType = RecursiveGaussianImageFilter<ImageType, ImageType>;
  auto                   image = ImageType::New();
  ImageType::SizeType    imageSize;
  ImageType::SpacingType imageSpacing;
  for (unsigned int a = 0; a < 3; ++a)
  {
    imageSize[a] = size[a];
    imageSpacing[a] = spacing[a];
  }
  image->SetRegions(imageSize);
  image->SetSpacing(imageSpacing);
  image->GetPixelContainer()->SetImportPointer(data.data(), data.size(), false);
  ImageType::Pointer smoothed = image;
  for (unsigned int axis = 0; axis < 3; ++axis)
  {
    if (!(sigma / spacing[axis] > 0.1) || size[axis] < 4)
    {
      continue;
    }
    auto gaussian = GaussianType::New();
    gaussian->SetInput(smoothed);
    gaussian->SetDirection(axis);
    gaussian->SetSigma(sigma);
    gaussian->SetOrder(GaussianOrderEnum::ZeroOrder);
    gaussian->SetNormalizeAcrossScale(false);
    if (threader != nullptr)
    {
      gaussian->SetNumberOfWorkUnits(threader->GetNumberOfWorkUnits());
    }
    gaussian->Update();
    smoothed = gaussian->GetOutput();
    smoothed->DisconnectPipeline();
  }
  if (smoothed != image)
  {
    std::copy(smoothed->GetBufferPointer(), smoothed->GetBufferPointer() + data.size(), data.begin());
  }
}
} // namespace

void
SMSMImageFeatures::Compute(std::vector<float>                 block,
                           const std::array<std::size_t, 3> & size,
                           const SMSMVector3 &                origin,
                           const SMSMVector3 &                spacing,
                           const SMSMMatrix3 &                physicalToIndex,
                           double                             sigma,
                           MultiThreaderBase *                threader,
                           bool                               gradient)
{
  const std::size_t n = size[0] * size[1] * size[2];
  if (block.size() != n)
  {
    itkGenericExceptionMacro("SMSMImageFeatures: the block holds " << block.size() << " values but its size " << size[0]
                                                                   << "x" << size[1] << "x" << size[2] << " needs " << n
                                                                   << ".");
  }
  m_Size = size;
  m_NumberOfVoxels = n;
  m_Origin = origin;
  m_Spacing = spacing;
  m_PhysicalToIndex = physicalToIndex;
  m_Intensity = std::move(block);
  m_Gradient.clear();
  m_GradientP99 = 0.0;
  for (unsigned int a = 0; a < 3; ++a)
  {
    m_Upper[a] = static_cast<double>(size[a]) - 0.5;
    m_Last[a] = size[a] > 0 ? static_cast<double>(size[a] - 1) : 0.0;
  }
  m_Stride = { size[0] > 1 ? std::size_t{ 1 } : 0, size[1] > 1 ? size[0] : 0, size[2] > 1 ? size[0] * size[1] : 0 };
  if (n == 0)
  {
    return;
  }
  if (sigma > 0.0)
  {
    SmoothBlock(m_Intensity, m_Size, spacing, sigma, threader);
  }
  if (!gradient)
  {
    return;
  }
  m_Gradient.assign(3 * n, 0.0f);
  const std::size_t   stride[3] = { 1, size[0], size[0] * size[1] };
  const SMSMMatrix3 & M = m_PhysicalToIndex;
  std::vector<float>  magnitude(n);
  // Without a threader, one work unit of a new one: the calling thread does the work.
  MultiThreaderBase::Pointer serial;
  if (threader == nullptr)
  {
    serial = MultiThreaderBase::New();
    serial->SetNumberOfWorkUnits(1);
    threader = serial;
  }
  threader->ParallelizeArray(
    0,
    size[2],
    [&](SizeValueType z) {
      for (std::size_t y = 0; y < size[1]; ++y)
      {
        for (std::size_t x = 0; x < size[0]; ++x)
        {
          const std::size_t c[3] = { x, y, z };
          const std::size_t v = x + y * stride[1] + z * stride[2];
          double            g[3];
          for (unsigned int a = 0; a < 3; ++a)
          {
            if (size[a] < 2)
            {
              g[a] = 0.0;
              continue;
            }
            const std::size_t lo = c[a] > 0 ? v - stride[a] : v;
            const std::size_t hi = c[a] + 1 < size[a] ? v + stride[a] : v;
            const double      h = (c[a] > 0 ? 1.0 : 0.0) + (c[a] + 1 < size[a] ? 1.0 : 0.0);
            g[a] = (static_cast<double>(m_Intensity[hi]) - m_Intensity[lo]) / h;
          }
          double mag2 = 0.0;
          for (unsigned int r = 0; r < 3; ++r)
          {
            // Physical gradient = M^T g (index = M (p - origin)).
            const double gp = M[r] * g[0] + M[3 + r] * g[1] + M[6 + r] * g[2];
            m_Gradient[3 * v + r] = static_cast<float>(gp);
            mag2 += gp * gp;
          }
          magnitude[v] = static_cast<float>(std::sqrt(mag2));
        }
      }
    },
    nullptr);
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(0.99 * static_cast<double>(n)));
  std::nth_element(magnitude.begin(), magnitude.begin() + k, magnitude.end());
  m_GradientP99 = magnitude[k];
}

bool
SMSMImageFeatures::SampleIntensity(const SMSMVector3 & p, double & value) const
{
  return this->SampleIntensityAtIndex(this->ToContinuousIndex(p), value);
}

bool
SMSMImageFeatures::SampleGradient(const SMSMVector3 & p, SMSMVector3 & gradient) const
{
  return this->SampleGradientAtIndex(this->ToContinuousIndex(p), gradient);
}

} // end namespace itk
