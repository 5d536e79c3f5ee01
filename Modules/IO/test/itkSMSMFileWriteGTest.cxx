/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Writes on a full disk, simulated as root too: a child process with RLIMIT_FSIZE and SIGXFSZ ignored, so that a
// write beyond the limit fails with EFBIG. Each writer must throw with the user's file name and the cause, remove
// its temporary files and keep an existing file of that name.
#include "itkAffineTransform.h"
#include "itkSMSMFileWrite.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMTestModels.h"
#include "itkSMSMTestUtilities.h"
#include "itkSMSMTransformFile.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "itksys/Directory.hxx"

#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <functional>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace
{
/** Runs `write` in a child with a file size limit; returns the message of the exception it threw ("" if none). */
std::string
WriteWithLimit(const std::function<void()> & write, long limit)
{
  int channel[2];
  if (::pipe(channel) != 0)
  {
    return "pipe failed";
  }
  const pid_t pid = ::fork();
  if (pid == 0)
  {
    ::close(channel[0]);
    std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit value;
    value.rlim_cur = value.rlim_max = static_cast<rlim_t>(limit);
    ::setrlimit(RLIMIT_FSIZE, &value);
    std::string message;
    try
    {
      write();
    }
    catch (const itk::ExceptionObject & e)
    {
      message = e.GetDescription();
    }
    const ssize_t ignored = ::write(channel[1], message.data(), message.size());
    (void)ignored;
    ::_exit(0);
  }
  ::close(channel[1]);
  std::string message;
  char        buffer[1024];
  for (ssize_t n; (n = ::read(channel[0], buffer, sizeof(buffer))) > 0;)
  {
    message.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(channel[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return message;
}

std::vector<std::string>
Temporaries(const std::string & folder)
{
  std::vector<std::string> found;
  itksys::Directory        directory;
  directory.Load(folder);
  for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
  {
    if (std::string(directory.GetFile(i)).rfind(".writing-", 0) == 0)
    {
      found.emplace_back(directory.GetFile(i));
    }
  }
  return found;
}

void
ExpectRefused(const std::function<void()> & write, const std::string & file, const std::string & folder, long limit)
{
  std::ofstream(file) << "old";
  const std::string message = WriteWithLimit(write, limit);
  EXPECT_NE(message.find("Cannot write"), std::string::npos) << file << ": " << message;
  EXPECT_NE(message.find("'" + file + "'"), std::string::npos) << message;
  EXPECT_NE(message.find("file size limit"), std::string::npos) << message;
  EXPECT_EQ(itk::SMSMTest::ReadTextFile(file), "old") << message;
  EXPECT_TRUE(Temporaries(folder).empty()) << Temporaries(folder).front();
}
} // namespace

TEST(SMSMFileWrite, EveryWriterRefusesAFullDisk)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-file-write");
  const std::string              json = folder.File("a.json");
  ExpectRefused(
    [&]() { itk::SMSMWriteFileContents(json, std::string(5000, 'x'), "the record"); }, json, folder.Path(), 1000);

  auto transform = itk::AffineTransform<double, 3>::New();
  transform->Rotate3D(itk::AffineTransform<double, 3>::OutputVectorType(1.0), 0.3);
  for (const char * name : { "t.tfm", "t.txt" })
  {
    const std::string file = folder.File(name);
    ExpectRefused([&]() { itk::SMSMWriteTransformFile(transform, file); }, file, folder.Path(), 100);
  }

  const std::string model = folder.File("m.vtp");
  ExpectRefused([&]() { itk::WriteStableMassSpringModel(itk::SMSMTest::MakeOctahedronModel(), model); },
                model,
                folder.Path(),
                1000);

  using ImageType = itk::Image<float, 3>;
  auto                  image = ImageType::New();
  ImageType::RegionType region;
  region.SetSize({ { 20, 20, 20 } });
  image->SetRegions(region);
  image->Allocate();
  float value = 0.0f;
  for (auto * p = image->GetBufferPointer(); p != image->GetBufferPointer() + region.GetNumberOfPixels(); ++p)
  {
    *p = (value += 0.37f);
  }
  for (const char * name : { "i.nii.gz", "i.nii", "i.mha", "i.nrrd", "i.mhd", "i.nhdr" })
  {
    const std::string file = folder.File(name);
    ExpectRefused([&]() { itk::SMSMWriteImage(image.GetPointer(), file); }, file, folder.Path(), 2000);
  }

  // Without a limit each writes its file, and the image reads back as written.
  itk::SMSMWriteTransformFile(transform, folder.File("t.tfm"));
  EXPECT_NE(itk::SMSMTest::ReadTextFile(folder.File("t.tfm")), "old");
  itk::SMSMWriteImage(image.GetPointer(), folder.File("i.mhd"));
  const auto back = itk::SMSMReadImage<ImageType>(folder.File("i.mhd"));
  EXPECT_EQ(back->GetPixel({ { 19, 19, 19 } }), image->GetPixel({ { 19, 19, 19 } }));
  EXPECT_TRUE(Temporaries(folder.Path()).empty());
}
