/*=========================================================================
 *
 *  StableMassSpringModels: tests of smsm segment
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMImageIO.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "../../Registration/test/smsmRegistrationTestModels.h"
#include "itkSMSMTestUtilities.h"

#include <gtest/gtest.h>
#include <itksys/Directory.hxx>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sys/wait.h>

namespace
{
std::string
Folder()
{
  static const std::string folder = [] {
    const std::string f = ::testing::TempDir() + "smsmSegmentCommandGTest-" + std::to_string(::getpid());
    itksys::SystemTools::MakeDirectory(f);
    return f;
  }();
  return folder;
}

int
RunSmsm(const std::string & arguments, std::string * output = nullptr)
{
  const std::string log = Folder() + "/log.txt";
  const std::string command = std::string(SMSM_EXECUTABLE) + " " + arguments + " > " + log + " 2>&1";
  const int         status = std::system(command.c_str());
  std::ifstream     in(log);
  std::string       text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::cout << "$ smsm " << arguments << "\n" << text;
  if (output != nullptr)
  {
    *output = text;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void
WriteText(const std::string & file, const std::string & text)
{
  std::ofstream out(file);
  out << text;
}

/** A ball model (radius 8) and an image of a ball of radius 8 shifted by 2 mm. */
void
MakeInputs()
{
  static bool made = false;
  if (made)
  {
    return;
  }
  made = true;
  const auto model = smsmtest::MakeBallModel(8.0, { 0, 0, 0 }, 2);
  itk::WriteStableMassSpringModel(model, Folder() + "/ball.vtp");
  const auto image = smsmtest::MakeGrid(32, 1.0, 1.0, 1.0, { 0, 0, 0 });
  smsmtest::FillBall(image, { 2.0, 0.0, 0.0 }, 8.0, 100.0, 0.0, 0.8, 3.0);
  itk::SMSMWriteImage(image.GetPointer(), Folder() + "/ball.nii.gz");
  WriteText(Folder() + "/model.csv", "x,y,z\n8,0,0\n-8,0,0\n0,8,0\n0,-8,0\n0,0,8\n0,0,-8\n");
  WriteText(Folder() + "/image.csv", "10,0,0\n-6,0,0\n2,8,0\n2,-8,0\n2,0,8\n2,0,-8\n");
  WriteText(Folder() + "/bad.csv", "x,y,z\n8,0,0\n-8,zero,0\n");
  WriteText(Folder() + "/short.csv", "8,0,0\n-8,0,0\n0,8,0\n0,-8,0\n0,0,8\n");
  WriteText(Folder() + "/shift.tfm",
            "#Insight Transform File V1.0\n#Transform 0\nTransform: TranslationTransform_double_3_3\n"
            "Parameters: 2 0 0\nFixedParameters:\n");
}

double
DiceWithShiftedBall(const std::string & file)
{
  const auto mask = itk::SMSMReadImage<smsmtest::MaskType>(file);
  return smsmtest::DiceWithBall(mask, { 2.0, 0.0, 0.0 }, 8.0);
}
} // namespace

TEST(SmsmSegmentCommand, HappyPath)
{
  MakeInputs();
  const std::string f = Folder();
  std::string       output;
  ASSERT_EQ(RunSmsm("segment " + f + "/ball.vtp " + f + "/ball.nii.gz -o " + f + "/seg.nii.gz --output-model " + f +
                      "/deformed.vtp",
                    &output),
            0);
  EXPECT_NE(output.find("iterations"), std::string::npos);
  const double dice = DiceWithShiftedBall(f + "/seg.nii.gz");
  std::cout << "Dice " << dice << std::endl;
  EXPECT_GE(dice, 0.9);
  const auto deformed = itk::ReadStableMassSpringModel(f + "/deformed.vtp");
  EXPECT_EQ(deformed->GetNumberOfMasses(), smsmtest::MakeBallModel(8.0, { 0, 0, 0 }, 2)->GetNumberOfMasses());

  // Placement only, through a transform file and through landmarks: both put the ball where it is.
  ASSERT_EQ(RunSmsm("segment " + f + "/ball.vtp " + f + "/ball.nii.gz -o " + f + "/placed.nii.gz --iterations 0 " +
                      "--initial-transform " + f + "/shift.tfm --json",
                    &output),
            0);
  EXPECT_NE(output.find("\"converged\": false"), std::string::npos);
  const double dicePlaced = DiceWithShiftedBall(f + "/placed.nii.gz");
  std::cout << "Dice (transform, no adaptation) " << dicePlaced << std::endl;
  EXPECT_GE(dicePlaced, 0.95);
  ASSERT_EQ(RunSmsm("segment " + f + "/ball.vtp " + f + "/ball.nii.gz -o " + f + "/landmarks.nii.gz --landmarks " + f +
                    "/model.csv " + f +
                    "/image.csv --frame mass --iterations 50 --spring-weight 20 --torsion-weight 25 " +
                    "--intensity-weight 6 --contour-weight 9 --damping 6 --time-step 0.05 --size-invariant"),
            0);
  const double diceLandmarks = DiceWithShiftedBall(f + "/landmarks.nii.gz");
  std::cout << "Dice (landmarks) " << diceLandmarks << std::endl;
  EXPECT_GE(diceLandmarks, 0.9);

  // The original absolute-size rest lengths: the ball is the model's size, so the result is as good.
  ASSERT_EQ(RunSmsm("segment " + f + "/ball.vtp " + f + "/ball.nii.gz -o " + f + "/absolute.nii.gz --absolute-size"),
            0);
  const double diceAbsolute = DiceWithShiftedBall(f + "/absolute.nii.gz");
  std::cout << "Dice (absolute size) " << diceAbsolute << std::endl;
  EXPECT_GE(diceAbsolute, 0.9);
}

TEST(SmsmSegmentCommand, Errors)
{
  MakeInputs();
  const std::string f = Folder();
  const std::string base = "segment " + f + "/ball.vtp " + f + "/ball.nii.gz -o " + f + "/x.nii.gz";
  EXPECT_EQ(RunSmsm("segment " + f + "/missing.vtp " + f + "/ball.nii.gz -o " + f + "/x.nii.gz"), 1);
  EXPECT_EQ(RunSmsm("segment " + f + "/ball.vtp " + f + "/missing.nii.gz -o " + f + "/x.nii.gz"), 1);
  std::string output;
  EXPECT_EQ(RunSmsm(base + " --landmarks " + f + "/bad.csv " + f + "/image.csv", &output), 1);
  EXPECT_NE(output.find("line 3"), std::string::npos);
  EXPECT_EQ(RunSmsm(base + " --landmarks " + f + "/short.csv " + f + "/image.csv", &output), 1);
  EXPECT_NE(output.find("different numbers"), std::string::npos);
  EXPECT_EQ(RunSmsm(base + " --initial-transform " + f + "/missing.tfm"), 1);
  EXPECT_EQ(RunSmsm(base + " --frame sideways"), 2);
  EXPECT_EQ(RunSmsm(base + " --size-invariant --absolute-size"), 2);
  EXPECT_EQ(RunSmsm(base + " --iterations -3"), 2);
  EXPECT_EQ(RunSmsm("segment " + f + "/ball.vtp"), 2);
}

// SIGINT during the adaptation (a time step so small that the model is still far from equilibrium, sent once
// --verbose reports the first iteration): the command stops cleanly with exit code 1 and a message saying so, and
// leaves neither output file nor a temporary file behind.
TEST(SmsmSegmentCommand, InterruptLeavesNoOutput)
{
  MakeInputs();
  const std::string f = Folder() + "/interrupt";
  itksys::SystemTools::MakeDirectory(f);
  const std::string command = std::string(SMSM_EXECUTABLE) + " segment " + Folder() + "/ball.vtp " + Folder() +
                              "/ball.nii.gz -o " + f + "/seg.nii.gz --output-model " + f +
                              "/out.vtp --time-step 0.0001 --iterations 100000000 --verbose";
  const auto result = itk::SMSMTest::RunCommandAndSignal(command, f, "iteration ", SIGINT, f + "/log.txt");
  std::cout << "$ " << command << "\n" << result.output;
  ASSERT_TRUE(result.signalled) << "the adaptation never started";
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.output.find("interrupted"), std::string::npos);
  EXPECT_FALSE(itksys::SystemTools::FileExists(f + "/seg.nii.gz"));
  EXPECT_FALSE(itksys::SystemTools::FileExists(f + "/out.vtp"));
  itksys::Directory directory;
  directory.Load(f);
  for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
  {
    const std::string name = directory.GetFile(i);
    EXPECT_TRUE(name == "." || name == ".." || name == "log.txt") << "file left: " << name;
  }
}
