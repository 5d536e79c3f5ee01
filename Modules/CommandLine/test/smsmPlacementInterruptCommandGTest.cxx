/*=========================================================================
 *
 *  StableMassSpringModels: SIGINT and SIGTERM during the automatic placement of smsm segment
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// A signal during the automatic placement stops the command there (issue 31, item 2): exit 1, "interrupted", no
// output file and no temporary file. The model carries a fine placement image (27 times the generator's voxels),
// so the placement is long; the signal is sent once --verbose says the placement has started.
#include "itkSMSMImageIO.h"
#include "itkSMSMPhantom.h"
#include "itkStableMassSpringModelFileWriter.h"
#include "itkStableMassSpringModelGenerator.h"
#include "itkSMSMTestUtilities.h"

#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <iostream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace
{
using ImageType = itk::SMSMPhantomImageType;
using MaskType = itk::SMSMPhantomLabelImageType;

std::string
ReadFile(const std::string & file)
{
  std::ifstream      in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/** Runs smsm with `arguments`, stderr to `log`; sends `sig` once `marker` appears in the log. Returns the wait
 * status, or -1 when the command did not end within two minutes after the signal (it is then killed). */
int
RunAndSignal(const std::vector<std::string> & arguments, const std::string & log, const std::string & marker, int sig)
{
  // The log is created before the child starts, so that no earlier text can be taken for the marker.
  std::ofstream(log, std::ios::trunc).close();
  const pid_t child = ::fork();
  if (child == 0)
  {
    const int err = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(err, STDERR_FILENO);
    ::dup2(null, STDOUT_FILENO);
    std::vector<char *> argv;
    std::string         program = SMSM_EXECUTABLE;
    argv.push_back(&program[0]);
    std::vector<std::string> copy = arguments;
    for (std::string & a : copy)
    {
      argv.push_back(&a[0]);
    }
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int        status = 0;
  bool       signalled = false;
  const auto start = std::chrono::steady_clock::now();
  auto       signalTime = start;
  for (;;)
  {
    const pid_t done = ::waitpid(child, &status, WNOHANG);
    if (done == child)
    {
      EXPECT_TRUE(signalled) << "the command ended before the placement started:\n" << ReadFile(log);
      return status;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!signalled && ReadFile(log).find(marker) != std::string::npos)
    {
      ::kill(child, sig);
      signalled = true;
      signalTime = now;
    }
    // Guards against a hang, not a measure of speed.
    if ((signalled && now - signalTime > std::chrono::seconds(120)) ||
        (!signalled && now - start > std::chrono::seconds(300)))
    {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}
} // namespace

TEST(SmsmPlacementInterrupt, SignalDuringThePlacementStopsItAndWritesNothing)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-placement-interrupt");
  // A ventricle model whose placement image is fine, and a patient.
  itk::SMSMPhantomParameters p;
  p.kind = itk::SMSMPhantomKind::Ventricle;
  p.size = { { 48, 48, 48 } };
  p.spacing = { { 2.5, 2.5, 2.5 } };
  const auto sample = itk::MakeSMSMPhantom(p);
  auto       generator = itk::StableMassSpringModelGenerator<MaskType, ImageType>::New();
  generator->ApplyPreset("ventricle");
  generator->SetSegmentation(sample.segmentation);
  generator->SetIntensityImage(sample.image);
  generator->Update();
  itk::StableMassSpringModel::Pointer model = generator->GetOutput();
  model->DisconnectPipeline();
  // The generator's placement image, three times finer (each voxel split in 3 x 3 x 3).
  const auto &                               coarse = model->GetPlacementImage();
  itk::StableMassSpringModel::PlacementImage fine = coarse;
  for (unsigned int d = 0; d < 3; ++d)
  {
    fine.size[d] = 3 * coarse.size[d];
    fine.spacing[d] = coarse.spacing[d] / 3.0;
  }
  // The first fine voxel's centre lies one fine voxel before the first coarse one's along every grid axis.
  for (unsigned int d = 0; d < 3; ++d)
  {
    fine.origin[d] = coarse.origin[d];
    for (unsigned int e = 0; e < 3; ++e)
    {
      fine.origin[d] -= coarse.direction[d][e] * fine.spacing[e];
    }
  }
  fine.intensities.assign(fine.GetNumberOfVoxels(), 0.0f);
  fine.mask.assign(fine.GetNumberOfVoxels(), 0);
  for (std::size_t k = 0; k < fine.size[2]; ++k)
  {
    for (std::size_t j = 0; j < fine.size[1]; ++j)
    {
      for (std::size_t i = 0; i < fine.size[0]; ++i)
      {
        const std::size_t from = ((k / 3) * coarse.size[1] + j / 3) * coarse.size[0] + i / 3;
        const std::size_t to = (k * fine.size[1] + j) * fine.size[0] + i;
        fine.intensities[to] = coarse.intensities[from];
        fine.mask[to] = coarse.mask[from];
      }
    }
  }
  model->SetPlacementImage(fine);
  std::cout << "placement image " << fine.size[0] << " x " << fine.size[1] << " x " << fine.size[2] << std::endl;
  const std::string modelFile = folder.File("fine.vtp");
  itk::WriteStableMassSpringModel(model, modelFile);
  p.size = { { 56, 56, 56 } };
  p.seed = 5;
  p.translation = itk::SMSMPhantomVector(8.0, 0.0, -4.0);
  const std::string imageFile = folder.File("patient.nii.gz");
  itk::SMSMWriteImage(itk::MakeSMSMPhantom(p).image.GetPointer(), imageFile);

  const std::string out = folder.File("out");
  itksys::SystemTools::MakeDirectory(out);
  for (const int sig : { SIGINT, SIGTERM })
  {
    SCOPED_TRACE(sig);
    const std::string log = folder.File("stderr-" + std::to_string(sig) + ".txt");
    const int         status = RunAndSignal(
      { "segment", modelFile, imageFile, "-o", out + "/seg.nii.gz", "--output-model", out + "/seg.vtp", "--verbose" },
      log,
      "automatic placement from the model's placement image",
      sig);
    const std::string text = ReadFile(log);
    std::cout << text;
    ASSERT_NE(status, -1) << "the command did not end after the signal";
    ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status) << "\n" << text;
    EXPECT_EQ(WEXITSTATUS(status), 1) << text;
    EXPECT_NE(text.find("interrupted; no output file was written"), std::string::npos) << text;
    // It stopped in the placement: the adaptation never reported an iteration.
    EXPECT_EQ(text.find("iteration "), std::string::npos) << text;
    itksys::Directory directory;
    directory.Load(out);
    EXPECT_EQ(directory.GetNumberOfFiles(), 2u) << "files left in " << out; // . and ..
  }
}
