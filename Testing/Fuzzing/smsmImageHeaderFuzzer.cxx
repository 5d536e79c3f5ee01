/*=========================================================================
 *
 *  StableMassSpringModels: libFuzzer target for the image input checks
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The checks every image read goes through before ITK sees the file (Modules/IO/include/itkSMSMImageInputCheck.h).
// The first byte of the input chooses what the rest is:
//   0: NIfTI header bytes, to SMSMParseNiftiHeader + SMSMCheckNiftiHeader;
//   1: a whole .nii file, to SMSMCheckNiftiFile;
//   2: a whole .nii.gz file (a gzip stream, damaged or not), to SMSMCheckNiftiFile;
//   3: a NRRD file, 4: a MetaImage file, to SMSMCheckTextHeaderFile.
// Contract: return, or throw an itk::ExceptionObject whose message is one line naming the file. A header that
// passes SMSMCheckNiftiHeader has 3 used dimensions of size >= 1, a real scalar type, finite positive spacing
// and dataBytes equal to the product of its sizes times bitpix / 8. Anything else, a crash, a sanitizer
// report, a hang or a leak fails.
#include "itkSMSMImageInputCheck.h"

#include "itkMacro.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <unistd.h>

namespace
{
void
Fail(const std::string & why)
{
  std::cerr << why << std::endl;
  std::abort();
}

void
CheckMessage(const itk::ExceptionObject & e, const std::string & name)
{
  const std::string message = e.GetDescription();
  if (message.find(name) == std::string::npos || message.find('\n') != std::string::npos)
  {
    Fail("message does not name the file in one line: " + message);
  }
}

std::string
TemporaryName(const char * extension)
{
  const char * base = std::getenv("TMPDIR");
  return std::string(base != nullptr && base[0] != '\0' ? base : "/tmp") + "/smsm-fuzz-image-" +
         std::to_string(static_cast<long>(::getpid())) + extension;
}
} // namespace

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  if (size < 1)
  {
    return 0;
  }
  const unsigned int   mode = data[0] % 5;
  const std::uint8_t * bytes = data + 1;
  const std::size_t    length = size - 1;
  if (mode == 0)
  {
    const std::string name = "<fuzz header>";
    try
    {
      itk::SMSMNiftiHeader header = itk::SMSMParseNiftiHeader(bytes, length, name);
      itk::SMSMCheckNiftiHeader(header, name, 3);
      std::uint64_t expected = static_cast<std::uint64_t>(header.bitpix / 8);
      for (std::int64_t i = 1; i <= header.dim[0]; ++i)
      {
        expected *= static_cast<std::uint64_t>(header.dim[i]);
      }
      if (expected != header.dataBytes || header.dim[1] < 1 || header.dim[2] < 1 || header.dim[3] < 1)
      {
        Fail("SMSMCheckNiftiHeader passed inconsistent sizes");
      }
      for (int i = 1; i <= 3; ++i)
      {
        if (!std::isfinite(header.pixdim[i]) || header.pixdim[i] <= 0.0)
        {
          Fail("SMSMCheckNiftiHeader passed a bad spacing");
        }
      }
    }
    catch (const itk::ExceptionObject & e)
    {
      CheckMessage(e, name);
    }
    return 0;
  }
  static const char * extensions[] = { "", ".nii", ".nii.gz", ".nrrd", ".mha" };
  const std::string   file = TemporaryName(extensions[mode]);
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char *>(bytes), static_cast<std::streamsize>(length));
  }
  try
  {
    if (mode <= 2)
    {
      itk::SMSMCheckNiftiFile(file, 3);
    }
    else
    {
      itk::SMSMCheckTextHeaderFile(file);
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    CheckMessage(e, file);
  }
  std::remove(file.c_str());
  return 0;
}
