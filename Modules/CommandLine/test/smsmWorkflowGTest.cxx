/*=========================================================================
 *
 *  StableMassSpringModels: the Snakemake cohort workflow (Workflow/Snakefile) on three phantoms
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Makes a sample and three small left-ventricle phantoms with smsm phantom, runs the workflow locally with
// `snakemake --cores 2` in a temporary folder, and checks the cohort table: one row per image, with Dice and
// 95% Hausdorff against the phantoms' ground truth. Skipped (with the reason) only when snakemake is missing.
#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace
{
int
RunShell(const std::string & command, const std::string & log)
{
  const std::string full = command + " > \"" + log + "\" 2>&1";
  const int         status = std::system(full.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string
ReadText(const std::string & path)
{
  std::ifstream      in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string>
SplitCSV(const std::string & line)
{
  std::vector<std::string> fields;
  std::stringstream        in(line);
  std::string              field;
  while (std::getline(in, field, ','))
  {
    // CSV files may end their lines with \r\n (Python's csv module does by default).
    if (!field.empty() && field.back() == '\r')
    {
      field.pop_back();
    }
    fields.push_back(field);
  }
  if (!line.empty() && line.back() == ',')
  {
    fields.emplace_back();
  }
  return fields;
}

std::string
SourceDirectory()
{
  // SMSM_TEST_DATA_DIR is Modules/CommandLine/test/Input.
  std::string root = itksys::SystemTools::CollapseFullPath(std::string(SMSM_TEST_DATA_DIR) + "/../../../..");
  if (!itksys::SystemTools::FileExists(root + "/Workflow/Snakefile", true))
  {
    root = itksys::SystemTools::CollapseFullPath(itksys::SystemTools::GetFilenamePath(__FILE__) + "/../../..");
  }
  return root;
}

class Workflow : public ::testing::Test
{
protected:
  void
  SetUp() override
  {
    m_Directory = itksys::SystemTools::GetCurrentWorkingDirectory() + "/smsm-workflow-" +
                  std::to_string(static_cast<long>(::getpid()));
    itksys::SystemTools::RemoveADirectory(m_Directory);
    ASSERT_TRUE(itksys::SystemTools::MakeDirectory(m_Directory));
  }
  void
  TearDown() override
  {
    if (!::testing::Test::HasFailure())
    {
      itksys::SystemTools::RemoveADirectory(m_Directory);
    }
    else
    {
      std::cout << "kept " << m_Directory << " for inspection" << std::endl;
    }
  }
  std::string m_Directory;
};
} // namespace

TEST_F(Workflow, SegmentsAndEvaluatesThreePhantoms)
{
  if (RunShell("snakemake --version", m_Directory + "/snakemake-version.txt") != 0)
  {
    GTEST_SKIP() << "snakemake is not installed (Debian: apt-get install snakemake); the cohort workflow "
                    "cannot run";
  }
  std::cout << "snakemake " << ReadText(m_Directory + "/snakemake-version.txt");
  const std::string smsm = std::string("\"") + SMSM_EXECUTABLE + "\"";
  const std::string snakefile = SourceDirectory() + "/Workflow/Snakefile";
  ASSERT_TRUE(itksys::SystemTools::FileExists(snakefile, true)) << snakefile;

  // The sample (seed 1) and the cohort (seeds 2 to 4), with the phantoms' ground truth as references.
  const std::string log = m_Directory + "/phantom.log";
  ASSERT_EQ(RunShell(smsm + " phantom lv -o \"" + m_Directory + "/sample\" --size 48 --spacing 3 --seed 1 -q", log), 0)
    << ReadText(log);
  for (int seed = 2; seed <= 4; ++seed)
  {
    const std::string dir = m_Directory + "/cohort/lv" + std::to_string(seed);
    ASSERT_EQ(
      RunShell(smsm + " phantom lv -o \"" + dir + "\" --size 48 --spacing 3 --seed " + std::to_string(seed) + " -q",
               log),
      0)
      << ReadText(log);
  }
  {
    std::ofstream config(m_Directory + "/config.yaml");
    config << "smsm: " << SMSM_EXECUTABLE << "\n"
           << "sample:\n  segmentation: sample/segmentation.nii.gz\n  image: sample/image.nii.gz\n"
           << "images: cohort/{name}/image.nii.gz\n"
           << "references: cohort/{name}/segmentation.nii.gz\n"
           << "output: results\n"
           << "threads: 1\n";
  }

  const std::string snakemake = "snakemake --snakefile \"" + snakefile + "\" --configfile \"" + m_Directory +
                                "/config.yaml\" --directory \"" + m_Directory + "\" --cores 2";
  const std::string runLog = m_Directory + "/snakemake.log";
  const int         status = RunShell(snakemake, runLog);
  const std::string runText = ReadText(runLog);
  std::cout << runText.substr(runText.size() > 3000 ? runText.size() - 3000 : 0) << std::endl;
  ASSERT_EQ(status, 0) << "the workflow failed; logs of each step are in " << m_Directory << "/results/logs";

  // One row per image, with every column filled (all three have a reference).
  std::ifstream table(m_Directory + "/results/statistics.csv");
  ASSERT_TRUE(table.good());
  std::string header;
  std::getline(table, header);
  const std::vector<std::string>     columns = SplitCSV(header);
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < columns.size(); ++i)
  {
    column[columns[i]] = i;
  }
  for (const char * name : { "image",
                             "iterations",
                             "converged",
                             "status",
                             "quality",
                             "review",
                             "placement",
                             "placement_trusted",
                             "placement_mutual_information",
                             "seconds",
                             "voxels",
                             "volume_mm3",
                             "dice",
                             "hausdorff95_mm" })
  {
    ASSERT_EQ(column.count(name), 1u) << "column " << name << " missing from: " << header;
  }
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(table, line);)
  {
    if (!line.empty())
    {
      rows.push_back(SplitCSV(line));
    }
  }
  ASSERT_EQ(rows.size(), 3u);
  // The cohort's index page: every image, linked to its report (which exists), the lowest quality score first.
  {
    const std::string                           index = ReadText(m_Directory + "/results/index.html");
    std::vector<std::pair<std::size_t, double>> order;
    for (const auto & row : rows)
    {
      const std::string name = row[column["image"]];
      EXPECT_TRUE(itksys::SystemTools::FileExists(m_Directory + "/results/reports/" + name + ".html", true)) << name;
      const std::size_t at = index.find("<a href=\"reports/" + name + ".html\">" + name + "</a>");
      ASSERT_NE(at, std::string::npos) << name << " has no link in index.html";
      order.emplace_back(at, std::atof(row[column["quality"]].c_str()));
    }
    std::sort(order.begin(), order.end());
    for (std::size_t i = 1; i < order.size(); ++i)
    {
      EXPECT_LE(order[i - 1].second, order[i].second) << "index.html is not sorted by the quality score";
    }
  }
  for (std::size_t r = 0; r < rows.size(); ++r)
  {
    const auto & row = rows[r];
    ASSERT_EQ(row.size(), columns.size());
    EXPECT_EQ(row[column["image"]], "lv" + std::to_string(r + 2));
    const double dice = std::atof(row[column["dice"]].c_str());
    const double h95 = std::atof(row[column["hausdorff95_mm"]].c_str());
    const double voxels = std::atof(row[column["voxels"]].c_str());
    const double volume = std::atof(row[column["volume_mm3"]].c_str());
    std::cout << row[column["image"]] << ": Dice " << dice << ", Hausdorff95 " << h95 << " mm, "
              << row[column["iterations"]] << " iterations, converged " << row[column["converged"]] << ", "
              << row[column["seconds"]] << " s, " << voxels << " voxels, " << volume << " mm^3" << std::endl;
    EXPECT_FALSE(row[column["dice"]].empty());
    EXPECT_GT(dice, 0.0) << "the segmentation does not overlap the ground truth at all";
    EXPECT_LE(dice, 1.0);
    EXPECT_TRUE(std::isfinite(h95));
    EXPECT_GE(h95, 0.0);
    EXPECT_GT(voxels, 0.0);
    // 3 mm voxels: 27 mm^3 each.
    EXPECT_NEAR(volume, 27.0 * voxels, 1e-6 * volume + 1e-3);
    EXPECT_GT(std::atof(row[column["iterations"]].c_str()), 0.0);
    // The quality score is there, in [0, 1], and its review flag agrees with it.
    const double quality = std::atof(row[column["quality"]].c_str());
    EXPECT_FALSE(row[column["quality"]].empty());
    EXPECT_GE(quality, 0.0);
    EXPECT_LE(quality, 1.0);
    EXPECT_EQ(row[column["review"]], quality < 0.5 ? "true" : "false");
    EXPECT_FALSE(row[column["status"]].empty());
    // An automatic placement reports its mutual information as smsm segment prints it (positive).
    if (row[column["placement"]] == "auto")
    {
      EXPECT_GT(std::atof(row[column["placement_mutual_information"]].c_str()), 0.0) << row[column["image"]];
    }
  }

  // The model was built once, and a second run has nothing to do.
  EXPECT_TRUE(itksys::SystemTools::FileExists(m_Directory + "/results/model.vtp", true));
  ASSERT_EQ(RunShell(snakemake + " --dry-run", runLog), 0) << ReadText(runLog);
  EXPECT_NE(ReadText(runLog).find("Nothing to be done"), std::string::npos) << ReadText(runLog);
}

namespace
{
/** The rows of a CSV file (RFC 4180: quoted fields may hold commas, quotes and line breaks). */
std::vector<std::vector<std::string>>
ParseCSV(const std::string & text)
{
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string>              row;
  std::string                           field;
  bool                                  quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i)
  {
    const char c = text[i];
    if (quoted)
    {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
      {
        field += '"';
        ++i;
      }
      else if (c == '"')
      {
        quoted = false;
      }
      else
      {
        field += c;
      }
    }
    else if (c == '"')
    {
      quoted = true;
    }
    else if (c == ',')
    {
      row.push_back(field);
      field.clear();
    }
    else if (c == '\n')
    {
      row.push_back(field);
      field.clear();
      rows.push_back(row);
      row.clear();
    }
    else if (c != '\r')
    {
      field += c;
    }
  }
  return rows;
}

/** Files anywhere below the folder whose name starts with the prefix. */
std::vector<std::string>
FindFiles(const std::string & folder, const std::string & prefix)
{
  std::vector<std::string> found;
  itksys::Directory        directory;
  directory.Load(folder);
  for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
  {
    const std::string name = directory.GetFile(i);
    if (name == "." || name == "..")
    {
      continue;
    }
    const std::string path = folder + "/" + name;
    if (name.rfind(prefix, 0) == 0)
    {
      found.push_back(path);
    }
    if (itksys::SystemTools::FileIsDirectory(path) && !itksys::SystemTools::FileIsSymlink(path))
    {
      const auto below = FindFiles(path, prefix);
      found.insert(found.end(), below.begin(), below.end());
    }
  }
  return found;
}
} // namespace

TEST_F(Workflow, HostileNamesAndBadImagesDoNotBreakTheCohort)
{
  if (RunShell("snakemake --version", m_Directory + "/snakemake-version.txt") != 0)
  {
    GTEST_SKIP() << "snakemake is not installed (Debian: apt-get install snakemake); the cohort workflow "
                    "cannot run";
  }
  const std::string smsm = std::string("\"") + SMSM_EXECUTABLE + "\"";
  const std::string snakefile = SourceDirectory() + "/Workflow/Snakefile";
  const std::string log = m_Directory + "/phantom.log";
  ASSERT_EQ(RunShell(smsm + " phantom lv -o \"" + m_Directory + "/sample\" --size 32 --spacing 4 --seed 1 -q", log), 0)
    << ReadText(log);
  ASSERT_EQ(RunShell(smsm + " phantom lv -o \"" + m_Directory + "/patient\" --size 32 --spacing 4 --seed 2 -q", log), 0)
    << ReadText(log);
  ASSERT_TRUE(itksys::SystemTools::MakeDirectory(m_Directory + "/images"));
  ASSERT_TRUE(itksys::SystemTools::MakeDirectory(m_Directory + "/references"));
  const std::string image = ReadText(m_Directory + "/patient/image.nii.gz");
  const std::string reference = ReadText(m_Directory + "/patient/segmentation.nii.gz");
  ASSERT_GT(image.size(), 1000u);
  // Names that would run a command if a shell saw them; each would create a file starting with PWNED.
  const std::vector<std::string> hostile = {
    "x' || touch PWNED1 || '",
    "$(touch PWNED2) `touch PWNED3` and spaces",
    "-o \"; touch PWNED4; \"",
  };
  // Snakemake itself cannot pass a name with a line break to a job: it gets a row saying so.
  const std::string lineBreak = "line\nbreak; touch PWNED5";
  std::ofstream(m_Directory + "/images/" + lineBreak + ".nii.gz", std::ios::binary) << image;
  const std::vector<std::string> good = { "plain" };
  for (const std::string & name : good)
  {
    std::ofstream(m_Directory + "/images/" + name + ".nii.gz", std::ios::binary) << image;
  }
  for (const std::string & name : hostile)
  {
    std::ofstream(m_Directory + "/images/" + name + ".nii.gz", std::ios::binary) << image;
    std::ofstream(m_Directory + "/references/" + name + ".nii.gz", std::ios::binary) << reference;
  }
  // A truncated image and a file that is not an image at all.
  std::ofstream(m_Directory + "/images/truncated.nii.gz", std::ios::binary) << image.substr(0, image.size() / 2);
  std::ofstream(m_Directory + "/images/notes.nii.gz") << "these are my notes, not an image\n";
  {
    std::ofstream config(m_Directory + "/config.yaml");
    config << "smsm: " << SMSM_EXECUTABLE << "\n"
           << "sample:\n  segmentation: sample/segmentation.nii.gz\n  image: sample/image.nii.gz\n"
           << "images: images/{name}.nii.gz\n"
           << "references: references/{name}.nii.gz\n"
           << "output: results\n"
           << "segment_options: \"--iterations 30\"\n"
           << "threads: 1\n";
  }
  const std::string snakemake = "snakemake --snakefile \"" + snakefile + "\" --configfile \"" + m_Directory +
                                "/config.yaml\" --directory \"" + m_Directory + "\" --cores 2";
  const std::string runLog = m_Directory + "/snakemake.log";
  const int         status = RunShell(snakemake, runLog);
  const std::string runText = ReadText(runLog);
  ASSERT_EQ(status, 0) << runText.substr(runText.size() > 4000 ? runText.size() - 4000 : 0);

  // Nothing in a name was executed.
  EXPECT_TRUE(FindFiles(m_Directory, "PWNED").empty()) << FindFiles(m_Directory, "PWNED").front();

  // Every image has its row: the good ones segmented (and evaluated where a reference exists), the bad ones with
  // their error.
  const auto rows = ParseCSV(ReadText(m_Directory + "/results/statistics.csv"));
  ASSERT_FALSE(rows.empty());
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < rows[0].size(); ++i)
  {
    column[rows[0][i]] = i;
  }
  ASSERT_EQ(column.count("error"), 1u);
  std::map<std::string, std::vector<std::string>> byName;
  for (std::size_t r = 1; r < rows.size(); ++r)
  {
    ASSERT_EQ(rows[r].size(), rows[0].size());
    byName[rows[r][column["image"]]] = rows[r];
  }
  EXPECT_EQ(byName.size(), good.size() + hostile.size() + 3);
  ASSERT_EQ(byName.count(lineBreak), 1u);
  EXPECT_NE(byName[lineBreak][column["error"]].find("line break"), std::string::npos);
  for (const std::string & name : hostile)
  {
    ASSERT_EQ(byName.count(name), 1u) << name;
    const auto & row = byName[name];
    EXPECT_EQ(row[column["error"]], "") << name;
    EXPECT_GT(std::atof(row[column["voxels"]].c_str()), 0.0) << name;
    EXPECT_GT(std::atof(row[column["dice"]].c_str()), 0.0) << name;
    EXPECT_TRUE(itksys::SystemTools::FileExists(m_Directory + "/results/segmentations/" + name + ".nii.gz", true));
  }
  ASSERT_EQ(byName.count("plain"), 1u);
  EXPECT_EQ(byName["plain"][column["error"]], "");
  EXPECT_GT(std::atof(byName["plain"][column["voxels"]].c_str()), 0.0);
  for (const char * bad : { "truncated", "notes" })
  {
    ASSERT_EQ(byName.count(bad), 1u) << bad;
    const std::string error = byName[bad][column["error"]];
    EXPECT_EQ(error.rfind("segment: error: ", 0), 0u) << bad << ": " << error;
    EXPECT_NE(error.find(std::string(bad) + ".nii.gz"), std::string::npos) << error;
    EXPECT_EQ(byName[bad][column["voxels"]], "") << bad;
    EXPECT_FALSE(itksys::SystemTools::FileExists(m_Directory + "/results/segmentations/" + bad + ".nii.gz"));
  }
  EXPECT_NE(byName["truncated"][column["error"]].find("truncated"), std::string::npos)
    << byName["truncated"][column["error"]];
}
