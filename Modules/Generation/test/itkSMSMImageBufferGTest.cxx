/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The voxel-scanning helpers of the generation filters: the line searches, the search box and the zero-filled
// image buffer.
#include "detail/itkSMSMImageBuffer.h"

#include <gtest/gtest.h>

#include <array>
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

TEST(SMSMImageBuffer, SearchBoxIsTheSearchRegionInsideTheBuffer)
{
  using RegionType = itk::ImageRegion<3>;
  const RegionType           buffered({ { 2, -1, 0 } }, { { 10, 8, 6 } });
  std::array<std::size_t, 3> lower;
  std::array<std::size_t, 3> upper;
  itk::SMSMSearchBox(buffered, RegionType(), lower, upper);
  EXPECT_EQ(lower, (std::array<std::size_t, 3>{ { 0, 0, 0 } }));
  EXPECT_EQ(upper, (std::array<std::size_t, 3>{ { 10, 8, 6 } }));
  itk::SMSMSearchBox(buffered, RegionType({ { 0, 1, 2 } }, { { 5, 20, 2 } }), lower, upper);
  EXPECT_EQ(lower, (std::array<std::size_t, 3>{ { 0, 2, 2 } }));
  EXPECT_EQ(upper, (std::array<std::size_t, 3>{ { 3, 8, 4 } }));
  itk::SMSMSearchBox(buffered, RegionType({ { 20, 0, 0 } }, { { 5, 5, 5 } }), lower, upper);
  EXPECT_EQ(lower, upper);
}

TEST(SMSMImageBuffer, ZeroedImagesAreZeroWritableAndReleased)
{
  using ImageType = itk::Image<std::uint16_t, 3>;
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
