/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "detail/itkSMSMImageFeatures.h"

#include "itkMacro.h"

#include <algorithm>
#include <cmath>

namespace itk
{

namespace
{
void
Parallel(MultiThreaderBase * threader, std::size_t n, const std::function<void(std::size_t)> & f)
{
  if (threader == nullptr || n < 2)
  {
    for (std::size_t i = 0; i < n; ++i)
    {
      f(i);
    }
    return;
  }
  threader->ParallelizeArray(
    0, n, [&f](SizeValueType i) { f(i); }, nullptr);
}

/** Smooths along one axis with a normalised Gaussian (edge voxels replicated). */
void
SmoothAxis(std::vector<float> &               data,
           const std::array<std::size_t, 3> & size,
           unsigned int                       axis,
           double                             sigmaVoxels,
           MultiThreaderBase *                threader)
{
  if (!(sigmaVoxels > 0.1) || size[axis] < 2)
  {
    return;
  }
  const int           radius = std::max(1, static_cast<int>(std::ceil(4.0 * sigmaVoxels)));
  std::vector<double> kernel(2 * radius + 1);
  double              sum = 0.0;
  for (int k = -radius; k <= radius; ++k)
  {
    kernel[k + radius] = std::exp(-0.5 * k * k / (sigmaVoxels * sigmaVoxels));
    sum += kernel[k + radius];
  }
  for (double & k : kernel)
  {
    k /= sum;
  }
  const std::size_t stride[3] = { 1, size[0], size[0] * size[1] };
  const std::size_t n = size[axis];
  // The lines along the axis, indexed by the other two coordinates.
  const unsigned int a1 = axis == 0 ? 1 : 0;
  const unsigned int a2 = axis == 2 ? 1 : 2;
  const std::size_t  lines = size[a1] * size[a2];
  const std::size_t  r = static_cast<std::size_t>(radius);
  Parallel(threader, size[a2], [&](std::size_t i2) {
    // The line with its edge voxels replicated radius times on both sides.
    std::vector<double> line(n + 2 * r);
    for (std::size_t i1 = 0; i1 < size[a1]; ++i1)
    {
      const std::size_t start = i1 * stride[a1] + i2 * stride[a2];
      for (std::size_t i = 0; i < n; ++i)
      {
        line[r + i] = data[start + i * stride[axis]];
      }
      std::fill(line.begin(), line.begin() + radius, line[r]);
      std::fill(line.end() - radius, line.end(), line[r + n - 1]);
      for (std::size_t i = 0; i < n; ++i)
      {
        double acc = 0.0;
        for (std::size_t k = 0; k <= 2 * r; ++k)
        {
          acc += kernel[k] * line[i + k];
        }
        data[start + i * stride[axis]] = static_cast<float>(acc);
      }
    }
  });
  (void)lines;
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
    for (unsigned int axis = 0; axis < 3; ++axis)
    {
      SmoothAxis(m_Intensity, m_Size, axis, sigma / spacing[axis], threader);
    }
  }
  if (!gradient)
  {
    return;
  }
  m_Gradient.assign(3 * n, 0.0f);
  const std::size_t   stride[3] = { 1, size[0], size[0] * size[1] };
  const SMSMMatrix3 & M = m_PhysicalToIndex;
  std::vector<float>  magnitude(n);
  Parallel(threader, size[2], [&](std::size_t z) {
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
  });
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
