/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The voxel-scanning helpers of the generation filters: the vectorised line searches, the zero-filled image
// buffer, and the integer fast path of the segmentation scan (same result as the general path).
#include "itkSMSMBinaryInput.h"
#include "itkSMSMImageBuffer.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <iostream>
#include <random>
#include <vector>

namespace
{
template <bool Equal, typename T>
std::size_t
NaiveFirst(const std::vector<T> & line, std::size_t begin, std::size_t end, T value)
{
  for (std::size_t i = begin; i < end; ++i)
  {
    if ((line[i] == value) == Equal)
    {
      return i;
    }
  }
  return end;
}

template <bool Equal, typename T>
std::size_t
NaiveLast(const std::vector<T> & line, std::size_t begin, std::size_t end, T value)
{
  for (std::size_t i = end; i > begin; --i)
  {
    if ((line[i - 1] == value) == Equal)
    {
      return i - 1;
    }
  }
  return end;
}

template <typename T>
void
CheckLineSearches()
{
  std::mt19937 random(7);
  std::size_t  checks = 0;
  for (std::size_t length : { 0, 1, 2, 31, 32, 33, 63, 64, 65, 100, 257 })
  {
    for (int trial = 0; trial < 40; ++trial)
    {
      // Sparse, dense and mixed lines of 0 and 1.
      const unsigned int          density = trial % 4 == 0 ? 0 : (trial % 4 == 1 ? 100 : 1 + random() % 60);
      std::vector<T>              line(length);
      std::bernoulli_distribution one(density / 100.0);
      for (T & v : line)
      {
        v = static_cast<T>(one(random) ? 1 : 0);
      }
      const std::size_t begin = length > 0 ? random() % (length + 1) : 0;
      const std::size_t end = begin + (length > begin ? random() % (length - begin + 1) : 0);
      for (const T value : { T{ 0 }, T{ 1 } })
      {
        EXPECT_EQ((itk::SMSMFindInLine<true>(line.data(), begin, end, value)),
                  NaiveFirst<true>(line, begin, end, value));
        EXPECT_EQ((itk::SMSMFindInLine<false>(line.data(), begin, end, value)),
                  NaiveFirst<false>(line, begin, end, value));
        EXPECT_EQ((itk::SMSMFindLastInLine<true>(line.data(), begin, end, value)),
                  NaiveLast<true>(line, begin, end, value));
        EXPECT_EQ((itk::SMSMFindLastInLine<false>(line.data(), begin, end, value)),
                  NaiveLast<false>(line, begin, end, value));
        EXPECT_EQ(itk::SMSMLineHolds(line.data(), begin, end, value), NaiveFirst<true>(line, begin, end, value) < end);
        checks += 5;
      }
    }
  }
  std::cout << "line searches checked: " << checks << std::endl;
}
} // namespace

TEST(SMSMImageBuffer, LineSearchesEqualTheNaiveLoops)
{
  CheckLineSearches<std::uint8_t>();
  CheckLineSearches<float>();
  CheckLineSearches<short>();
}

TEST(SMSMImageBuffer, ZeroedImagesAreZeroWritableAndReleased)
{
  using ImageType = itk::Image<std::uint16_t, 3>;
  // A large buffer (mapped pages) and a small one (calloc).
  for (const unsigned int n : { 150u, 9u })
  {
    auto                 image = ImageType::New();
    ImageType::SizeType  size = { { n, n + 1, n + 2 } };
    ImageType::IndexType start = { { -3, 4, 5 } };
    image->SetRegions(ImageType::RegionType(start, size));
    itk::SMSMAllocateZeroed(image.GetPointer());
    const std::size_t pixels = image->GetBufferedRegion().GetNumberOfPixels();
    ASSERT_NE(image->GetBufferPointer(), nullptr);
    std::size_t nonZero = 0;
    for (std::size_t i = 0; i < pixels; ++i)
    {
      nonZero += image->GetBufferPointer()[i] != 0;
    }
    EXPECT_EQ(nonZero, 0u);
    // Write a pattern into a few slices and read it through the image's own access.
    for (std::size_t i = 0; i < pixels; i += 97)
    {
      image->GetBufferPointer()[i] = static_cast<std::uint16_t>(i % 65521);
    }
    ImageType::IndexType last = start;
    for (unsigned int d = 0; d < 3; ++d)
    {
      last[d] += static_cast<itk::IndexValueType>(size[d]) - 1;
    }
    image->SetPixel(last, 4242);
    EXPECT_EQ(image->GetPixel(last), 4242);
    EXPECT_EQ(image->GetPixel(start), 0);
    // Graft: the second image shares the buffer and keeps it alive after the first goes.
    auto copy = ImageType::New();
    copy->Graft(image);
    image = nullptr;
    EXPECT_EQ(copy->GetPixel(last), 4242);
    // Growing the container moves the pixels into a new zeroed block.
    auto * container = copy->GetPixelContainer();
    container->Reserve(pixels + 1000, false);
    EXPECT_EQ(container->GetBufferPointer()[97], static_cast<std::uint16_t>(97 % 65521));
    EXPECT_EQ(container->GetBufferPointer()[pixels + 999], 0);
    std::cout << n << "^3: " << pixels << " zero pixels, pattern kept after graft and growth" << std::endl;
  }
}

TEST(SMSMImageBuffer, IntegerScanEqualsTheGeneralScan)
{
  // Rows of one value, of 0 and one label, and of several labels; the integer path (short) must give what the
  // general path (float) gives for the same values: label, box, counts and the same messages.
  using ShortImage = itk::Image<short, 3>;
  using FloatImage = itk::Image<float, 3>;
  std::mt19937 random(3);
  for (int trial = 0; trial < 30; ++trial)
  {
    const unsigned int    nx = 5 + random() % 70, ny = 3 + random() % 9, nz = 2 + random() % 6;
    auto                  a = ShortImage::New();
    auto                  b = FloatImage::New();
    ShortImage::SizeType  size = { { nx, ny, nz } };
    ShortImage::IndexType start = { { 2, -1, 0 } };
    a->SetRegions(ShortImage::RegionType(start, size));
    b->SetRegions(FloatImage::RegionType(start, size));
    a->Allocate();
    b->Allocate();
    const int  labels = 1 + trial % 3; // 1: binary; more: label images
    const bool negative = trial % 5 == 4;
    for (std::size_t i = 0; i < a->GetBufferedRegion().GetNumberOfPixels(); ++i)
    {
      const std::size_t row = i / nx;
      short             v = 0;
      switch (row % 4)
      {
        case 0:
          v = 0;
          break;
        case 1:
          v = static_cast<short>(random() % 3 == 0 ? 1 : 0);
          break;
        case 2:
          v = static_cast<short>(random() % (labels + 1));
          break;
        default:
          v = static_cast<short>(row % 8 == 3 ? 1 : 0);
      }
      if (negative && v == 1)
      {
        v = -1;
      }
      a->GetBufferPointer()[i] = v;
      b->GetBufferPointer()[i] = static_cast<float>(v);
    }
    for (const double label : { 0.0, 1.0, 2.0, -1.0 })
    {
      std::string               messageA, messageB;
      itk::SMSMSegmentationScan scanA, scanB;
      try
      {
        scanA = itk::SMSMScanSegmentation(a.GetPointer(), label, "scan");
      }
      catch (const itk::ExceptionObject & e)
      {
        messageA = e.GetDescription();
      }
      try
      {
        scanB = itk::SMSMScanSegmentation(b.GetPointer(), label, "scan");
      }
      catch (const itk::ExceptionObject & e)
      {
        messageB = e.GetDescription();
      }
      EXPECT_EQ(messageA, messageB);
      if (messageA.empty() && messageB.empty())
      {
        EXPECT_EQ(scanA.label, scanB.label);
        EXPECT_EQ(scanA.objectVoxels, scanB.objectVoxels);
        for (unsigned int d = 0; d < 3; ++d)
        {
          EXPECT_EQ(scanA.lower[d], scanB.lower[d]);
          EXPECT_EQ(scanA.upper[d], scanB.upper[d]);
        }
      }
      if (trial == 0)
      {
        std::cout << "label " << label << ": "
                  << (messageA.empty() ? "objectVoxels " + std::to_string(scanA.objectVoxels) : messageA) << std::endl;
      }
    }
  }
}
