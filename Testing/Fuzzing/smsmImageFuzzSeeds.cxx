/*=========================================================================
 *
 *  StableMassSpringModels: seed corpus for the image input fuzzer
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Writes the seeds of smsmImageHeaderFuzzer (its first byte chooses the mode): a 4x4x4 float NIfTI-1 header
// in both byte orders and a NIfTI-2 header (mode 0), the whole .nii file (mode 1), the same gzipped (mode 2),
// a NRRD (mode 3) and a MetaImage (mode 4) file; and checks that the good files pass the checks.
// Usage: smsmImageFuzzSeeds OUTPUT_DIRECTORY
#include "itkSMSMImageInputCheck.h"

#include "itkMacro.h"
#include "itk_zlib.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace
{
using Bytes = std::string;

template <typename T>
void
Put(Bytes & b, std::size_t offset, T value, bool big = false)
{
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big)
  {
    std::reverse(raw, raw + sizeof(T));
  }
  std::memcpy(&b[offset], raw, sizeof(T));
}

Bytes
Nifti1(bool big)
{
  Bytes b(352, '\0');
  Put<std::int32_t>(b, 0, 348, big);
  const std::int16_t dim[8] = { 3, 4, 4, 4, 1, 1, 1, 1 };
  for (int i = 0; i < 8; ++i)
  {
    Put<std::int16_t>(b, 40 + 2 * i, dim[i], big);
    Put<float>(b, 76 + 4 * i, i == 0 ? 1.0f : 1.5f, big);
  }
  Put<std::int16_t>(b, 70, 16, big);
  Put<std::int16_t>(b, 72, 32, big);
  Put<float>(b, 108, 352.0f, big);
  Put<std::int16_t>(b, 252, 1, big);
  Put<std::int16_t>(b, 254, 1, big);
  const float srow[12] = { 1.5f, 0, 0, -3, 0, 1.5f, 0, 2, 0, 0, 1.5f, 7 };
  for (int i = 0; i < 12; ++i)
  {
    Put<float>(b, 280 + 4 * i, srow[i], big);
  }
  std::memcpy(&b[344], "n+1", 4);
  return b;
}

Bytes
Nifti2()
{
  Bytes b(544, '\0');
  Put<std::int32_t>(b, 0, 540);
  std::memcpy(&b[4], "n+2\0\r\n\032\n", 8);
  Put<std::int16_t>(b, 12, 4);
  Put<std::int16_t>(b, 14, 16);
  const std::int64_t dim[8] = { 3, 4, 4, 4, 1, 1, 1, 1 };
  for (int i = 0; i < 8; ++i)
  {
    Put<std::int64_t>(b, 16 + 8 * i, dim[i]);
    Put<double>(b, 104 + 8 * i, 1.0);
  }
  Put<std::int64_t>(b, 168, 544);
  return b;
}

void
Write(const std::string & file, const Bytes & bytes)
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
  std::ifstream      in(scratch, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  std::remove(scratch.c_str());
  return out.str();
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc != 2)
  {
    std::cerr << "Usage: " << argv[0] << " OUTPUT_DIRECTORY" << std::endl;
    return 2;
  }
  const std::string dir = argv[1];
  const Bytes       voxels(4 * 4 * 4 * 4, '\x3f');
  const Bytes       nii = Nifti1(false) + voxels;
  const Bytes       niiBig = Nifti1(true) + voxels;
  try
  {
    // The good files pass the checks, so the fuzzer starts from inputs that reach every check.
    Write(dir + "/check.nii", nii);
    itk::SMSMCheckNiftiFile(dir + "/check.nii");
    Write(dir + "/check.nii", niiBig);
    itk::SMSMCheckNiftiFile(dir + "/check.nii");
    std::remove((dir + "/check.nii").c_str());
    auto two = itk::SMSMParseNiftiHeader(Nifti2().data(), 544, "nifti2");
    itk::SMSMCheckNiftiHeader(two, "nifti2");
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << "a seed does not pass the checks: " << e.GetDescription() << std::endl;
    return 1;
  }
  Write(dir + "/header-little", Bytes(1, '\0') + Nifti1(false));
  Write(dir + "/header-big", Bytes(1, '\0') + Nifti1(true));
  Write(dir + "/header-nifti2", Bytes(1, '\0') + Nifti2());
  Write(dir + "/file-nii", Bytes(1, '\1') + nii);
  Write(dir + "/file-nii-big", Bytes(1, '\1') + niiBig);
  Write(dir + "/file-nii-gz", Bytes(1, '\2') + Gzip(nii, dir + "/scratch.gz"));
  Write(dir + "/file-nrrd",
        Bytes(1, '\3') +
          "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 4 4\nspacings: 1 1 1\n"
          "space directions: (1,0,0) (0,1,0) (0,0,1)\nendian: little\n"
          "encoding: raw\n\n" +
          voxels);
  Write(dir + "/file-mha",
        Bytes(1, '\4') +
          "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_FLOAT\n"
          "ElementSpacing = 1 1 1\nElementDataFile = LOCAL\n" +
          voxels);
  return 0;
}
