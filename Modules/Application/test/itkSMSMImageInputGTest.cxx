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
#include <sys/stat.h>
#include <unistd.h>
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
  const std::string clean = itk::SMSMOneLineMessage(raw);
  std::cout << clean << std::endl;
  EXPECT_EQ(clean.find("0x"), std::string::npos);
  EXPECT_EQ(clean.find('\n'), std::string::npos);
  EXPECT_EQ(clean.find("hxx"), std::string::npos);
  EXPECT_NE(clean.find("couldn't parse type"), std::string::npos);
}

namespace
{
/** A zlib stream of `bytes` (MetaImage's compression). */
Bytes
Zlib(const Bytes & bytes)
{
  Bytes  packed(compressBound(static_cast<uLong>(bytes.size())), '\0');
  uLongf length = static_cast<uLongf>(packed.size());
  compress2(reinterpret_cast<Bytef *>(&packed[0]),
            &length,
            reinterpret_cast<const Bytef *>(bytes.data()),
            static_cast<uLong>(bytes.size()),
            6);
  packed.resize(length);
  return packed;
}

/** A header file and the files beside it, with a key phrase of the message that refuses the header. */
struct BadSet
{
  std::string                                header;
  Bytes                                      bytes;
  std::vector<std::pair<std::string, Bytes>> companions;
  std::string                                phrase;
};
} // namespace

// Voxel data of the wrong length in every storage of NRRD and MetaImage (ITK read the missing part as zeros or a
// constant and ignored extra data), absurd headers (NDims = 1000000 made ITK's reader spin), and what cannot be
// checked: each refused with the header's name and one line.
TEST(SMSMImageInput, TruncatedAndAbsurdTextHeadersAreRefused)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-truncated");
  const Bytes                    raw = VoxelBytes<float>(ValuesWith(0, 0.0));
  const Bytes                    gz = Gzip(raw, folder.File("scratch.gz"));
  const Bytes                    z = Zlib(raw);
  const std::string              mha = "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_FLOAT\n"
                                       "ElementSpacing = 1 1 1\n";
  const std::string nrrd = "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nspacings: 1 1 1\nendian: little\n";
  const Bytes       slice = raw.substr(0, 16 * 16 * 4);
  std::string       list15;
  std::vector<std::pair<std::string, Bytes>> slices;
  for (int k = 0; k < 15; ++k)
  {
    slices.push_back(
      { "slice" + std::to_string(k) + ".raw", raw.substr(static_cast<std::size_t>(k) * slice.size(), slice.size()) });
    list15 += "slice" + std::to_string(k) + ".raw\n";
  }
  const std::vector<BadSet> sets = {
    { "compressed-cut.mha",
      mha + "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) + "\nElementDataFile = LOCAL\n" +
        z.substr(0, z.size() / 2),
      {},
      "cut short" },
    { "compressed-cut.mhd",
      mha + "CompressedData = True\nElementDataFile = compressed-cut.zraw\n",
      { { "compressed-cut.zraw", z.substr(0, z.size() / 2) } },
      "cut short" },
    { "compressed-short.mha",
      mha + "CompressedData = True\nElementDataFile = LOCAL\n" + Zlib(raw.substr(0, raw.size() - 64)),
      {},
      "truncated" },
    { "list-too-few.mhd", mha + "ElementDataFile = LIST\n" + list15, slices, "names 15 slice files" },
    { "pattern-missing.mhd",
      mha + "ElementDataFile = slice%d.raw 0 15 1\n",
      slices,
      "slice15.raw' (MetaImage ElementDataFile) does not exist" },
    { "header-size-minus-one.mhd",
      mha + "HeaderSize = -1\nElementDataFile = short.raw\n",
      { { "short.raw", raw.substr(0, 1000) } },
      "truncated" },
    { "longer.mha", mha + "ElementDataFile = LOCAL\n" + raw + "extra", {}, "more voxel data" },
    { "longer.mhd", mha + "ElementDataFile = longer.raw\n", { { "longer.raw", raw + raw } }, "more voxel data" },
    { "ndims-million.mha", "ObjectType = Image\nNDims = 1000000\nElementDataFile = LOCAL\n" + raw, {}, "NDims" },
    { "dimsize-absurd.mha",
      "ObjectType = Image\nNDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_FLOAT\n"
      "CompressedData = True\nElementDataFile = LOCAL\n" +
        z,
      {},
      "2^32" },
    { "detached-short.nhdr",
      nrrd + "encoding: raw\ndata file: short.raw\n\n",
      { { "short.raw", raw.substr(0, 9000) } },
      "truncated" },
    { "detached-longer.nhdr",
      nrrd + "encoding: raw\ndata file: ./long.raw\n\n",
      { { "long.raw", raw + "x" } },
      "more voxel data" },
    { "gzip-cut.nrrd", nrrd + "encoding: gzip\n\n" + gz.substr(0, gz.size() / 2), {}, "cut short" },
    { "gzip-detached-cut.nhdr",
      nrrd + "encoding: gzip\ndata file: cut.raw.gz\n\n",
      { { "cut.raw.gz", gz.substr(0, gz.size() - 8) } },
      "cut short" },
    { "gzip-short.nrrd",
      nrrd + "encoding: gzip\n\n" + Gzip(raw.substr(0, 4000), folder.File("s.gz")),
      {},
      "truncated" },
    { "text-short.nrrd", nrrd + "encoding: ascii\n\n0 1 0 1 1\n", {}, "truncated" },
    { "hex-short.nrrd", nrrd + "encoding: hex\n\n00ff00ff\n", {}, "truncated" },
    { "list-too-few.nhdr",
      nrrd + "encoding: raw\ndata file: LIST\n" + list15,
      slices,
      "names 15 files, but its sizes need 16" },
    { "bzip2.nrrd", nrrd + "encoding: bzip2\n\nBZh9", {}, "cannot be checked" },
    { "dimension-million.nrrd", "NRRD0004\ntype: float\ndimension: 1000000\nencoding: raw\n\n" + raw, {}, "dimension" },
    { "sizes-absurd.nrrd",
      "NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\nencoding: gzip\n\n" + gz,
      {},
      "2^32" },
  };
  for (const BadSet & bad : sets)
  {
    itk::SMSMTest::TemporaryFolder own("smsm-image-truncated-set");
    for (const auto & c : bad.companions)
    {
      WriteBytes(own.File(c.first), c.second);
    }
    const std::string file = own.File(bad.header);
    WriteBytes(file, bad.bytes);
    const std::string message = MessageOf([&] { itk::SMSMReadImage<ImageType>(file); });
    std::cout << bad.header << ": " << message << std::endl;
    if (bad.phrase == "NDims" || bad.phrase == "dimension")
    {
      EXPECT_NE(MessageOf([&] { itk::SMSMReadImageDimension(file); }).find(bad.phrase), std::string::npos);
    }
    EXPECT_NE(message.find("'" + file + "'"), std::string::npos) << bad.header;
    EXPECT_NE(message.find(bad.phrase), std::string::npos) << bad.header << ": no '" << bad.phrase << "'";
    EXPECT_EQ(message.find('\n'), std::string::npos) << bad.header;
    EXPECT_EQ(ReadBytes(file), bad.bytes) << bad.header;
  }
  // The same storages, complete, read voxel for voxel.
  const Bytes               values = VoxelBytes<float>(ValuesWith(0, 0.0));
  std::string               list16 = list15 + "slice15.raw\n";
  const std::vector<BadSet> good = {
    { "compressed.mha",
      mha + "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) + "\nElementDataFile = LOCAL\n" +
        z,
      {},
      "" },
    { "list.mhd", mha + "ElementDataFile = LIST\n" + list16, slices, "" },
    { "pattern.mhd", mha + "ElementDataFile = slice%d.raw 0 15 1\n", slices, "" },
    { "header-size-minus-one.mhd",
      mha + "HeaderSize = -1\nElementDataFile = long.raw\n",
      { { "long.raw", "a preamble" + raw } },
      "" },
    { "detached.nhdr", nrrd + "encoding: raw\ndata file: data.raw\n\n", { { "data.raw", raw } }, "" },
    { "gzip.nrrd", nrrd + "encoding: gzip\n\n" + gz, {}, "" },
    { "list.nhdr", nrrd + "encoding: raw\ndata file: LIST\n" + list16, slices, "" },
  };
  for (const BadSet & set : good)
  {
    itk::SMSMTest::TemporaryFolder own("smsm-image-complete-set");
    auto                           companions = set.companions;
    if (set.header == "list.mhd" || set.header == "pattern.mhd" || set.header == "list.nhdr")
    {
      companions.push_back({ "slice15.raw", raw.substr(15 * slice.size()) });
    }
    for (const auto & c : companions)
    {
      WriteBytes(own.File(c.first), c.second);
    }
    WriteBytes(own.File(set.header), set.bytes);
    ImageType::Pointer image;
    EXPECT_NO_THROW(image = itk::SMSMReadImage<ImageType>(own.File(set.header))) << set.header;
    ASSERT_TRUE(image.IsNotNull()) << set.header;
    EXPECT_EQ(std::memcmp(image->GetBufferPointer(), values.data(), values.size()), 0) << set.header;
  }
}

// Paths that are not regular files (a FIFO would block the read, a device never end) and voxel files outside
// the header's folder (a header could make any file's bytes come back as voxels) are refused; the environment
// variable SMSM_DATA_FILE_FOLDERS allows a folder.
TEST(SMSMImageInput, FifosDevicesAndForeignDataFilesAreRefused)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-fifo");
  itk::SMSMTest::TemporaryFolder elsewhere("smsm-image-elsewhere");
  const Bytes                    raw = VoxelBytes<float>(ValuesWith(0, 0.0));
  const std::string              nrrd = "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nspacings: 1 1 1\n"
                                        "endian: little\nencoding: raw\n";
  const std::string              mha = "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_FLOAT\n"
                                       "ElementSpacing = 1 1 1\n";
  ASSERT_EQ(::mkfifo(folder.File("fifo.nii").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(folder.File("fifo.raw").c_str(), 0600), 0);
  ASSERT_EQ(::symlink("/dev/zero", folder.File("zero.nii").c_str()), 0);
  ASSERT_EQ(::symlink("/dev/zero", folder.File("zero.raw").c_str()), 0);
  WriteBytes(elsewhere.File("secret.raw"), raw);
  ASSERT_EQ(::symlink(elsewhere.File("secret.raw").c_str(), folder.File("link.raw").c_str()), 0);
  itksys::SystemTools::MakeDirectory(folder.File("sub"));
  WriteBytes(folder.File("sub/below.raw"), raw);
  const std::vector<std::pair<std::string, std::string>> headers = {
    { "fifo-data.nhdr", nrrd + "data file: fifo.raw\n\n" },
    { "fifo-data.mhd", mha + "ElementDataFile = fifo.raw\n" },
    { "device-data.nhdr", nrrd + "data file: zero.raw\n\n" },
    { "device-data.mhd", mha + "ElementDataFile = /dev/zero\n" },
    { "absolute-outside.nhdr", nrrd + "data file: " + elsewhere.File("secret.raw") + "\n\n" },
    { "relative-outside.mhd",
      mha + "ElementDataFile = ../" + itksys::SystemTools::GetFilenameName(elsewhere.Path()) + "/secret.raw\n" },
    { "link-outside.nhdr", nrrd + "data file: link.raw\n\n" },
    { "system-file.nhdr", nrrd + "data file: /etc/passwd\n\n" },
    { "img-fifo.hdr", "" },
  };
  for (const auto & h : headers)
  {
    if (!h.second.empty())
    {
      WriteBytes(folder.File(h.first), h.second);
    }
  }
  // An Analyze/NIfTI pair whose .img is a FIFO.
  {
    Bytes pair = GoodNifti(folder).substr(0, 348);
    std::memcpy(&pair[344], "ni1\0", 4);
    WriteBytes(folder.File("img-fifo.hdr"), pair);
    ASSERT_EQ(::mkfifo(folder.File("img-fifo.img").c_str(), 0600), 0);
  }
  const std::vector<std::pair<std::string, std::string>> refused = {
    { folder.File("fifo.nii"), "not a regular file" },
    { folder.File("zero.nii"), "not a regular file" },
    { "/dev/zero", "not a regular file" },
    { folder.File("fifo-data.nhdr"), "not a regular file" },
    { folder.File("fifo-data.mhd"), "not a regular file" },
    { folder.File("device-data.nhdr"), "not a regular file" },
    { folder.File("device-data.mhd"), "not a regular file" },
    { folder.File("absolute-outside.nhdr"), "outside the header's folder" },
    { folder.File("relative-outside.mhd"), "outside the header's folder" },
    { folder.File("link-outside.nhdr"), "outside the header's folder" },
    { folder.File("system-file.nhdr"), "outside the header's folder" },
    { folder.File("img-fifo.hdr"), "not a regular file" },
  };
  for (const auto & r : refused)
  {
    const std::string message = MessageOf([&] { itk::SMSMReadImage<ImageType>(r.first); });
    std::cout << r.first << ": " << message << std::endl;
    EXPECT_NE(message.find("'" + r.first + "'"), std::string::npos) << r.first;
    EXPECT_NE(message.find(r.second), std::string::npos) << r.first << ": no '" << r.second << "'";
    EXPECT_EQ(message.find('\n'), std::string::npos) << r.first;
  }
  EXPECT_NE(MessageOf([&] { itk::SMSMReadImageDimension(folder.File("fifo.nii")); }).find("not a regular file"),
            std::string::npos);
  // A DICOM folder with a FIFO in it.
  {
    itk::SMSMTest::TemporaryFolder dicom("smsm-image-fifo-dicom");
    WriteBytes(dicom.File("a.dcm"), DicomFiles().front().bytes);
    ASSERT_EQ(::mkfifo(dicom.File("b.dcm").c_str(), 0600), 0);
    const std::string message = MessageOf([&] { itk::SMSMReadImage<ImageType>(dicom.Path()); });
    EXPECT_NE(message.find("b.dcm"), std::string::npos) << message;
    EXPECT_NE(message.find("not a regular file"), std::string::npos) << message;
  }
  // Below the header's folder is allowed; outside it, only with SMSM_DATA_FILE_FOLDERS.
  WriteBytes(folder.File("below.nhdr"), nrrd + "data file: sub/below.raw\n\n");
  EXPECT_NO_THROW(itk::SMSMReadImage<ImageType>(folder.File("below.nhdr")));
  ::setenv("SMSM_DATA_FILE_FOLDERS", ("/nonexistent:" + elsewhere.Path()).c_str(), 1);
  EXPECT_NO_THROW(itk::SMSMReadImage<ImageType>(folder.File("absolute-outside.nhdr")));
  EXPECT_NO_THROW(itk::SMSMReadImage<ImageType>(folder.File("link-outside.nhdr")));
  EXPECT_NE(MessageOf([&] { itk::SMSMReadImage<ImageType>(folder.File("system-file.nhdr")); }).find("outside"),
            std::string::npos);
  ::unsetenv("SMSM_DATA_FILE_FOLDERS");
}
