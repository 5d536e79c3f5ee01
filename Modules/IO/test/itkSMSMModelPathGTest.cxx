/*=========================================================================
 *
 *  StableMassSpringModels: model paths that are not regular files
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// A model path that is, or links to, a device (/dev/zero and /dev/urandom were read until memory ran out), a FIFO
// (blocked forever) or a folder is refused with one line naming it; a regular file larger than the largest model
// file is refused before it is read.
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileReader.h"

#include "gtest/gtest.h"

#include <fstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace
{
std::string
MessageOf(const std::string & path)
{
  try
  {
    itk::ReadStableMassSpringModel(path);
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  ADD_FAILURE() << path << ": no exception";
  return std::string();
}
} // namespace

TEST(SMSMModelPath, DevicesFifosAndFoldersAreRefused)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-model-path");
  ASSERT_EQ(::mkfifo(folder.File("fifo.vtp").c_str(), 0600), 0);
  ASSERT_EQ(::symlink("/dev/zero", folder.File("zero.vtp").c_str()), 0);
  ASSERT_EQ(::symlink("/dev/urandom", folder.File("urandom.vtp").c_str()), 0);
  ASSERT_EQ(::symlink(folder.File("fifo.vtp").c_str(), folder.File("link-to-fifo.vtp").c_str()), 0);
  ASSERT_EQ(::mkdir(folder.File("folder.vtp").c_str(), 0700), 0);
  for (const std::string & path : { std::string("/dev/zero"),
                                    std::string("/dev/urandom"),
                                    folder.File("fifo.vtp"),
                                    folder.File("zero.vtp"),
                                    folder.File("urandom.vtp"),
                                    folder.File("link-to-fifo.vtp"),
                                    folder.File("folder.vtp") })
  {
    const std::string message = MessageOf(path);
    EXPECT_NE(message.find("'" + path + "'"), std::string::npos) << message;
    EXPECT_NE(message.find("not a regular file"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  // A sparse file one byte past the limit: refused from its size, without reading it.
  const std::string big = folder.File("big.vtp");
  {
    std::ofstream out(big, std::ios::binary);
    out.write("<VTKFile", 8);
  }
  ASSERT_EQ(::truncate(big.c_str(), static_cast<off_t>(itk::SMSMMaximumModelFileBytes + 1)), 0);
  const std::string message = MessageOf(big);
  EXPECT_NE(message.find("more than the " + std::to_string(itk::SMSMMaximumModelFileBytes)), std::string::npos)
    << message;
}
