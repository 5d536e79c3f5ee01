/*=========================================================================
 *
 *  StableMassSpringModels: the checked image input path (issue 17, classes 1, 2 and the image messages of 7)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Every damaged or misleading image file (itkSMSMBadImageFiles.h) is refused by itk::SMSMReadImage with one
// line that names the file, the input unchanged; good files still read exactly as written, in both NIfTI byte
// orders and in NRRD and MetaImage. The same files through every command: smsmImageInputCommandGTest.
#include "itkSMSMBadImageFiles.h"
#include "itkSMSMImageInputCheck.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>
#include <vector>

using namespace smsmimagetest;

TEST(SMSMImageInput, BadFilesAreRefusedWithTheirName)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-input");
  std::vector<BadFile>           files = BadImageFiles(folder);
  for (const BadFile & d : DicomFiles())
  {
    files.push_back(d);
  }
  for (const BadFile & bad : files)
  {
    const std::string file = folder.File(bad.name);
    WriteBytes(file, bad.bytes);
    const std::string message = MessageOf([&]() { itk::SMSMReadImage<ImageType>(file); });
    std::cout << bad.name << ": " << message << std::endl;
    EXPECT_NE(message.find("'" + file + "'"), std::string::npos) << bad.name << ": the message names no file";
    EXPECT_NE(message.find(bad.phrase), std::string::npos) << bad.name << ": no '" << bad.phrase << "'";
    EXPECT_EQ(message.find('\n'), std::string::npos) << bad.name << ": not one line";
    EXPECT_EQ(message.find("0x"), std::string::npos) << bad.name << ": a pointer address";
    EXPECT_EQ(ReadBytes(file), bad.bytes) << bad.name << ": the input changed";
  }
}

// Non-finite voxels (NaN, infinite, float64 or scaled values beyond float32's range) in every format are refused
// with their count, whatever pixel type the caller reads: NIfTI's reader would make NaN and infinity 0, the others
// hand them on to the metrics.
TEST(SMSMImageInput, NonFiniteVoxelsAreRefusedWithTheirCount)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-nonfinite");
  for (const BadFile & bad : NonFiniteImageFiles(folder))
  {
    const std::string file = folder.File(bad.name);
    WriteBytes(file, bad.bytes);
    const std::vector<std::pair<const char *, std::function<void()>>> readers = {
      { "float", [&] { itk::SMSMReadImage<ImageType>(file); } },
      { "double", [&] { itk::SMSMReadImage<itk::Image<double, 3>>(file); } },
      { "unsigned char", [&] { itk::SMSMReadImage<itk::Image<unsigned char, 3>>(file); } },
    };
    for (const auto & reader : readers)
    {
      const std::string message = MessageOf(reader.second);
      std::cout << bad.name << " as " << reader.first << ": " << message << std::endl;
      EXPECT_NE(message.find("'" + file + "'"), std::string::npos) << bad.name << " as " << reader.first;
      EXPECT_NE(message.find(bad.phrase + (bad.phrase == " 1 of its 4096 voxels" ? " is" : " are") + " not finite"),
                std::string::npos)
        << bad.name << " as " << reader.first << ": no '" << bad.phrase << "'";
      EXPECT_EQ(message.find('\n'), std::string::npos) << bad.name;
    }
    EXPECT_EQ(ReadBytes(file), bad.bytes) << bad.name << ": the input changed";
  }
  // The same files with finite values read, so the refusal is about the voxels alone: float32 NIfTI with the
  // largest float, int16 with a slope that stays within range.
  const Bytes good = GoodNifti(folder);
  WriteBytes(folder.File("largest.nii"),
             NiftiWith(good, 16, VoxelBytes<float>(ValuesWith(3, std::numeric_limits<float>::max()))));
  EXPECT_EQ(itk::SMSMReadImage<ImageType>(folder.File("largest.nii"))->GetBufferPointer()[5],
            std::numeric_limits<float>::max());
  WriteBytes(folder.File("scaled.nii"), NiftiWith(good, 4, VoxelBytes<std::int16_t>(ValuesWith(2, 3.0)), 1e38f));
  EXPECT_FLOAT_EQ(itk::SMSMReadImage<ImageType>(folder.File("scaled.nii"))->GetBufferPointer()[5], 3e38f);
}

TEST(SMSMImageInput, DamagedDicomInAFolderNamesTheFile)
{
  for (const BadFile & bad : DicomFiles())
  {
    itk::SMSMTest::TemporaryFolder folder("smsm-dicom-folder");
    const std::string              file = folder.File(bad.name);
    WriteBytes(file, bad.bytes);
    WriteBytes(folder.File("notes.txt"), "not an image\n");
    const std::string message = MessageOf([&]() { itk::SMSMReadImage<ImageType>(folder.Path()); });
    std::cout << bad.name << " in a folder: " << message << std::endl;
    EXPECT_NE(message.find("'" + folder.Path() + "'"), std::string::npos);
    EXPECT_NE(message.find(bad.name), std::string::npos) << "the damaged file is not named";
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

TEST(SMSMImageInput, DimensionQueryOfADamagedDicomFileThrows)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-dicom-dimension");
  const BadFile                  bad = DicomFiles().front();
  WriteBytes(folder.File(bad.name), bad.bytes);
  const std::string message = MessageOf([&]() { itk::SMSMReadImageDimension(folder.File(bad.name)); });
  EXPECT_NE(message.find(bad.name), std::string::npos);
}

TEST(SMSMImageInput, GoodFilesReadExactlyInBothByteOrders)
{
  itk::SMSMTest::TemporaryFolder                   folder("smsm-image-good");
  const auto                                       expected = MakeVolume();
  const Bytes                                      little = GoodNifti(folder);
  const std::vector<std::pair<std::string, Bytes>> files = {
    { "little.nii", little },
    { "little.nii.gz", Gzip(little, folder.File("scratch.gz")) },
    { "big.nii", BigEndian(little) },
    { "big.nii.gz", Gzip(BigEndian(little), folder.File("scratch.gz")) },
  };
  for (const auto & f : files)
  {
    WriteBytes(folder.File(f.first), f.second);
  }
  itk::SMSMWriteImage(expected.GetPointer(), folder.File("written.nrrd"));
  itk::SMSMWriteImage(expected.GetPointer(), folder.File("written.mha"), false);
  itk::SMSMWriteImage(expected.GetPointer(), folder.File("written-compressed.mha"), true);
  for (const std::string name : { "little.nii",
                                  "little.nii.gz",
                                  "big.nii",
                                  "big.nii.gz",
                                  "written.nrrd",
                                  "written.mha",
                                  "written-compressed.mha" })
  {
    const auto image = itk::SMSMReadImage<ImageType>(folder.File(name));
    ASSERT_EQ(image->GetLargestPossibleRegion(), expected->GetLargestPossibleRegion()) << name;
    for (unsigned int i = 0; i < 3; ++i)
    {
      EXPECT_NEAR(image->GetSpacing()[i], expected->GetSpacing()[i], 1e-6) << name;
      EXPECT_NEAR(image->GetOrigin()[i], expected->GetOrigin()[i], 1e-5) << name;
    }
    EXPECT_EQ(image->GetDirection(), expected->GetDirection()) << name;
    EXPECT_EQ(std::memcmp(image->GetBufferPointer(),
                          expected->GetBufferPointer(),
                          expected->GetLargestPossibleRegion().GetNumberOfPixels() * sizeof(float)),
              0)
      << name << ": voxels differ";
  }
  // The parser sees both byte orders as the same header.
  const auto  a = itk::SMSMParseNiftiHeader(little.data(), little.size(), "little.nii");
  const Bytes big = BigEndian(little);
  const auto  b = itk::SMSMParseNiftiHeader(big.data(), big.size(), "big.nii");
  EXPECT_FALSE(a.byteSwapped);
  EXPECT_TRUE(b.byteSwapped);
  for (int i = 0; i < 8; ++i)
  {
    EXPECT_EQ(a.dim[i], b.dim[i]);
    EXPECT_EQ(a.pixdim[i], b.pixdim[i]);
  }
  EXPECT_EQ(a.datatype, 16);
  EXPECT_EQ(a.voxOffset, b.voxOffset);
}

// With a data check asked for, SMSMCheckNiftiFile checks a gzip file's header only and hands back the check of
// its stream, which SMSMReadImage runs beside ITK's decompression: a cut stream is refused by that check, a whole
// one passes it, and a plain file is measured at once (no check is handed back).
TEST(SMSMImageInput, GzipStreamCheckIsHandedBackToRunBesideTheRead)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-deferred");
  const Bytes                    good = GoodNifti(folder);
  const Bytes                    gz = Gzip(good, folder.File("scratch.gz"));
  WriteBytes(folder.File("whole.nii.gz"), gz);
  WriteBytes(folder.File("cut.nii.gz"), Bytes(gz.begin(), gz.begin() + static_cast<std::ptrdiff_t>(gz.size() / 2)));
  WriteBytes(folder.File("plain.nii"), good);
  WriteBytes(folder.File("short.nii"), Bytes(good.begin(), good.end() - 10));

  std::function<void()> check = [] {};
  itk::SMSMCheckNiftiFile(folder.File("plain.nii"), 3, &check);
  EXPECT_FALSE(check);
  EXPECT_NE(MessageOf([&] { itk::SMSMCheckNiftiFile(folder.File("short.nii"), 3, &check); }).find("truncated"),
            std::string::npos);
  itk::SMSMCheckNiftiFile(folder.File("whole.nii.gz"), 3, &check);
  ASSERT_TRUE(check);
  EXPECT_NO_THROW(check());
  itk::SMSMCheckNiftiFile(folder.File("cut.nii.gz"), 3, &check); // the header alone is fine
  ASSERT_TRUE(check);
  EXPECT_NE(MessageOf(check).find("cut short"), std::string::npos);
  // Through the reader the cut stream is refused with the check's message, not read with zeros.
  EXPECT_NE(MessageOf([&] { itk::SMSMReadImage<ImageType>(folder.File("cut.nii.gz")); }).find("cut short"),
            std::string::npos);
}

TEST(SMSMImageInput, NiftiTwoHeadersAreParsed)
{
  // A NIfTI-2 header (540 bytes, 64-bit fields) of a 16x16x0 float image: parsed, then refused for dim[3] = 0.
  Bytes header(544, '\0');
  Put<std::int32_t>(header, 0, 540);
  std::memcpy(&header[4], "n+2\0\r\n\032\n", 8);
  Put<std::int16_t>(header, 12, 16);
  Put<std::int16_t>(header, 14, 32);
  const std::int64_t dim[8] = { 3, 16, 16, 0, 1, 1, 1, 1 };
  const double       pixdim[8] = { 1, 1, 1, 1, 1, 1, 1, 1 };
  std::memcpy(&header[16], dim, sizeof(dim));
  std::memcpy(&header[104], pixdim, sizeof(pixdim));
  Put<std::int64_t>(header, 168, 544);
  auto parsed = itk::SMSMParseNiftiHeader(header.data(), header.size(), "two.nii");
  EXPECT_EQ(parsed.version, 2);
  EXPECT_EQ(parsed.dim[2], 16);
  const std::string message = MessageOf([&]() { itk::SMSMCheckNiftiHeader(parsed, "two.nii"); });
  EXPECT_NE(message.find("dim[3] = 0"), std::string::npos) << message;
  Put<std::int64_t>(header, 40, 16);
  parsed = itk::SMSMParseNiftiHeader(header.data(), header.size(), "two.nii");
  EXPECT_NO_THROW(itk::SMSMCheckNiftiHeader(parsed, "two.nii"));
  EXPECT_EQ(parsed.dataBytes, 16u * 16u * 16u * 4u);
  EXPECT_EQ(parsed.dataOffset, 544u);
}

TEST(SMSMImageInput, LibraryMessagesAreCleaned)
{
  const std::string raw = "/usr/include/ITK-5.2/itkImageFileReader.hxx:123:\nitk::ERROR: NrrdImageIO(0x55d0c2a1b2c0): "
                          "ReadImageInformation: Error reading x.nrrd:\n[nrrd] nrrdLoad: trouble reading \"x.nrrd\"\n"
                          "[nrrd] _nrrdReadNrrdParse_type: couldn't parse type \"flot\"\n";
  const std::string clean = itk::SMSMCleanLibraryMessage(raw);
  std::cout << clean << std::endl;
  EXPECT_EQ(clean.find("0x"), std::string::npos);
  EXPECT_EQ(clean.find('\n'), std::string::npos);
  EXPECT_EQ(clean.find("hxx"), std::string::npos);
  EXPECT_NE(clean.find("couldn't parse type"), std::string::npos);
}
