/*=========================================================================
 *
 *  StableMassSpringModels: the checked image input path (issue 17, classes 1, 2 and the image messages of 7)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Every damaged or misleading image file is refused by itk::SMSMReadImage with one line that names the file,
// by the library and by every smsm command that reads an image (exit 1, one line on stderr, the input file
// unchanged); good files still read exactly as written, in both NIfTI byte orders.
#include "itkSMSMImageIO.h"
#include "itkSMSMImageInputCheck.h"
#include "itkSMSMTestUtilities.h"

#include "itkImageRegionIteratorWithIndex.h"
#include "itk_zlib.h"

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

namespace
{
using ImageType = itk::Image<float, 3>;
using Bytes = std::string;

ImageType::Pointer
MakeVolume(unsigned int n = 16)
{
  auto image = ImageType::New();
  image->SetRegions(ImageType::SizeType{ { n, n, n } });
  ImageType::SpacingType spacing;
  spacing[0] = 2.0;
  spacing[1] = 1.5;
  spacing[2] = 3.0;
  image->SetSpacing(spacing);
  ImageType::PointType origin;
  origin[0] = -10.0;
  origin[1] = 4.5;
  origin[2] = 7.25;
  image->SetOrigin(origin);
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto & i = it.GetIndex();
    const double d = std::hypot(std::hypot(i[0] - 7.5, i[1] - 7.5), i[2] - 7.5);
    it.Set(d < 5.0 ? 1.0f : 0.0f);
  }
  return image;
}

Bytes
ReadBytes(const std::string & file)
{
  return itk::SMSMTest::ReadTextFile(file);
}

void
WriteBytes(const std::string & file, const Bytes & bytes)
{
  std::ofstream out(file, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

Bytes
Gzip(const Bytes & bytes, const std::string & scratch)
{
  gzFile file = gzopen(scratch.c_str(), "wb");
  gzwrite(file, bytes.data(), static_cast<unsigned int>(bytes.size()));
  gzclose(file);
  Bytes out = ReadBytes(scratch);
  std::remove(scratch.c_str());
  return out;
}

/** A good uncompressed NIfTI-1 file of MakeVolume(), written by ITK (little-endian, vox_offset 352). */
Bytes
GoodNifti(const itk::SMSMTest::TemporaryFolder & folder)
{
  const std::string file = folder.File("written.nii");
  itk::SMSMWriteImage(MakeVolume().GetPointer(), file, false);
  Bytes bytes = ReadBytes(file);
  std::remove(file.c_str());
  return bytes;
}

template <typename T>
void
Put(Bytes & bytes, std::size_t offset, T value)
{
  std::memcpy(&bytes[offset], &value, sizeof(T));
}

void
SwapAt(Bytes & bytes, std::size_t offset, std::size_t size)
{
  std::reverse(bytes.begin() + static_cast<std::ptrdiff_t>(offset),
               bytes.begin() + static_cast<std::ptrdiff_t>(offset + size));
}

/** The same NIfTI-1 file in big-endian byte order: every numeric header field and every voxel swapped. */
Bytes
BigEndian(Bytes bytes)
{
  SwapAt(bytes, 0, 4);   // sizeof_hdr
  SwapAt(bytes, 32, 4);  // extents
  SwapAt(bytes, 36, 2);  // session_error
  for (std::size_t o = 40; o < 56; o += 2)
  {
    SwapAt(bytes, o, 2); // dim
  }
  for (std::size_t o = 56; o < 68; o += 4)
  {
    SwapAt(bytes, o, 4); // intent_p1..3
  }
  for (std::size_t o = 68; o < 76; o += 2)
  {
    SwapAt(bytes, o, 2); // intent_code, datatype, bitpix, slice_start
  }
  for (std::size_t o = 76; o < 120; o += 4)
  {
    SwapAt(bytes, o, 4); // pixdim, vox_offset, scl_slope, scl_inter
  }
  SwapAt(bytes, 120, 2); // slice_end
  for (std::size_t o = 124; o < 148; o += 4)
  {
    SwapAt(bytes, o, 4); // cal_max .. glmin
  }
  SwapAt(bytes, 252, 2); // qform_code
  SwapAt(bytes, 254, 2); // sform_code
  for (std::size_t o = 256; o < 328; o += 4)
  {
    SwapAt(bytes, o, 4); // quatern, qoffset, srow
  }
  for (std::size_t o = 352; o + 4 <= bytes.size(); o += 4)
  {
    SwapAt(bytes, o, 4); // float voxels
  }
  return bytes;
}

/** The message of the exception `run` throws (fails the test when it throws none). */
std::string
MessageOf(const std::function<void()> & run)
{
  try
  {
    run();
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  ADD_FAILURE() << "no exception";
  return std::string();
}

struct BadFile
{
  std::string name;   // file name, its extension chooses the format
  Bytes       bytes;  // contents
  std::string phrase; // a key phrase of the expected message
};

// DICOM files that GDCM's assertions abort on (issue 17, class 1), and variants.
Bytes
DicomPreamble()
{
  return Bytes(128, '\0') + "DICM";
}

Bytes
Element(std::uint16_t group, std::uint16_t element, const char * vr, std::uint16_t length, const Bytes & value)
{
  Bytes e(8, '\0');
  Put(e, 0, group);
  Put(e, 2, element);
  e[4] = vr[0];
  e[5] = vr[1];
  Put(e, 6, length);
  return e + value;
}

std::vector<BadFile>
DicomFiles()
{
  const Bytes syntax = Bytes("1.2.840.10008.1.2.1") + '\0';
  Bytes       groupLength = Element(0x0002, 0x0000, "UL", 4, Bytes("\xc8\x00\x00\x00", 4)); // 200 bytes follow
  return {
    // 128 zero bytes, DICM, a bare (0002,0010) UI element: the example of the issue.
    { "bare-transfer-syntax.dcm", DicomPreamble() + Element(0x0002, 0x0010, "UI", 20, syntax), "malformed" },
    // A meta group whose length says 200 bytes, cut after 14.
    { "truncated-meta.dcm",
      DicomPreamble() + groupLength + Element(0x0002, 0x0001, "OB", 0, Bytes("\0\0\0\0\0\x01", 6)),
      "malformed" },
    // A value representation that does not exist.
    { "bad-vr.dcm", DicomPreamble() + groupLength + Element(0x0002, 0x0010, "ZZ", 20, syntax), "malformed" },
    // An element whose length runs far past the end of the file.
    { "length-past-end.dcm", DicomPreamble() + Element(0x0002, 0x0010, "UI", 0x4000, syntax), "malformed" },
  };
}

/** Every bad file of classes 2 and 7, built from a good ITK-written NIfTI file (and a few other formats). */
std::vector<BadFile>
BadImageFiles(const itk::SMSMTest::TemporaryFolder & folder)
{
  const Bytes          good = GoodNifti(folder);
  const Bytes          goodGz = Gzip(good, folder.File("scratch.gz"));
  std::vector<BadFile> files;
  auto                 patched = [&](const std::string & name, const std::function<void(Bytes &)> & patch,
                     const std::string & phrase, bool gz = false) {
    Bytes b = good;
    patch(b);
    files.push_back({ name, gz ? Gzip(b, folder.File("scratch.gz")) : b, phrase });
  };
  // Shorter than the header says: .nii at several cut points, .nii.gz cut inside the stream and at its end,
  // a damaged CRC, vox_offset past the end.
  files.push_back({ "cut-half.nii", good.substr(0, good.size() / 2), "truncated" });
  files.push_back({ "cut-last-byte.nii", good.substr(0, good.size() - 1), "truncated" });
  files.push_back({ "cut-in-header.nii", good.substr(0, 200), "cut short" });
  files.push_back({ "cut-after-header.nii", good.substr(0, 352), "beyond the end" });
  files.push_back({ "cut-half.nii.gz", goodGz.substr(0, goodGz.size() / 2), "cut short" });
  files.push_back({ "cut-trailer.nii.gz", goodGz.substr(0, goodGz.size() - 4), "cut short" });
  files.push_back({ "cut-in-header.nii.gz", goodGz.substr(0, 40), "cut short" });
  {
    Bytes b = goodGz;
    b[b.size() - 6] = static_cast<char>(b[b.size() - 6] ^ 0x5a); // the CRC
    files.push_back({ "bad-crc.nii.gz", b, "damaged" });
  }
  patched("short-data.nii.gz", [](Bytes & b) { b.resize(b.size() - 1000); }, "truncated", true);
  patched("vox-offset-past-end.nii", [](Bytes & b) { Put<float>(b, 108, 1.0e6f); }, "vox_offset");
  patched("vox-offset-past-end.nii.gz", [](Bytes & b) { Put<float>(b, 108, 40000.0f); }, "vox_offset", true);
  // Dimensions: dim[3] = 0, a negative size, dim[0] = 2 and out of range, a time series, a vector image.
  patched("dim3-zero.nii", [](Bytes & b) { Put<std::int16_t>(b, 46, 0); }, "dim[3] = 0");
  patched("dim2-negative.nii.gz", [](Bytes & b) { Put<std::int16_t>(b, 44, -16); }, "dim[2] = -16", true);
  patched("dim0-two.nii", [](Bytes & b) { Put<std::int16_t>(b, 40, 2); }, "2 dimensions");
  patched("dim0-eight.nii", [](Bytes & b) { Put<std::int16_t>(b, 40, 8); }, "dim[0] = 8");
  patched("dim0-zero.nii", [](Bytes & b) { Put<std::int16_t>(b, 40, 0); }, "dim[0] = 0");
  patched(
    "time-series.nii",
    [](Bytes & b) {
      Put<std::int16_t>(b, 40, 4);
      Put<std::int16_t>(b, 48, 2);
    },
    "4 dimensions");
  // Pixels that are not real scalars: complex64, complex128, RGB24, RGBA32, a bitpix that does not match.
  patched(
    "complex64.nii",
    [](Bytes & b) {
      Put<std::int16_t>(b, 70, 32);
      Put<std::int16_t>(b, 72, 64);
    },
    "complex64");
  patched(
    "complex128.nii.gz",
    [](Bytes & b) {
      Put<std::int16_t>(b, 70, 1792);
      Put<std::int16_t>(b, 72, 128);
    },
    "complex128",
    true);
  patched(
    "rgb24.nii",
    [](Bytes & b) {
      Put<std::int16_t>(b, 70, 128);
      Put<std::int16_t>(b, 72, 24);
    },
    "RGB24");
  patched(
    "rgba32.nii",
    [](Bytes & b) {
      Put<std::int16_t>(b, 70, 2304);
      Put<std::int16_t>(b, 72, 32);
    },
    "RGBA32");
  patched("bitpix-mismatch.nii", [](Bytes & b) { Put<std::int16_t>(b, 72, 8); }, "bitpix");
  // Spacing 0, NaN, negative, infinite.
  patched("spacing-zero.nii", [](Bytes & b) { Put<float>(b, 80, 0.0f); }, "spacing");
  patched(
    "spacing-nan.nii.gz", [](Bytes & b) { Put<float>(b, 84, std::numeric_limits<float>::quiet_NaN()); }, "spacing",
    true);
  patched("spacing-negative.nii", [](Bytes & b) { Put<float>(b, 88, -3.0f); }, "spacing");
  patched("spacing-infinite.nii", [](Bytes & b) { Put<float>(b, 80, std::numeric_limits<float>::infinity()); },
          "spacing");
  // Orientation: NaN in the sform and the qform, a sheared sform alone.
  patched(
    "sform-nan.nii",
    [](Bytes & b) {
      Put<std::int16_t>(b, 254, 1);
      Put<float>(b, 284, std::numeric_limits<float>::quiet_NaN());
    },
    "sform");
  patched(
    "qform-nan.nii", [](Bytes & b) { Put<float>(b, 268, std::numeric_limits<float>::quiet_NaN()); }, "qform");
  patched(
    "sform-sheared.nii",
    [](Bytes & b) {
      Put<std::int16_t>(b, 252, 0);
      Put<std::int16_t>(b, 254, 1);
      const float srow[12] = { 2, 1, 0, 0, 0, 1.5f, 0, 0, 0, 0, 3, 0 };
      std::memcpy(&b[280], srow, sizeof(srow));
    },
    "orthogonal");
  patched("not-nifti.nii", [](Bytes & b) { Put<std::int32_t>(b, 0, 1234); }, "not a NIfTI");
  // Other formats: a NRRD with a bad header, a NaN NRRD spacing, a cut NRRD, a short and a sheared MetaImage,
  // a vector MetaImage, a zero MetaImage spacing, HDF5-looking garbage.
  const std::string voxels(16 * 16 * 16 * 4, '\x01');
  const std::string nrrd =
    "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nspacings: 1 1 1\nendian: little\nencoding: raw\n\n";
  files.push_back({ "bad-header.nrrd", "NRRD0004\ntype: flot\ndimension: 3\nsizes: 16 16 x\n\n" + voxels, "header" });
  files.push_back({ "nan-spacing.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nspacings: nan 1 1\n"
                                        "endian: little\nencoding: raw\n\n" +
                                          voxels,
                    "spacing" });
  files.push_back({ "cut.nrrd", nrrd + voxels.substr(0, 5000), "voxels cannot be read" });
  const std::string mha = "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_FLOAT\n"
                          "ElementSpacing = 1 1 1\n";
  files.push_back({ "cut.mha", mha + "ElementDataFile = LOCAL\n" + voxels.substr(0, 5000), "truncated" });
  files.push_back({ "sheared.mha", mha + "TransformMatrix = 1 0.5 0 0 1 0 0 0 1\nElementDataFile = LOCAL\n" + voxels,
                    "orthonormal" });
  files.push_back({ "vector.mha", mha + "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n" + voxels + voxels + voxels,
                    "not real scalars" });
  files.push_back(
    { "zero-spacing.mha",
      "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_FLOAT\nElementSpacing = 0 1 1\n"
      "ElementDataFile = LOCAL\n" +
        voxels,
      "spacing" });
  files.push_back({ "garbage.h5", Bytes("\x89HDF\r\n\x1a\n", 8) + Bytes(3000, '\x17'), "garbage.h5" });
  files.push_back({ "garbage.hdf5", Bytes(3000, '\x42'), "garbage.hdf5" });
  return files;
}
} // namespace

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
  itk::SMSMTest::TemporaryFolder folder("smsm-image-good");
  const auto                     expected = MakeVolume();
  const Bytes                    little = GoodNifti(folder);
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
  for (const std::string name :
       { "little.nii", "little.nii.gz", "big.nii", "big.nii.gz", "written.nrrd", "written.mha", "written-compressed.mha" })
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
  const auto a = itk::SMSMParseNiftiHeader(little.data(), little.size(), "little.nii");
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

// The same files through the command line: exit 1, one line on stderr naming the file, nothing on stdout
// beyond what the command prints before reading, the input unchanged, no output file.
namespace
{
struct CliResult
{
  int         exitCode = -1;
  std::string err;
};

CliResult
RunSmsm(const std::string & arguments, const itk::SMSMTest::TemporaryFolder & folder)
{
  const std::string errFile = folder.File("stderr.txt");
  const int status = std::system((std::string(SMSM_EXECUTABLE) + " " + arguments + " > /dev/null 2> '" + errFile + "'").c_str());
  CliResult result;
  if (status != -1 && WIFEXITED(status))
  {
    result.exitCode = WEXITSTATUS(status);
  }
  result.err = ReadBytes(errFile);
  std::remove(errFile.c_str());
  return result;
}
} // namespace

TEST(SMSMImageInputCommandLine, EveryImageReadingCommandRefusesBadFiles)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-cli");
  const std::string              goodFile = folder.File("good.nii.gz");
  itk::SMSMWriteImage(MakeVolume().GetPointer(), goodFile);
  const std::string model = folder.File("model.vtp");
  ASSERT_EQ(RunSmsm("generate '" + goodFile + "' -o '" + model + "'", folder).exitCode, 0);

  std::vector<BadFile> all = BadImageFiles(folder);
  // Two variants of each class in every command (the library test above has them all).
  const std::vector<std::string> chosen = { "cut-half.nii",      "cut-half.nii.gz", "vox-offset-past-end.nii",
                                            "dim3-zero.nii",     "dim0-two.nii",    "complex64.nii",
                                            "rgb24.nii",         "spacing-zero.nii", "spacing-nan.nii.gz",
                                            "spacing-negative.nii", "sform-nan.nii", "sform-sheared.nii",
                                            "bad-header.nrrd",   "garbage.h5",      "cut.mha" };
  std::vector<BadFile> files;
  for (const BadFile & f : all)
  {
    if (std::find(chosen.begin(), chosen.end(), f.name) != chosen.end())
    {
      files.push_back(f);
    }
  }
  for (const BadFile & d : DicomFiles())
  {
    files.push_back(d);
  }
  const std::string out = folder.File("out");
  const std::vector<std::string> commands = {
    "evaluate BAD '" + goodFile + "'",
    "evaluate '" + goodFile + "' BAD",
    "mark-regions BAD -o '" + out + ".nii.gz'",
    "generate BAD -o '" + out + ".vtp'",
    "generate '" + goodFile + "' --image BAD -o '" + out + ".vtp'",
    "segment '" + model + "' BAD -o '" + out + ".nii.gz'",
    "render-slices BAD -o '" + out + ".png'",
  };
  for (const BadFile & bad : files)
  {
    const bool        dicom = bad.name.size() > 4 && bad.name.compare(bad.name.size() - 4, 4, ".dcm") == 0;
    const std::string file = folder.File(bad.name);
    WriteBytes(file, bad.bytes);
    std::vector<std::string> inputs = { file };
    std::string              dicomFolder;
    if (dicom)
    {
      dicomFolder = folder.File(bad.name + ".d");
      itksys::SystemTools::MakeDirectory(dicomFolder);
      WriteBytes(dicomFolder + "/" + bad.name, bad.bytes);
      inputs.push_back(dicomFolder);
    }
    for (const std::string & input : inputs)
    {
      for (std::string command : commands)
      {
        command.replace(command.find("BAD"), 3, "'" + input + "'");
        const CliResult r = RunSmsm(command, folder);
        std::cout << "smsm " << command.substr(0, command.find(' ')) << " " << bad.name << ": " << r.err;
        EXPECT_EQ(r.exitCode, 1) << command;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << command << "\n" << r.err;
        EXPECT_NE(r.err.find(input), std::string::npos) << command;
        for (const char * ext : { ".nii.gz", ".vtp", ".png" })
        {
          EXPECT_FALSE(itksys::SystemTools::FileExists(out + ext)) << command << " left " << out << ext;
        }
      }
      EXPECT_EQ(ReadBytes(file), bad.bytes) << bad.name << ": the input changed";
    }
  }
}
