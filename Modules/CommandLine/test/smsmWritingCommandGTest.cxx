/*=========================================================================
 *
 *  StableMassSpringModels: writing outputs (a full disk), numbers, JSON and messages of the smsm program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// A full disk is simulated without LD_PRELOAD, as root too: the command runs in a child with RLIMIT_FSIZE set
// and SIGXFSZ ignored, so every write beyond the limit fails with EFBIG, as on a full file system.
#include "itkSMSMTestModels.h"
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <grp.h>
#include <string>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace
{
struct RunResult
{
  int         exitCode{ -1 };
  std::string out;
  std::string err;
};

struct RunOptions
{
  long        fileSizeLimit{ -1 }; // bytes; -1: none
  std::string stdoutFile;          // standard output into this file (else captured)
  bool        asNobody{ false };   // drop to uid/gid 65534 when running as root
};

std::string
ReadAll(int fd)
{
  std::string text;
  char        buffer[4096];
  for (;;)
  {
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n <= 0)
    {
      break;
    }
    text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

/** Runs smsm with the arguments (no shell) in `folder`. */
RunResult
RunSmsm(const std::vector<std::string> & arguments, const std::string & folder, const RunOptions & options = {})
{
  int out[2];
  int err[2];
  if (::pipe(out) != 0 || ::pipe(err) != 0)
  {
    return {};
  }
  const pid_t pid = ::fork();
  if (pid == 0)
  {
    if (::chdir(folder.c_str()) != 0)
    {
      ::_exit(126);
    }
    if (options.asNobody && ::geteuid() == 0)
    {
      if (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0)
      {
        ::_exit(125);
      }
    }
    if (!options.stdoutFile.empty())
    {
      const int fd = ::open(options.stdoutFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, STDOUT_FILENO);
    }
    else
    {
      ::dup2(out[1], STDOUT_FILENO);
    }
    ::dup2(err[1], STDERR_FILENO);
    ::close(out[0]);
    ::close(err[0]);
    if (options.fileSizeLimit >= 0)
    {
      std::signal(SIGXFSZ, SIG_IGN); // stays ignored across exec: a write beyond the limit fails with EFBIG
      struct rlimit limit;
      limit.rlim_cur = limit.rlim_max = static_cast<rlim_t>(options.fileSizeLimit);
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    std::vector<char *> argv;
    std::string         program = SMSM_EXECUTABLE;
    argv.push_back(&program[0]);
    std::vector<std::string> copies(arguments);
    for (std::string & a : copies)
    {
      argv.push_back(&a[0]);
    }
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  RunResult run;
  run.out = ReadAll(out[0]);
  run.err = ReadAll(err[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return run;
}

std::size_t
Lines(const std::string & text)
{
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

/** Names in a folder that a write left behind: temporary files and folders. */
std::vector<std::string>
Leftovers(const std::string & folder)
{
  std::vector<std::string> found;
  itksys::Directory        directory;
  directory.Load(folder);
  for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
  {
    const std::string name = directory.GetFile(i);
    if (name.rfind(".smsm-", 0) == 0 || name.rfind(".writing-", 0) == 0)
    {
      found.push_back(name);
    }
  }
  return found;
}

bool
Printable(const std::string & text)
{
  for (const char c : text)
  {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n') || u >= 0x7f)
    {
      return false;
    }
  }
  return true;
}

class SmsmWriting : public ::testing::Test
{
protected:
  static void
  SetUpTestSuite()
  {
    s_Folder = new itk::SMSMTest::TemporaryFolder("smsm-writing");
    const std::string & f = s_Folder->Path();
    ASSERT_EQ(RunSmsm({ "phantom", "lv", "-o", "ph", "--size", "24", "--spacing", "4", "-q" }, f).exitCode, 0);
    ASSERT_EQ(RunSmsm({ "generate", "ph/segmentation.nii.gz", "-o", "model.vtp", "-q" }, f).exitCode, 0);
  }
  static void
  TearDownTestSuite()
  {
    delete s_Folder;
    s_Folder = nullptr;
  }
  static std::string
  Folder()
  {
    return s_Folder->Path();
  }

  /** Runs the command with a file size limit: exit 1, one line naming the output and the limit, the existing
   * output (a file holding "old") unchanged, and no temporary file left. */
  static void
  ExpectFullDiskRefused(const std::vector<std::string> & arguments, const std::string & output, long limit)
  {
    const std::string path = Folder() + "/" + output;
    std::ofstream(path) << "old";
    const RunResult run = RunSmsm(arguments, Folder(), { limit, "", false });
    std::string     command;
    for (const std::string & a : arguments)
    {
      command += a + " ";
    }
    EXPECT_EQ(run.exitCode, 1) << command << run.err;
    EXPECT_EQ(Lines(run.err), 1u) << command << run.err;
    EXPECT_NE(run.err.find("smsm: error: Cannot write"), std::string::npos) << command << run.err;
    EXPECT_NE(run.err.find("'" + output + "'"), std::string::npos) << command << run.err;
    EXPECT_NE(run.err.find("file size limit"), std::string::npos) << command << run.err;
    EXPECT_EQ(itk::SMSMTest::ReadTextFile(path), "old") << command;
    EXPECT_TRUE(Leftovers(Folder()).empty()) << command << Leftovers(Folder()).front();
    std::remove(path.c_str());
  }

  static itk::SMSMTest::TemporaryFolder * s_Folder;
};
itk::SMSMTest::TemporaryFolder * SmsmWriting::s_Folder = nullptr;
} // namespace

TEST_F(SmsmWriting, FullDiskImagesAreRefusedInEveryFormat)
{
  for (const char * output : { "s.nii.gz", "s.nii", "s.mha", "s.nrrd", "s.mhd", "s.nhdr" })
  {
    ExpectFullDiskRefused(
      { "segment", "model.vtp", "ph/image.nii.gz", "-o", output, "--iterations", "3", "-q" }, output, 300);
  }
  // mark-regions and phantom write images too.
  ExpectFullDiskRefused({ "mark-regions", "ph/segmentation.nii.gz", "-o", "r.nii", "-q" }, "r.nii", 300);
}

TEST_F(SmsmWriting, FullDiskModelsPicturesAndJsonAreRefused)
{
  // The segmentation (a few hundred bytes) fits, the model does not.
  ExpectFullDiskRefused({ "segment",
                          "model.vtp",
                          "ph/image.nii.gz",
                          "-o",
                          "s.nii.gz",
                          "--output-model",
                          "deformed.vtp",
                          "--iterations",
                          "3",
                          "-q" },
                        "deformed.vtp",
                        4000);
  ExpectFullDiskRefused({ "generate", "ph/segmentation.nii.gz", "-o", "m2.vtp", "-q" }, "m2.vtp", 4000);
  ExpectFullDiskRefused(
    { "render-slices", "ph/image.nii.gz", "-o", "p.png", "--width", "64", "--height", "64", "-q" }, "p.png", 300);

  // JSON on standard output into a full file: exit 1 and a message, not a silently short file.
  const RunResult run = RunSmsm({ "info", "--json", "model.vtp" }, Folder(), { 100, Folder() + "/info.json", false });
  EXPECT_EQ(run.exitCode, 1) << run.err;
  EXPECT_EQ(Lines(run.err), 1u) << run.err;
  EXPECT_NE(run.err.find("smsm: error: cannot write to standard output"), std::string::npos) << run.err;
}

TEST_F(SmsmWriting, FullDiskPhantomFolderIsRemovedAgain)
{
  const RunResult run =
    RunSmsm({ "phantom", "lv", "-o", "newphantom", "--size", "16", "-q" }, Folder(), { 300, "", false });
  EXPECT_EQ(run.exitCode, 1) << run.err;
  EXPECT_EQ(Lines(run.err), 1u) << run.err;
  EXPECT_NE(run.err.find("file size limit"), std::string::npos) << run.err;
  EXPECT_FALSE(itksys::SystemTools::FileExists(Folder() + "/newphantom")) << run.err;
  EXPECT_TRUE(Leftovers(Folder()).empty());
}

TEST_F(SmsmWriting, WholeNumbersAreDecimal)
{
  // --seed 010 is ten, 1e1 is ten too; 0x10 is refused with a message naming the option.
  for (const char * text : { "010", "1e1", "10.0" })
  {
    const std::string dir = std::string("seed-") + text;
    const RunResult   run = RunSmsm({ "phantom", "lv", "-o", dir, "--size", "8", "--seed", text, "-q" }, Folder());
    ASSERT_EQ(run.exitCode, 0) << text << run.err;
    const std::string parameters = itk::SMSMTest::ReadTextFile(Folder() + "/" + dir + "/parameters.json");
    EXPECT_NE(parameters.find("\"seed\": \"10\""), std::string::npos) << text << parameters.substr(0, 200);
  }
  for (const char * text : { "0x10", " 5", "5 ", "1e", "ten", "--5", "1,5" })
  {
    const RunResult run = RunSmsm({ "phantom", "lv", "-o", "bad", "--size", "8", "--seed", text, "-q" }, Folder());
    EXPECT_EQ(run.exitCode, 2) << text << run.err;
    EXPECT_EQ(Lines(run.err), 1u) << text << run.err;
    EXPECT_NE(run.err.find("--seed"), std::string::npos) << text << run.err;
  }
  const RunResult hex =
    RunSmsm({ "segment", "model.vtp", "ph/image.nii.gz", "-o", "s.nii.gz", "--iterations", "0x10" }, Folder());
  EXPECT_EQ(hex.exitCode, 2);
  EXPECT_NE(hex.err.find("'0x10' is not a decimal number"), std::string::npos) << hex.err;
  // 1e3 is a whole number in range; 1e9 is out of range.
  const RunResult many =
    RunSmsm({ "segment", "model.vtp", "ph/image.nii.gz", "-o", "s.nii.gz", "--iterations", "1e1", "--json" }, Folder());
  EXPECT_EQ(many.exitCode, 0) << many.err;
  EXPECT_EQ(many.out.find("\"iterations\": 1") != std::string::npos, true) << many.out.substr(0, 300);
  const RunResult tooMany =
    RunSmsm({ "segment", "model.vtp", "ph/image.nii.gz", "-o", "s.nii.gz", "--iterations", "1e9" }, Folder());
  EXPECT_EQ(tooMany.exitCode, 2);
  EXPECT_NE(tooMany.err.find("1e+09 is out of range"), std::string::npos) << tooMany.err;
}

TEST_F(SmsmWriting, HugeSpacingIsRefusedAtReadTime)
{
  // A finite spacing beyond float32 (NRRD and MetaImage headers are text and can hold 1e300).
  const std::string nrrd = Folder() + "/huge.nrrd";
  {
    std::ofstream out(nrrd, std::ios::binary);
    out << "NRRD0004\ntype: unsigned char\ndimension: 3\nsizes: 2 2 2\nspacings: 1e300 1 1\nencoding: raw\n\n";
    out << std::string(8, '\1');
  }
  const std::string mha = Folder() + "/huge.mha";
  {
    std::ofstream out(mha, std::ios::binary);
    out << "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementSpacing = 1 1e300 1\nElementType = MET_UCHAR\n"
           "ElementDataFile = LOCAL\n";
    out << std::string(8, '\1');
  }
  for (const char * file : { "huge.nrrd", "huge.mha" })
  {
    const RunResult run = RunSmsm({ "evaluate", file, file }, Folder());
    EXPECT_EQ(run.exitCode, 1) << file << run.err;
    EXPECT_EQ(Lines(run.err), 1u) << run.err;
    EXPECT_NE(run.err.find(file), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("beyond 3.4e+38"), std::string::npos) << run.err;
  }
}

TEST_F(SmsmWriting, JsonIsValidAndQuietKeepsIt)
{
  // A model whose group name holds a terminal escape, a line break and a byte that is not UTF-8, with a
  // non-finite fidelity among its generation parameters.
  auto model = itk::SMSMTest::MakeOctahedronModel();
  model->GetGroup(0).name = std::string("evil\x1b[31m\nname\xff\xfe");
  model->SetGenerationParameter("generator.fidelity_dice", "nan");
  model->SetGenerationParameter("generator.segmentation_file", std::string("caf\xe9.nii.gz"));
  const std::string file = Folder() + "/evil.vtp";
  itk::WriteStableMassSpringModel(model, file);

  const RunResult text = RunSmsm({ "info", "evil.vtp", "-v" }, Folder());
  EXPECT_EQ(text.exitCode, 0) << text.err;
  EXPECT_TRUE(Printable(text.out)) << text.out;
  EXPECT_NE(text.out.find("'evil?[31m?name?"
                          "?'"),
            std::string::npos)
    << text.out;

  for (const std::vector<std::string> & arguments :
       { std::vector<std::string>{ "info", "--json", "evil.vtp" },
         std::vector<std::string>{ "info", "--json", "evil.vtp", "--quiet" },
         std::vector<std::string>{
           "--quiet", "evaluate", "ph/segmentation.nii.gz", "ph/segmentation.nii.gz", "--json" },
         std::vector<std::string>{
           "segment", "model.vtp", "ph/image.nii.gz", "-o", "s.nii.gz", "--iterations", "2", "--json", "-q" } })
  {
    const RunResult run = RunSmsm(arguments, Folder());
    ASSERT_EQ(run.exitCode, 0) << arguments[1] << run.err;
    ASSERT_FALSE(run.out.empty()) << arguments[1] << ": --quiet suppressed the JSON";
    const std::string json = Folder() + "/out.json";
    std::ofstream(json, std::ios::binary) << run.out;
    // A strict parser: UTF-8 only, no NaN or Infinity.
    const auto check = itk::SMSMTest::RunCommand(
      "python3 -c \"import json,sys; json.loads(open(sys.argv[1],'rb').read().decode('utf-8'), "
      "parse_constant=lambda c: sys.exit('not JSON: ' + c)); print('valid')\" '" +
        json + "'",
      Folder());
    EXPECT_EQ(check.exitCode, 0) << arguments[1] << check.output << run.out;
    EXPECT_NE(check.output.find("valid"), std::string::npos) << check.output;
  }
  const RunResult info = RunSmsm({ "info", "--json", "evil.vtp" }, Folder());
  EXPECT_NE(info.out.find("\"fidelity_dice\": null"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("caf\\ufffd.nii.gz"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("evil\\u001b[31m\\nname\\ufffd\\ufffd"), std::string::npos) << info.out;
}

TEST_F(SmsmWriting, MessagesWithoutPermissionAreOneLineAsAnotherUser)
{
  // CI runs as root, which reads everything: the commands run as nobody (uid 65534), for whom the files below
  // are unreadable and the folder "locked" is not writable (any other user is in the same position already).
  itk::SMSMTest::TemporaryFolder folder("smsm-permission");
  ::chmod(folder.Path().c_str(), 0777);
  const std::string & f = folder.Path();
  for (const char * name : { "model.vtp", "ph/image.nii.gz", "ph/segmentation.nii.gz" })
  {
    const std::string target = f + "/" + itksys::SystemTools::GetFilenameName(name);
    itksys::SystemTools::CopyFileAlways(Folder() + "/" + name, target);
    ::chmod(target.c_str(), 0000);
  }
  itksys::SystemTools::CopyFileAlways(Folder() + "/model.vtp", f + "/readable.vtp");
  ::chmod((f + "/readable.vtp").c_str(), 0644);
  itksys::SystemTools::CopyFileAlways(Folder() + "/ph/image.nii.gz", f + "/readable.nii.gz");
  ::chmod((f + "/readable.nii.gz").c_str(), 0644);
  ::mkdir((f + "/locked").c_str(), 0555);
  std::ofstream(f + "/landmarks.csv") << "a,0,0,0\n";
  ::chmod((f + "/landmarks.csv").c_str(), 0000);

  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
    { { "info", "model.vtp" }, "model.vtp" },
    { { "evaluate", "segmentation.nii.gz", "readable.nii.gz" }, "segmentation.nii.gz" },
    { { "generate", "segmentation.nii.gz", "-o", "m.vtp" }, "segmentation.nii.gz" },
    { { "mark-regions", "segmentation.nii.gz", "-o", "r.nii.gz" }, "segmentation.nii.gz" },
    { { "segment", "model.vtp", "readable.nii.gz", "-o", "s.nii.gz" }, "model.vtp" },
    { { "segment", "readable.vtp", "image.nii.gz", "-o", "s.nii.gz" }, "image.nii.gz" },
    { { "segment", "readable.vtp", "readable.nii.gz", "-o", "locked/s.nii.gz" }, "locked" },
    { { "render-slices", "image.nii.gz", "-o", "p.png" }, "image.nii.gz" },
    { { "render", "model.vtp", "-o", "p.png" }, "model.vtp" },
    { { "phantom", "lv", "-o", "locked/ph" }, "locked" },
  };
  for (const auto & c : cases)
  {
    const RunResult run = RunSmsm(c.first, f, { -1, "", true });
    if (run.exitCode == 125)
    {
      GTEST_SKIP() << "cannot change to user nobody here";
    }
    std::string command;
    for (const std::string & a : c.first)
    {
      command += a + " ";
    }
    EXPECT_EQ(run.exitCode, 1) << command << run.err;
    EXPECT_EQ(Lines(run.err), 1u) << command << run.err;
    EXPECT_TRUE(Printable(run.err)) << command << run.err;
    EXPECT_EQ(run.err.rfind("smsm: error: ", 0), 0u) << command << run.err;
    EXPECT_NE(run.err.find(c.second), std::string::npos) << command << run.err;
    EXPECT_NE(itksys::SystemTools::LowerCase(run.err).find("permission denied"), std::string::npos)
      << command << run.err;
    EXPECT_EQ(run.err.find("(0x"), std::string::npos) << command << run.err;
    EXPECT_EQ(run.err.find("ITK ERROR"), std::string::npos) << command << run.err;
  }
}
