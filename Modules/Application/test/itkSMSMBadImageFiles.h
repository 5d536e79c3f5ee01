/*=========================================================================
 *
 *  StableMassSpringModels: damaged and misleading image files for the input tests (issue 17)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMBadImageFiles_h
#define itkSMSMBadImageFiles_h
// Each bad file is built in memory from a good ITK-written NIfTI file (or written out as text for NRRD,
// MetaImage, HDF5 and DICOM), with a key phrase of the message that must refuse it. Used by
// itkSMSMImageInputGTest (the library), smsmImageInputCommandGTest (every command) and the bad-input matrix.
#include "itkSMSMImageIO.h"
#include "itkSMSMTestUtilities.h"

#include "itkImageRegionIteratorWithIndex.h"
#include "itk_zlib.h"

#include "gtest/gtest.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace smsmimagetest
{
using ImageType = itk::Image<float, 3>;
using Bytes = std::string;

inline ImageType::Pointer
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

inline Bytes
ReadBytes(const std::string & file)
{
  return itk::SMSMTest::ReadTextFile(file);
}

inline void
WriteBytes(const std::string & file, const Bytes & bytes)
{
  std::ofstream out(file, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline Bytes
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
inline Bytes
GoodNifti(const itk::SMSMTest::TemporaryFolder & folder)
{
  const std::string file = folder.File("written.nii");
  itk::SMSMWriteImage(MakeVolume().GetPointer(), file, false);
  Bytes bytes = ReadBytes(file);
  std::remove(file.c_str());
  return bytes;
}

template <typename T>
inline void
Put(Bytes & bytes, std::size_t offset, T value)
{
  std::memcpy(&bytes[offset], &value, sizeof(T));
}

inline void
SwapAt(Bytes & bytes, std::size_t offset, std::size_t size)
{
  std::reverse(bytes.begin() + static_cast<std::ptrdiff_t>(offset),
               bytes.begin() + static_cast<std::ptrdiff_t>(offset + size));
}

/** The same NIfTI-1 file in big-endian byte order: every numeric header field and every voxel swapped. */
inline Bytes
BigEndian(Bytes bytes)
{
  SwapAt(bytes, 0, 4);  // sizeof_hdr
  SwapAt(bytes, 32, 4); // extents
  SwapAt(bytes, 36, 2); // session_error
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
inline std::string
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
inline Bytes
DicomPreamble()
{
  return Bytes(128, '\0') + "DICM";
}

inline Bytes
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

inline std::vector<BadFile>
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
inline std::vector<BadFile>
BadImageFiles(const itk::SMSMTest::TemporaryFolder & folder)
{
  const Bytes          good = GoodNifti(folder);
  const Bytes          goodGz = Gzip(good, folder.File("scratch.gz"));
  std::vector<BadFile> files;
  auto                 patched = [&](const std::string &                  name,
                     const std::function<void(Bytes &)> & patch,
                     const std::string &                  phrase,
                     bool                                 gz = false) {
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
  patched(
    "short-data.nii.gz", [](Bytes & b) { b.resize(b.size() - 1000); }, "truncated", true);
  patched(
    "vox-offset-past-end.nii", [](Bytes & b) { Put<float>(b, 108, 1.0e6f); }, "vox_offset");
  patched(
    "vox-offset-past-end.nii.gz", [](Bytes & b) { Put<float>(b, 108, 40000.0f); }, "vox_offset", true);
  // Dimensions: dim[3] = 0, a negative size, dim[0] = 2 and out of range, a time series, a vector image.
  patched(
    "dim3-zero.nii", [](Bytes & b) { Put<std::int16_t>(b, 46, 0); }, "dim[3] = 0");
  patched(
    "dim2-negative.nii.gz", [](Bytes & b) { Put<std::int16_t>(b, 44, -16); }, "dim[2] = -16", true);
  patched(
    "dim0-two.nii", [](Bytes & b) { Put<std::int16_t>(b, 40, 2); }, "2 dimensions");
  patched(
    "dim0-eight.nii", [](Bytes & b) { Put<std::int16_t>(b, 40, 8); }, "dim[0] = 8");
  patched(
    "dim0-zero.nii", [](Bytes & b) { Put<std::int16_t>(b, 40, 0); }, "dim[0] = 0");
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
  patched(
    "bitpix-mismatch.nii", [](Bytes & b) { Put<std::int16_t>(b, 72, 8); }, "bitpix");
  // Spacing 0, NaN, negative, infinite.
  patched(
    "spacing-zero.nii", [](Bytes & b) { Put<float>(b, 80, 0.0f); }, "spacing");
  patched(
    "spacing-nan.nii.gz",
    [](Bytes & b) { Put<float>(b, 84, std::numeric_limits<float>::quiet_NaN()); },
    "spacing",
    true);
  patched(
    "spacing-negative.nii", [](Bytes & b) { Put<float>(b, 88, -3.0f); }, "spacing");
  patched(
    "spacing-infinite.nii", [](Bytes & b) { Put<float>(b, 80, std::numeric_limits<float>::infinity()); }, "spacing");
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
  patched(
    "not-nifti.nii", [](Bytes & b) { Put<std::int32_t>(b, 0, 1234); }, "not a NIfTI");
  // Other formats: a NRRD with a bad header, a NaN NRRD spacing, a cut NRRD, a short and a sheared MetaImage,
  // a vector MetaImage, a zero MetaImage spacing, HDF5-looking garbage.
  const std::string voxels(16 * 16 * 16 * 4, '\x01');
  const std::string nrrd =
    "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nspacings: 1 1 1\nendian: little\nencoding: raw\n\n";
  files.push_back({ "bad-header.nrrd", "NRRD0004\ntype: flot\ndimension: 3\nsizes: 16 16 x\n\n" + voxels, "header" });
  files.push_back({ "nan-spacing.nrrd",
                    "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nspacings: nan 1 1\n"
                    "endian: little\nencoding: raw\n\n" +
                      voxels,
                    "spacing" });
  files.push_back({ "cut.nrrd", nrrd + voxels.substr(0, 5000), "truncated" });
  const std::string mha = "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_FLOAT\n"
                          "ElementSpacing = 1 1 1\n";
  files.push_back({ "cut.mha", mha + "ElementDataFile = LOCAL\n" + voxels.substr(0, 5000), "truncated" });
  files.push_back({ "sheared.mha",
                    mha + "TransformMatrix = 1 0.5 0 0 1 0 0 0 1\nElementDataFile = LOCAL\n" + voxels,
                    "orthonormal" });
  files.push_back({ "vector.mha",
                    mha + "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n" + voxels + voxels + voxels,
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
/** The bytes of `values` as `T`, in the machine's (little-endian) order. */
template <typename T>
inline Bytes
VoxelBytes(const std::vector<double> & values)
{
  Bytes out(values.size() * sizeof(T), '\0');
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    const T v = static_cast<T>(values[i]);
    std::memcpy(&out[i * sizeof(T)], &v, sizeof(T));
  }
  return out;
}

/** A NIfTI-1 file of the 16^3 grid of GoodNifti() holding `voxels` of NIfTI `datatype` (bitpix from the size of
 * a voxel), with scl_slope `slope`. */
inline Bytes
NiftiWith(const Bytes & good, std::int16_t datatype, const Bytes & voxels, float slope = 1.0f)
{
  Bytes b = good.substr(0, 352);
  Put<std::int16_t>(b, 70, datatype);
  Put<std::int16_t>(b, 72, static_cast<std::int16_t>(8 * voxels.size() / 4096));
  Put<float>(b, 112, slope);
  Put<float>(b, 116, 0.0f);
  return b + voxels;
}

/** The voxel values of the non-finite files: 0 and 1, with `bad` voxels set to `value` (spread over the grid). */
inline std::vector<double>
ValuesWith(std::size_t bad, double value)
{
  std::vector<double> values(4096);
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    values[i] = static_cast<double>(i % 7 == 0);
  }
  for (std::size_t k = 0; k < bad; ++k)
  {
    values[(k * 997 + 5) % values.size()] = value;
  }
  return values;
}

/** Files with NaN, infinite, or beyond-float32 voxels in every format and floating-point type the module reads,
 * and integer NIfTI data whose scl_slope takes it beyond float32's range. The phrase gives the count. */
inline std::vector<BadFile>
NonFiniteImageFiles(const itk::SMSMTest::TemporaryFolder & folder)
{
  const Bytes          good = GoodNifti(folder);
  const double         nan = std::numeric_limits<double>::quiet_NaN();
  const double         inf = std::numeric_limits<double>::infinity();
  std::vector<BadFile> files;
  const auto           count = [](std::size_t n) { return " " + std::to_string(n) + " of its 4096 voxels"; };
  const auto           nifti = [&](const std::string & name, const Bytes & bytes, std::size_t n) {
    files.push_back({ name + ".nii", bytes, count(n) });
    files.push_back({ name + ".nii.gz", Gzip(bytes, folder.File("scratch.gz")), count(n) });
    files.push_back({ name + "-big-endian.nii", BigEndian(bytes), count(n) });
  };
  nifti("float32-nan", NiftiWith(good, 16, VoxelBytes<float>(ValuesWith(3, nan))), 3);
  nifti("float32-inf", NiftiWith(good, 16, VoxelBytes<float>(ValuesWith(1, inf))), 1);
  nifti("float32-minus-inf", NiftiWith(good, 16, VoxelBytes<float>(ValuesWith(2, -inf))), 2);
  // float64 beyond float32's range, NaN in float64 (the big-endian variant swaps 4-byte words, so only the
  // plain and gzip files are float64).
  for (const auto & f : { std::make_pair(std::string("float64-1e39"), std::size_t{ 4 }),
                          std::make_pair(std::string("float64-nan"), std::size_t{ 5 }) })
  {
    const Bytes bytes = NiftiWith(good, 64, VoxelBytes<double>(ValuesWith(f.second, f.second == 4 ? 1e39 : nan)));
    files.push_back({ f.first + ".nii", bytes, count(f.second) });
    files.push_back({ f.first + ".nii.gz", Gzip(bytes, folder.File("scratch.gz")), count(f.second) });
  }
  // int16 voxels of 1 and 4 with scl_slope 1e38: 4e38 is beyond float32's range, 1e38 is not.
  {
    std::vector<double> values(4096, 1.0);
    for (std::size_t k = 0; k < 6; ++k)
    {
      values[k * 601] = 4.0;
    }
    const Bytes bytes = NiftiWith(good, 4, VoxelBytes<std::int16_t>(values), 1e38f);
    files.push_back({ "int16-scl-slope-1e38.nii", bytes, count(6) });
    files.push_back({ "int16-scl-slope-1e38.nii.gz", Gzip(bytes, folder.File("scratch.gz")), count(6) });
  }
  const std::string nrrd = "NRRD0004\ndimension: 3\nsizes: 16 16 16\nspacings: 1 1 1\nendian: little\n";
  files.push_back(
    { "float-inf.nrrd", nrrd + "type: float\nencoding: raw\n\n" + VoxelBytes<float>(ValuesWith(1, inf)), count(1) });
  files.push_back({ "double-1e39.nrrd",
                    nrrd + "type: double\nencoding: raw\n\n" + VoxelBytes<double>(ValuesWith(2, 1e39)),
                    count(2) });
  {
    const Bytes raw = VoxelBytes<float>(ValuesWith(7, nan));
    const Bytes gz = Gzip(raw, folder.File("scratch.gz"));
    files.push_back({ "float-nan-gzip.nrrd", nrrd + "type: float\nencoding: gzip\n\n" + gz, count(7) });
  }
  files.push_back({ "float-nan-text.nrrd",
                    nrrd + "type: float\nencoding: ascii\n\n" + std::string("nan 1 0 ") +
                      [] {
                        std::string text;
                        for (int i = 3; i < 4096; ++i)
                        {
                          text += i % 9 == 0 ? "1 " : "0 ";
                        }
                        return text;
                      }(),
                    count(1) });
  const std::string mha = "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementSpacing = 1 1 1\n";
  files.push_back({ "float-nan.mha",
                    mha + "ElementType = MET_FLOAT\nElementDataFile = LOCAL\n" + VoxelBytes<float>(ValuesWith(3, nan)),
                    count(3) });
  files.push_back(
    { "double-1e39.mha",
      mha + "ElementType = MET_DOUBLE\nElementDataFile = LOCAL\n" + VoxelBytes<double>(ValuesWith(9, -1e39)),
      count(9) });
  {
    const Bytes raw = VoxelBytes<float>(ValuesWith(4, -inf));
    Bytes       packed(compressBound(static_cast<uLong>(raw.size())), '\0');
    uLongf      length = static_cast<uLongf>(packed.size());
    compress2(reinterpret_cast<Bytef *>(&packed[0]),
              &length,
              reinterpret_cast<const Bytef *>(raw.data()),
              static_cast<uLong>(raw.size()),
              6);
    packed.resize(length);
    files.push_back({ "float-minus-inf-compressed.mha",
                      mha + "ElementType = MET_FLOAT\nCompressedData = True\nCompressedDataSize = " +
                        std::to_string(length) + "\nElementDataFile = LOCAL\n" + packed,
                      count(4) });
  }
  files.push_back({ "float-inf-separate.mhd",
                    mha + "ElementType = MET_FLOAT\nElementDataFile = float-inf-separate.raw\n",
                    count(2) });
  WriteBytes(folder.File("float-inf-separate.raw"), VoxelBytes<float>(ValuesWith(2, inf)));
  return files;
}
} // namespace smsmimagetest


#endif
