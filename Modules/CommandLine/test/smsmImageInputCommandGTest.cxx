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
#include "../../Application/test/itkSMSMBadImageFiles.h"
#include "../../Application/test/itkSMSMDicomTestSeries.h"

#include "itksys/SystemTools.hxx"

#include <csignal>
#include <fcntl.h>
#include <iostream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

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
  const int         status = std::system(
    ("timeout -s KILL 60 " + std::string(SMSM_EXECUTABLE) + " " + arguments + " > /dev/null 2> '" + errFile + "'")
      .c_str());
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

// Non-finite voxels through the commands: segment's target and generate's --image with one infinite voxel, and
// evaluate with all-NaN masks (which agreed with Dice 1) are refused with the count; no output and no temporary
// folder is left, and no library sees the values (segment aborted in automatic placement before).
TEST(SMSMImageInputCommandLine, NonFiniteVoxelsAreRefusedByEveryCommand)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-cli-nonfinite");
  const std::string              goodFile = folder.File("good.nii.gz");
  itk::SMSMWriteImage(MakeVolume().GetPointer(), goodFile);
  const std::string model = folder.File("model.vtp");
  ASSERT_EQ(RunSmsm("generate '" + goodFile + "' --image '" + goodFile + "' -o '" + model + "'", folder).exitCode, 0);
  std::vector<BadFile> files;
  for (const BadFile & f : NonFiniteImageFiles(folder))
  {
    for (const char * name : { "float32-inf.nii",
                               "float32-nan.nii.gz",
                               "float64-1e39.nii",
                               "int16-scl-slope-1e38.nii",
                               "float-inf.nrrd",
                               "double-1e39.nrrd",
                               "float-nan.mha",
                               "float-minus-inf-compressed.mha" })
    {
      if (f.name == name)
      {
        files.push_back(f);
      }
    }
  }
  ASSERT_EQ(files.size(), 8u);
  {
    // Every voxel NaN.
    const std::string nrrd = "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nspacings: 1 1 1\n"
                             "endian: little\nencoding: raw\n\n";
    files.push_back({ "all-nan.nrrd", nrrd + VoxelBytes<float>(ValuesWith(4096, std::nan(""))), " 4096 of its 4096" });
  }
  const std::string out = folder.File("out");
  for (const BadFile & bad : files)
  {
    const std::string file = folder.File(bad.name);
    WriteBytes(file, bad.bytes);
    for (const std::string & command : { "segment '" + model + "' '" + file + "' -o '" + out + ".nii.gz'",
                                         "generate '" + goodFile + "' --image '" + file + "' -o '" + out + ".vtp'",
                                         "evaluate '" + file + "' '" + file + "'",
                                         "mark-regions '" + file + "' -o '" + out + ".nii.gz'" })
    {
      const CliResult r = RunSmsm(command, folder);
      std::cout << command.substr(0, command.find(' ')) << " " << bad.name << ": " << r.err;
      EXPECT_EQ(r.exitCode, 1) << command;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << command << "\n" << r.err;
      EXPECT_NE(r.err.find(file), std::string::npos) << command;
      EXPECT_NE(r.err.find(bad.phrase), std::string::npos) << command << ": no '" << bad.phrase << "'";
      EXPECT_NE(r.err.find("not finite"), std::string::npos) << command;
      EXPECT_EQ(r.err.find("vnl"), std::string::npos) << command;
      for (const char * ext : { ".nii.gz", ".vtp" })
      {
        EXPECT_FALSE(itksys::SystemTools::FileExists(out + ext)) << command << " left " << out << ext;
      }
      itksys::Directory listing;
      listing.Load(folder.Path());
      for (unsigned long i = 0; i < listing.GetNumberOfFiles(); ++i)
      {
        EXPECT_NE(std::string(listing.GetFile(i)).rfind(".smsm-", 0), 0u) << command << " left " << listing.GetFile(i);
      }
    }
    EXPECT_EQ(ReadBytes(file), bad.bytes) << bad.name << ": the input changed";
  }
}

namespace
{
/** The processes whose command line holds `text` (the image reading program of a test's file). */
std::vector<long>
ProcessesWith(const std::string & text)
{
  std::vector<long> found;
  itksys::Directory proc;
  proc.Load("/proc");
  for (unsigned long i = 0; i < proc.GetNumberOfFiles(); ++i)
  {
    const std::string name = proc.GetFile(i);
    if (name.find_first_not_of("0123456789") != std::string::npos)
    {
      continue;
    }
    std::string cmdline = ReadBytes("/proc/" + name + "/cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find("smsm-image-reader") != std::string::npos && cmdline.find(text) != std::string::npos)
    {
      found.push_back(std::stol(name));
    }
  }
  return found;
}

/** A .nii.gz of n^3 zero voxels: small on disk, slow enough to read that a signal arrives during the read. */
void
WriteSlowImage(const std::string & file, unsigned int n)
{
  itk::SMSMTest::TemporaryFolder scratch("smsm-slow-image");
  Bytes                          header = GoodNifti(scratch).substr(0, 352);
  for (int axis = 1; axis <= 3; ++axis)
  {
    Put<std::int16_t>(header, 40 + 2 * static_cast<std::size_t>(axis), static_cast<std::int16_t>(n));
  }
  gzFile out = gzopen(file.c_str(), "wb1");
  gzwrite(out, header.data(), static_cast<unsigned int>(header.size()));
  const std::string plane(static_cast<std::size_t>(n) * n * 4, '\0');
  for (unsigned int k = 0; k < n; ++k)
  {
    gzwrite(out, plane.data(), static_cast<unsigned int>(plane.size()));
  }
  gzclose(out);
}
} // namespace

// Headers that made the reader spin or block (NDims = 1000000, a NRRD whose data file is a FIFO, a FIFO as the
// image) end within the time-out with exit 1 and one line; a model path that is a device or FIFO likewise.
TEST(SMSMImageInputCommandLine, HangingHeadersAndFifosEndWithAnError)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-cli-hang");
  const std::string              goodFile = folder.File("good.nii.gz");
  itk::SMSMWriteImage(MakeVolume().GetPointer(), goodFile);
  const std::string voxels(16 * 16 * 16 * 4, '\0');
  WriteBytes(folder.File("ndims.mha"), "ObjectType = Image\nNDims = 1000000\nElementDataFile = LOCAL\n" + voxels);
  ASSERT_EQ(::mkfifo(folder.File("fifo.raw").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(folder.File("fifo.nii.gz").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(folder.File("fifo.vtp").c_str(), 0600), 0);
  WriteBytes(folder.File("fifo-data.nhdr"),
             "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nencoding: raw\n"
             "data file: fifo.raw\n\n");
  const std::string model = folder.File("model.vtp");
  ASSERT_EQ(RunSmsm("generate '" + goodFile + "' -o '" + model + "'", folder).exitCode, 0);
  const std::vector<std::pair<std::string, std::string>> commands = {
    { "evaluate '" + folder.File("ndims.mha") + "' '" + goodFile + "'", "NDims" },
    { "segment '" + model + "' '" + folder.File("ndims.mha") + "' -o '" + folder.File("out.nii.gz") + "'", "NDims" },
    { "evaluate '" + goodFile + "' '" + folder.File("fifo-data.nhdr") + "'", "not a regular file" },
    { "render-slices '" + folder.File("fifo.nii.gz") + "' -o '" + folder.File("out.png") + "'", "not a regular file" },
    { "info '" + folder.File("fifo.vtp") + "'", "not a regular file" },
    { "info /dev/zero", "not a regular file" },
    { "segment /dev/urandom '" + goodFile + "' -o '" + folder.File("out.nii.gz") + "'", "not a regular file" },
  };
  for (const auto & c : commands)
  {
    // A hang is killed after 60 s and shows as exit code 137.
    const CliResult r = RunSmsm(c.first, folder);
    std::cout << c.first.substr(0, c.first.find(' ')) << ": " << r.err;
    EXPECT_EQ(r.exitCode, 1) << c.first;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.first << "\n" << r.err;
    EXPECT_NE(r.err.find(c.second), std::string::npos) << c.first;
  }
}

// The first SIGTERM stops a read in progress (the command waited for the reader before), and a reading program
// never outlives its command, even one killed with SIGKILL.
TEST(SMSMImageInputCommandLine, ASignalStopsAReadAndTheReaderDiesWithItsCommand)
{
  itk::SMSMTest::TemporaryFolder folder("smsm-image-cli-signal");
  const std::string              slow = folder.File("slow.nii.gz");
  WriteSlowImage(slow, 448);
  const std::string goodFile = folder.File("good.nii.gz");
  itk::SMSMWriteImage(MakeVolume().GetPointer(), goodFile);
  const std::string model = folder.File("model.vtp");
  ASSERT_EQ(RunSmsm("generate '" + goodFile + "' -o '" + model + "'", folder).exitCode, 0);
  for (const int sig : { SIGTERM, SIGKILL })
  {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0)
    {
      const std::string err = folder.File("signal-stderr.txt");
      const int         fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      ::dup2(fd, STDERR_FILENO);
      ::execl(SMSM_EXECUTABLE,
              SMSM_EXECUTABLE,
              "segment",
              model.c_str(),
              slow.c_str(),
              "-o",
              folder.File("out.nii.gz").c_str(),
              static_cast<char *>(nullptr));
      ::_exit(127);
    }
    // Wait (at most 60 s) until the reader runs, then signal the command.
    for (int i = 0; i < 600 && ProcessesWith(slow).empty(); ++i)
    {
      ::usleep(100000);
    }
    ASSERT_FALSE(ProcessesWith(slow).empty()) << "the reading program did not start";
    ::kill(child, sig);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (sig == SIGTERM)
    {
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
      const std::string err = ReadBytes(folder.File("signal-stderr.txt"));
      // Stopped inside the read, not at the command's next check after it.
      EXPECT_NE(err.find("Reading image '" + slow + "' was interrupted"), std::string::npos) << err;
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    }
    else
    {
      EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
    }
    // The reader is gone (at once for SIGTERM, killed with its parent for SIGKILL); a reader still running after
    // 30 s has outlived its command.
    for (int i = 0; i < 300 && !ProcessesWith(slow).empty(); ++i)
    {
      ::usleep(100000);
    }
    EXPECT_TRUE(ProcessesWith(slow).empty()) << "a reader outlived its command after signal " << sig;
    EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("out.nii.gz")));
  }
}
