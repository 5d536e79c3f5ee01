/*=========================================================================
 *
 *  StableMassSpringModels: bad image files through every smsm command that reads an image (issue 17)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Two or more variants of each class of bad image input (truncated, past-the-end data, bad dimensions,
// non-scalar pixels, bad spacing and orientation, bad NRRD, HDF5 garbage, MetaImage cut short, and the DICOM
// files GDCM asserts on, as a file and in a folder) through evaluate; one of each kind of failure also through
// evaluate (either input), mark-regions, generate (segmentation and --image), segment and render-slices: exit 1,
// exactly one line on stderr naming the input, no output file left, the input unchanged.
#include "../../IO/test/itkSMSMBadImageFiles.h"
#include "../../IO/test/itkSMSMDicomTestSeries.h"

#include "itksys/SystemTools.hxx"

#include <iostream>

using namespace smsmimagetest;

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
  const int         status =
    std::system((std::string(SMSM_EXECUTABLE) + " " + arguments + " > /dev/null 2> '" + errFile + "'").c_str());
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
  // Every command with one file of each kind of failure (a check before ITK, a check of what ITK says, a
  // library error, a library that aborts); every chosen variant through evaluate.
  const std::vector<std::string> everyCommand = {
    "cut-half.nii.gz", "complex64.nii", "sform-sheared.nii", "bad-header.nrrd", "bare-transfer-syntax.dcm"
  };
  const std::vector<std::string> chosen = {
    "cut-half.nii",  "cut-half.nii.gz",   "vox-offset-past-end.nii", "dim3-zero.nii",      "dim0-two.nii",
    "complex64.nii", "rgb24.nii",         "spacing-zero.nii",        "spacing-nan.nii.gz", "spacing-negative.nii",
    "sform-nan.nii", "sform-sheared.nii", "bad-header.nrrd",         "garbage.h5",         "cut.mha"
  };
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
  const std::string              out = folder.File("out");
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
    const bool        all7 = std::find(everyCommand.begin(), everyCommand.end(), bad.name) != everyCommand.end();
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
      for (std::size_t c = 0; c < (all7 ? commands.size() : 1); ++c)
      {
        std::string command = commands[c];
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

// DICOM series defects (issue 29) through the commands: a slice cut short, a missing slice (refused unless
// --allow-irregular-slices), and two series in one folder (refused unless --series-uid names one, with both UIDs
// in full in the message, although they hold runs of more than 20 digits).
TEST(SMSMImageInputCommandLine, DicomSeriesDefectsAndTheirOptions)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-dicom-cli");
  const std::string              model = folder.File("model.vtp");
  const std::string              goodFile = folder.File("good.nii.gz");
  itk::SMSMWriteImage(MakeVolume().GetPointer(), goodFile);
  ASSERT_EQ(RunSmsm("generate '" + goodFile + "' -o '" + model + "'", folder).exitCode, 0);
  smsmdicomtest::ImageType::DirectionType identity;
  identity.SetIdentity();
  const auto        volume = smsmdicomtest::MakeVolume(20, 16, 8, identity);
  const std::string uidA = "1.2.826.0.1.3680043.2.1125.202612220450123456789012345.1";
  const std::string uidB = "1.2.826.0.1.3680043.2.1125.202612220450123456789012345.2";
  const std::string out = folder.File("out.nii.gz");
  const auto        expectRefused = [&](const std::string & command, const std::vector<std::string> & phrases) {
    const CliResult r = RunSmsm(command, folder);
    std::cout << command.substr(0, command.find(' ')) << ": " << r.err;
    EXPECT_EQ(r.exitCode, 1) << command;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("smsm: error: ", 0), 0u) << r.err;
    for (const std::string & phrase : phrases)
    {
      EXPECT_NE(r.err.find(phrase), std::string::npos) << phrase << " not in " << r.err;
    }
    EXPECT_FALSE(itksys::SystemTools::FileExists(out)) << command;
  };

  const std::string cut = folder.File("cut");
  itksys::SystemTools::MakeDirectory(cut);
  smsmdicomtest::WriteDicomSeries(volume, cut, "slice", uidA, 1);
  {
    itksys::SystemTools::Stat_t st;
    itksys::SystemTools::Stat(smsmdicomtest::SliceFile(cut, 4), &st);
    ASSERT_EQ(::truncate(smsmdicomtest::SliceFile(cut, 4).c_str(), st.st_size - 64), 0);
  }
  expectRefused("segment '" + model + "' '" + cut + "' -o '" + out + "'",
                { smsmdicomtest::SliceFile(cut, 4), "cut short" });
  expectRefused("evaluate '" + cut + "' '" + goodFile + "'", { smsmdicomtest::SliceFile(cut, 4), "cut short" });

  const std::string gap = folder.File("gap");
  itksys::SystemTools::MakeDirectory(gap);
  smsmdicomtest::WriteDicomSeries(volume, gap, "slice", uidA, 1);
  std::remove(smsmdicomtest::SliceFile(gap, 4).c_str());
  expectRefused("segment '" + model + "' '" + gap + "' -o '" + out + "'",
                { smsmdicomtest::SliceFile(gap, 5), "a slice is missing", "--allow-irregular-slices" });
  expectRefused("mark-regions '" + gap + "' -o '" + out + "'", { "a slice is missing" });
  const CliResult allowed = RunSmsm("evaluate '" + gap + "' '" + gap + "' --allow-irregular-slices", folder);
  EXPECT_EQ(allowed.exitCode, 0) << allowed.err;
  const CliResult allowedFirst = RunSmsm("--allow-irregular-slices evaluate '" + gap + "' '" + gap + "'", folder);
  EXPECT_EQ(allowedFirst.exitCode, 0) << allowedFirst.err;

  const std::string mixed = folder.File("mixed");
  itksys::SystemTools::MakeDirectory(mixed);
  smsmdicomtest::WriteDicomSeries(volume, mixed, "a", uidA, 1);
  smsmdicomtest::WriteDicomSeries(smsmdicomtest::MakeVolume(20, 16, 5, identity), mixed, "b", uidB, 2);
  expectRefused("segment '" + model + "' '" + mixed + "' -o '" + out + "'",
                { uidA + " (8 slices)", uidB + " (5 slices)", "--series-uid" });
  expectRefused("evaluate '" + mixed + "' '" + goodFile + "'", { uidA + " (8 slices)", uidB + " (5 slices)" });
  expectRefused("segment '" + model + "' '" + mixed + "' --series-uid 1.2.3 -o '" + out + "'",
                { "1.2.3'", uidA + " (8 slices)", uidB + " (5 slices)" });
  const CliResult named = RunSmsm("evaluate '" + mixed + "' '" + mixed + "' --reference-series-uid " + uidB +
                                    " --segmentation-series-uid " + uidB,
                                  folder);
  EXPECT_EQ(named.exitCode, 0) << named.err;
  const CliResult namedRegions =
    RunSmsm("mark-regions '" + mixed + "' --series-uid " + uidA + " -o '" + out + "'", folder);
  // The series is read; the intensities are not a binary segmentation, which mark-regions says after reading.
  EXPECT_EQ(namedRegions.err.find("DICOM series"), std::string::npos) << namedRegions.err;
  std::remove(out.c_str());
}
