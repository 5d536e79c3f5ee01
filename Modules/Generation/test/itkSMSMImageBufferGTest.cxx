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

#include <algorithm>
#include <array>
#include <cstdint>
#include <iostream>
#include <vector>

namespace
{
/** Lines of `other` with `value` planted at two known positions: every search in every sub-range [begin, end) has
 * a known answer (the first or last planted position inside the range, else end). */
template <typename T>
void
CheckLineSearches()
{
  std::size_t checks = 0;
  for (std::size_t length : { 1, 2, 31, 32, 33, 63, 64, 65, 100, 257 })
  {
    for (std::size_t first = 0; first < length; first += 5)
    {
      for (std::size_t gap : { 0, 1, 16, 40 })
      {
        const std::size_t second = std::min(length - 1, first + gap);
        for (const T value : { T{ 0 }, T{ 1 } })
        {
          const T        other = value == T{ 0 } ? T{ 1 } : T{ 0 };
          std::vector<T> line(length, other);
          line[first] = value;
          line[second] = value;
          for (std::size_t begin : { std::size_t{ 0 }, first, first + 1 })
          {
            for (std::size_t end : { length, second + 1, second, first })
            {
              if (begin > end)
              {
                continue;
              }
              const auto        inside = [begin, end](std::size_t i) { return begin <= i && i < end; };
              const std::size_t firstFound = inside(first) ? first : (inside(second) ? second : end);
              const std::size_t lastFound = inside(second) ? second : (inside(first) ? first : end);
              EXPECT_EQ((itk::SMSMFindInLine<true>(line.data(), begin, end, value)), firstFound);
              EXPECT_EQ((itk::SMSMFindInLine<false>(line.data(), begin, end, other)), firstFound);
              EXPECT_EQ((itk::SMSMFindLastInLine<true>(line.data(), begin, end, value)), lastFound);
              EXPECT_EQ((itk::SMSMFindLastInLine<false>(line.data(), begin, end, other)), lastFound);
              EXPECT_EQ(itk::SMSMLineHolds(line.data(), begin, end, value), firstFound < end);
              const std::size_t planted = (inside(first) ? 1 : 0) + (second != first && inside(second) ? 1 : 0);
              EXPECT_EQ(itk::SMSMLineHolds(line.data(), begin, end, other), end - begin > planted);
              checks += 6;
            }
          }
        }
      }
    }
  }
  std::cout << "line searches checked: " << checks << std::endl;
}
} // namespace

TEST(SMSMImageBuffer, LineSearchesFindThePlantedValues)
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
