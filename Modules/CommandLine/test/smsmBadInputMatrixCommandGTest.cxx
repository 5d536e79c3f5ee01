/*=========================================================================
 *
 *  StableMassSpringModels: the bad-input matrix of the smsm program (issue 17, classes 3-8)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Each case runs the smsm program as a careless user would and asserts the exact outcome: the exit code, a key
// phrase of the one-line message, no file left behind (neither an output nor a temporary: the work folder lists
// the same files before and after) and the inputs unchanged (checksums before and after). The inputs are a tiny
// ventricle phantom (40^3 voxels of 2 mm) and a model generated from it, made once.
#include "itkImage.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMTestUtilities.h"
#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace
{
struct Result
{
  int         exitCode{ -1 };
  std::string output; // standard output and error
  bool
  Says(const std::string & phrase) const
  {
    return output.find(phrase) != std::string::npos;
  }
};

std::string
Folder()
{
  static const std::string folder = [] {
    const std::string f = itksys::SystemTools::GetCurrentWorkingDirectory() + "/smsm-bad-input-cli-" +
                          std::to_string(static_cast<long>(::getpid()));
    itksys::SystemTools::RemoveADirectory(f);
    itksys::SystemTools::MakeDirectory(f);
    return f;
  }();
  return folder;
}

Result
RunSmsm(const std::string & arguments, const std::string & prefix = "")
{
  const std::string log = "/tmp/smsm-bad-input-cli-" + std::to_string(static_cast<long>(::getpid())) + ".log";
  const std::string command =
    "cd \"" + Folder() + "\" && " + prefix + "\"" + SMSM_EXECUTABLE + "\" " + arguments + " > \"" + log + "\" 2>&1";
  const int status = std::system(command.c_str());
  Result    result;
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream      in(log);
  std::ostringstream text;
  text << in.rdbuf();
  result.output = text.str();
  std::remove(log.c_str());
  std::cout << "$ " << prefix << "smsm " << arguments << "\n-> exit " << result.exitCode << ": " << result.output
            << (!result.output.empty() && result.output.back() == '\n' ? "" : "\n");
  return result;
}

/** Runs smsm in the work folder and sends `signal` once its output says `marker` (RunCommandAndSignal); exit code -2
 * when the command ended before the marker. */
Result
RunSmsmAndSignal(const std::string & arguments, const std::string & marker, int signal)
{
  const std::string log = "/tmp/smsm-bad-input-cli-" + std::to_string(static_cast<long>(::getpid())) + "-signal.log";
  const auto        run = itk::SMSMTest::RunCommandAndSignal(
    "\"" + std::string(SMSM_EXECUTABLE) + "\" " + arguments, Folder(), marker, signal, log);
  std::remove(log.c_str());
  Result result;
  result.exitCode = run.signalled ? run.exitCode : -2;
  result.output = run.output;
  std::cout << "$ smsm " << arguments << " (signal " << signal << " at '" << marker << "')\n-> exit " << result.exitCode
            << ": " << result.output;
  return result;
}

/** The output after the line that holds `marker`. */
std::string
After(const Result & result, const std::string & marker)
{
  const std::size_t at = result.output.find(marker);
  const std::size_t end = at == std::string::npos ? std::string::npos : result.output.find('\n', at);
  return end == std::string::npos ? std::string() : result.output.substr(end + 1);
}

/** Every file under the folder (relative names, recursively), with a checksum of its content (FNV-1a). */
std::map<std::string, std::uint64_t>
Snapshot(const std::string & folder, const std::string & prefix = "")
{
  std::map<std::string, std::uint64_t> files;
  itksys::Directory                    directory;
  directory.Load(folder);
  for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
  {
    const std::string name = directory.GetFile(i);
    if (name == "." || name == "..")
    {
      continue;
    }
    const std::string path = folder + "/" + name;
    if (itksys::SystemTools::FileIsDirectory(path) && !itksys::SystemTools::FileIsSymlink(path))
    {
      files[prefix + name + "/"] = 0;
      const auto inner = Snapshot(path, prefix + name + "/");
      files.insert(inner.begin(), inner.end());
      continue;
    }
    std::ifstream in(path, std::ios::binary);
    std::uint64_t hash = 1469598103934665603ull;
    for (char c; in.get(c);)
    {
      hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    }
    files[prefix + name] = hash;
  }
  return files;
}

void
WriteText(const std::string & file, const std::string & text)
{
  std::ofstream out(Folder() + "/" + file, std::ios::binary);
  out << text;
}

/** The shared inputs: a phantom (image, segmentation), a model, landmark and transform files. */
class BadInputCommand : public ::testing::Test
{
protected:
  static void
  SetUpTestSuite()
  {
    ASSERT_EQ(RunSmsm("phantom lv -o ph --size 40 --spacing 2 --quiet").exitCode, 0);
    ASSERT_EQ(
      RunSmsm("generate ph/segmentation.nii.gz --image ph/image.nii.gz --preset lv -o model.vtp --quiet").exitCode, 0);
    ASSERT_EQ(RunSmsm("phantom lv -o other --size 30 --spacing 2 --quiet").exitCode, 0);
    using MaskType = itk::Image<unsigned char, 3>;
    auto empty = MaskType::New();
    empty->SetRegions(MaskType::SizeType{ { 12, 12, 12 } });
    empty->Allocate(true);
    itk::SMSMWriteImage(empty.GetPointer(), Folder() + "/empty1.nii.gz");
    itk::SMSMWriteImage(empty.GetPointer(), Folder() + "/empty2.nii.gz");
    auto ball = MaskType::New();
    ball->SetRegions(MaskType::SizeType{ { 12, 12, 12 } });
    ball->Allocate(true);
    for (unsigned int z = 4; z < 8; ++z)
    {
      for (unsigned int y = 4; y < 8; ++y)
      {
        for (unsigned int x = 4; x < 8; ++x)
        {
          ball->SetPixel({ { x, y, z } }, 1);
        }
      }
    }
    itk::SMSMWriteImage(ball.GetPointer(), Folder() + "/cube.nii.gz");
    WriteText("model.csv", "0,0,0\n20,0,0\n0,20,0\n0,0,20\n20,20,20\n");
    WriteText("collinear.csv", "0,0,0\n10,0,0\n20,0,0\n30,0,0\n40,0,0\n");
    WriteText("same.csv", "5,5,5\n5,5,5\n5,5,5\n5,5,5\n5,5,5\n");
    WriteText("binary.csv", std::string("1,2,3\n\x89PNG\r\n\x1a\n\x01\x02\xff\xfe garbage\x1b[31m red\n", 35));
    WriteText("tiny.tfm",
              "#Insight Transform File V1.0\n#Transform 0\nTransform: AffineTransform_double_3_3\n"
              "Parameters: 0.001 0 0 0 0.001 0 0 0 0.001 0 0 0\nFixedParameters: 0 0 0\n");
    WriteText("singular.tfm",
              "#Insight Transform File V1.0\n#Transform 0\nTransform: AffineTransform_double_3_3\n"
              "Parameters: 1 0 0 0 1 0 0 0 0 0 0 0\nFixedParameters: 0 0 0\n");
    WriteText("far.tfm",
              "#Insight Transform File V1.0\n#Transform 0\nTransform: TranslationTransform_double_3_3\n"
              "Parameters: 5000 0 0\nFixedParameters:\n");
    WriteText("shift.tfm",
              "#Insight Transform File V1.0\n#Transform 0\nTransform: TranslationTransform_double_3_3\n"
              "Parameters: 1 0 0\nFixedParameters:\n");
    itksys::SystemTools::MakeDirectory(Folder() + "/series");
    WriteText("series/not-really-dicom.dcm", "DICM");
  }

  void
  SetUp() override
  {
    m_Before = Snapshot(Folder());
  }

  /** Nothing was added, removed or changed in the work folder. */
  void
  ExpectNothingChanged() const
  {
    const auto after = Snapshot(Folder());
    for (const auto & file : after)
    {
      const auto before = m_Before.find(file.first);
      if (before == m_Before.end())
      {
        ADD_FAILURE() << "file left behind: " << file.first;
      }
      else if (before->second != file.second)
      {
        ADD_FAILURE() << "file changed: " << file.first;
      }
    }
    for (const auto & file : m_Before)
    {
      EXPECT_TRUE(after.count(file.first) > 0) << "file removed: " << file.first;
    }
  }

  /** The exact outcome of a refused command. */
  void
  ExpectRefused(const Result & result, int exitCode, const std::string & phrase) const
  {
    EXPECT_EQ(result.exitCode, exitCode);
    EXPECT_TRUE(result.Says(phrase)) << "expected '" << phrase << "' in: " << result.output;
    EXPECT_FALSE(result.Says(".smsm-") || result.Says(".writing-")) << "a temporary name in: " << result.output;
    EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << "not one line: " << result.output;
    ExpectNothingChanged();
  }

  std::map<std::string, std::uint64_t> m_Before;
};

const std::string Segment = "segment model.vtp ph/image.nii.gz ";

// ---- 3. Destroyed input -----------------------------------------------------------------------------------------
TEST_F(BadInputCommand, OutputThatIsAnInputIsRefused)
{
  ExpectRefused(RunSmsm(Segment + "-o ph/image.nii.gz"), 2, "is the input IMAGE");
  ExpectRefused(RunSmsm(Segment + "-o ./ph/../ph/image.nii.gz"), 2, "is the input IMAGE");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --output-model model.vtp"), 2, "is the input MODEL");
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o m2.vtp --regions ph/segmentation.nii.gz"),
                2,
                "is the input SEGMENTATION");
  ExpectRefused(RunSmsm("mark-regions ph/segmentation.nii.gz -o ph//segmentation.nii.gz"), 2, "is the input");
}

TEST_F(BadInputCommand, HardLinkAndSymbolicLinkToAnInputAreRefused)
{
  ASSERT_EQ(::link((Folder() + "/ph/image.nii.gz").c_str(), (Folder() + "/hard.nii.gz").c_str()), 0);
  ASSERT_EQ(::symlink("ph/image.nii.gz", (Folder() + "/soft.nii.gz").c_str()), 0);
  m_Before = Snapshot(Folder());
  ExpectRefused(RunSmsm(Segment + "-o hard.nii.gz"), 2, "is the input IMAGE");
  ExpectRefused(RunSmsm(Segment + "-o soft.nii.gz"), 2, "is the input IMAGE");
  std::remove((Folder() + "/hard.nii.gz").c_str());
  std::remove((Folder() + "/soft.nii.gz").c_str());
}

TEST_F(BadInputCommand, OutputInsideAFolderInputIsRefused)
{
  ExpectRefused(RunSmsm("mark-regions series -o series/regions.nii.gz"), 2, "inside the input folder");
  ExpectRefused(RunSmsm("render-slices series -o series/slices.png"), 2, "inside the input folder");
}

TEST_F(BadInputCommand, OutputOfTheWrongKindIsRefused)
{
  ExpectRefused(RunSmsm("render-slices ph/image.nii.gz -o ph/image.nii.gz"), 2, "ending in .png");
  ExpectRefused(RunSmsm(Segment + "-o seg.png"), 2, "ending in .nii.gz, .nii, .nrrd, .nhdr, .mha or .mhd");
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o model.nii.gz"), 2, "ending in .vtp");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --output-model deformed.nii"), 2, "ending in .vtp");
  ExpectRefused(RunSmsm("render model.vtp -o picture.vtp"), 2, "ending in .png");
}

// ---- 4. Partial output ------------------------------------------------------------------------------------------
TEST_F(BadInputCommand, FailingDemoLeavesNothing)
{
  // The reference is on another grid: the demo fails at its evaluation, after its model and segmentation.
  ExpectRefused(
    RunSmsm("demo -o demo-out --no-pictures --sample-segmentation ph/segmentation.nii.gz --sample-image "
            "ph/image.nii.gz --patient-image ph/image.nii.gz --patient-reference other/segmentation.nii.gz"),
    1,
    "");
  EXPECT_FALSE(itksys::SystemTools::FileExists(Folder() + "/demo-out"));
}

TEST_F(BadInputCommand, InterruptedCommandsLeaveNothing)
{
  // SIGHUP is handled like SIGTERM: a phantom being made (no polling), and an adaptation (polling). Each signal is
  // sent once --verbose says that the work has begun; then one line follows, the message.
  const std::string making = "making the lv phantom";
  Result            phantom = RunSmsmAndSignal("phantom lv -o big --size 400 --verbose", making, SIGHUP);
  EXPECT_EQ(phantom.exitCode, 1);
  EXPECT_EQ(After(phantom, making), "smsm: error: interrupted; no output file was written\n") << phantom.output;
  EXPECT_FALSE(itksys::SystemTools::FileExists(Folder() + "/big"));
  // With a tiny time step the adaptation is still far from its end at the signal.
  Result segment = RunSmsmAndSignal(Segment + "-o hup.nii.gz --output-model hup.vtp "
                                              "--time-step 0.0001 --iterations 100000000 --verbose",
                                    "iteration ",
                                    SIGHUP);
  EXPECT_EQ(segment.exitCode, 1);
  EXPECT_TRUE(segment.Says("interrupted"));
  Result term = RunSmsmAndSignal("phantom lv -o big2 --size 400 --verbose", making, SIGTERM);
  EXPECT_EQ(term.exitCode, 1);
  EXPECT_TRUE(term.Says("interrupted"));
  ExpectNothingChanged();
}

TEST_F(BadInputCommand, SuccessfulCommandsLeaveOnlyTheirOutputs)
{
  ASSERT_EQ(RunSmsm("render-slices ph/image.nii.gz -o slices.png --width 200 --height 100").exitCode, 0);
  ASSERT_EQ(RunSmsm("phantom cartilage -o ph2 --size 24 --spacing 3").exitCode, 0);
  const auto            after = Snapshot(Folder());
  std::set<std::string> added;
  for (const auto & file : after)
  {
    if (m_Before.count(file.first) == 0)
    {
      added.insert(file.first);
    }
  }
  EXPECT_EQ(added,
            (std::set<std::string>{ "slices.png",
                                    "ph2/",
                                    "ph2/image.nii.gz",
                                    "ph2/segmentation.nii.gz",
                                    "ph2/regions.nii.gz",
                                    "ph2/parameters.json" }));
  std::remove((Folder() + "/slices.png").c_str());
  itksys::SystemTools::RemoveADirectory(Folder() + "/ph2");
}

// ---- 5. Options -------------------------------------------------------------------------------------------------
TEST_F(BadInputCommand, NonFiniteOrOutOfRangeNumbersAreUsageErrors)
{
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --time-step nan"), 2, "--time-step: nan is not a finite number");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --damping inf"), 2, "--damping: inf is not a finite number");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --contour-weight nan"), 2, "--contour-weight");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --spring-weight -1"), 2, "give a number in [0, 1e+06]");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --iterations 2.5"), 2, "not a whole number");
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --tolerance nan"), 2, "--tolerance");
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --intensity nan"), 2, "--intensity");
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --surface-edge nan"), 2, "--surface-edge");
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --prune-factor nan"), 2, "--prune-factor");
  ExpectRefused(RunSmsm("phantom lv -o p --noise -1"), 2, "--noise: -1 is out of range; give a number in [0, 10]");
  ExpectRefused(RunSmsm("phantom lv -o p --blur -3"), 2, "--blur");
  ExpectRefused(RunSmsm("phantom lv -o p --spacing 0"), 2, "--spacing");
  ExpectRefused(RunSmsm("render-slices ph/image.nii.gz -o x.png --width nan"), 2, "--width");
  ExpectRefused(RunSmsm("--threads -2 info model.vtp"), 2, "--threads");
}

TEST_F(BadInputCommand, ContradictoryOptionsAreUsageErrors)
{
  ExpectRefused(
    RunSmsm(Segment + "-o s.nii.gz --initial-transform shift.tfm --landmarks model.csv model.csv"), 2, "excludes");
  ExpectRefused(
    RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --surface-faces 100 --surface-edge 3"), 2, "excludes");
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --no-surface --surface-edge 3"), 2, "excludes");
  ExpectRefused(
    RunSmsm("demo -o d --sample-segmentation ph/segmentation.nii.gz --patient-image ph/image.nii.gz --size 20"),
    2,
    "excludes");
  ExpectRefused(RunSmsm("demo -o d --sample-segmentation ph/segmentation.nii.gz"), 2, "requires");
}

TEST_F(BadInputCommand, DegeneratePlacementsAreErrors)
{
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --landmarks model.csv collinear.csv"), 1, "collinear");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --landmarks model.csv same.csv"), 1, "all the same point");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --initial-transform tiny.tfm"), 1, "scales the model by 0.001");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --initial-transform singular.tfm"), 1, "it is singular");
  ExpectRefused(RunSmsm(Segment + "-o s.nii.gz --initial-transform far.tfm"), 1, "entirely outside the image");
}

TEST_F(BadInputCommand, GlobalOptionsWorkAfterTheSubcommand)
{
  Result quiet = RunSmsm(Segment + "-o q.nii.gz --iterations 5 --quiet --threads 1");
  EXPECT_EQ(quiet.exitCode, 0);
  EXPECT_EQ(quiet.output, "");
  Result info = RunSmsm("info model.vtp --threads 2 -q");
  EXPECT_EQ(info.exitCode, 0);
  EXPECT_EQ(info.output, "");
  std::remove((Folder() + "/q.nii.gz").c_str());
}

// ---- 6. Resources -----------------------------------------------------------------------------------------------
TEST_F(BadInputCommand, ModelsBeyondTheLimitsAreRefusedUpFront)
{
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --surface-faces 4000000000"),
                2,
                "give a whole number in [4, 1e+06]");
  ExpectRefused(RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --surface-faces 1e7"), 2, "[4, 1e+06]");
  ExpectRefused(
    RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --surface-edge 0.005"), 1, "the limit is 1e+06 faces");
  ExpectRefused(
    RunSmsm("generate ph/segmentation.nii.gz -o m.vtp --sensor-spacing 0.01"), 1, "the limit is 1e+06 sensors");
}

TEST_F(BadInputCommand, PhantomBeyondTheMemoryIsRefusedUpFront)
{
  const long   pages = ::sysconf(_SC_PHYS_PAGES);
  const double memory = static_cast<double>(pages) * ::sysconf(_SC_PAGESIZE);
  if (0.75 * memory >= 1024.0 * 1024.0 * 1024.0 * 24.0)
  {
    GTEST_SKIP() << "this machine could make a 1024^3 phantom";
  }
  ExpectRefused(RunSmsm("phantom lv -o huge --size 1024"), 1, "of memory; the limit is 75%");
}

// ---- 7. Messages ------------------------------------------------------------------------------------------------
TEST_F(BadInputCommand, WriteErrorsNameTheUsersPath)
{
  WriteText("plain.txt", "not a folder");
  m_Before = Snapshot(Folder());
  ExpectRefused(RunSmsm(Segment + "-o missing-folder/s.nii.gz"), 1, "'missing-folder': the folder does not exist");
  ExpectRefused(RunSmsm(Segment + "-o plain.txt/s.nii.gz"), 1, "'plain.txt': it is a file, not a folder");
  if (::geteuid() != 0)
  {
    itksys::SystemTools::MakeDirectory(Folder() + "/locked");
    ::chmod((Folder() + "/locked").c_str(), 0555);
    m_Before = Snapshot(Folder());
    const Result locked = RunSmsm(Segment + "-o locked/s.nii.gz");
    ExpectRefused(locked, 1, "'locked': the folder is not writable");
    EXPECT_FALSE(locked.Says("disk space") || locked.Says("\x1b"));
    ::chmod((Folder() + "/locked").c_str(), 0755);
    itksys::SystemTools::RemoveADirectory(Folder() + "/locked");
  }
  std::remove((Folder() + "/plain.txt").c_str());
}

TEST_F(BadInputCommand, MessagesArePrintableShortAndHelpful)
{
  const Result binary = RunSmsm(Segment + "-o s.nii.gz --landmarks model.csv binary.csv");
  ExpectRefused(binary, 1, "binary.csv");
  for (const char c : binary.output)
  {
    const auto u = static_cast<unsigned char>(c);
    EXPECT_TRUE(c == '\n' || (u >= 0x20 && u < 0x7f)) << "byte " << static_cast<int>(u) << " in the message";
  }
  const Result huge = RunSmsm(Segment + "-o s.nii.gz --iterations 1e300");
  ExpectRefused(huge, 2, "1e+300 is out of range");
  EXPECT_LT(huge.output.size(), 200u);
  const Result huge2 = RunSmsm(Segment + "-o s.nii.gz --time-step 1e300");
  ExpectRefused(huge2, 2, "1e+300 is out of range");
  EXPECT_LT(huge2.output.size(), 200u);
  ExpectRefused(RunSmsm("segmnet model.vtp"), 2, "unknown command 'segmnet'; commands are: ");
  ExpectRefused(RunSmsm("--quiet bogus"), 2, "unknown command 'bogus'");
}

// ---- 8. Semantics -----------------------------------------------------------------------------------------------
TEST_F(BadInputCommand, TwoEmptyMasksAgree)
{
  const Result both = RunSmsm("evaluate empty1.nii.gz empty2.nii.gz --json");
  EXPECT_EQ(both.exitCode, 0);
  EXPECT_TRUE(both.Says("\"dice\": 1,")) << both.output;
  EXPECT_TRUE(both.Says("\"hausdorff_mm\": 0,")) << both.output;
  const Result one = RunSmsm("evaluate empty1.nii.gz cube.nii.gz --json");
  EXPECT_EQ(one.exitCode, 0);
  EXPECT_TRUE(one.Says("\"dice\": 0,")) << one.output;
  EXPECT_TRUE(one.Says("\"hausdorff_mm\": null")) << one.output;
  const Result text = RunSmsm("evaluate empty1.nii.gz empty2.nii.gz");
  EXPECT_TRUE(text.Says("both are empty")) << text.output;
  ExpectNothingChanged();
}

TEST_F(BadInputCommand, HugeTimeStepNamesTheRealCause)
{
  const Result result = RunSmsm(Segment + "-o t.nii.gz --time-step 1e6 --iterations 30");
  EXPECT_EQ(result.exitCode, 0);
  EXPECT_TRUE(result.Says("lower the time step")) << result.output;
  EXPECT_FALSE(result.Says("raise the iteration cap or the damping")) << result.output;
  const Result small = RunSmsm(Segment + "-o t.nii.gz --time-step 1e-6 --iterations 30");
  EXPECT_TRUE(small.Says("raise the time step")) << small.output;
  std::remove((Folder() + "/t.nii.gz").c_str());
}
} // namespace

int
main(int argc, char ** argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  itksys::SystemTools::RemoveADirectory(Folder());
  return result;
}
