/*=========================================================================
 *
 *  StableMassSpringModels: the Snakemake cohort workflow (Workflow/Snakefile) on three phantoms
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Makes a sample and three small left-ventricle phantoms with smsm phantom, runs the workflow locally with
// `snakemake --cores 2` in a temporary folder, and checks the cohort table: one row per image, with Dice and
// 95% Hausdorff against the phantoms' ground truth. Skipped (with the reason) only when snakemake is missing.
#include "itksys/SystemTools.hxx"

#include <gtest/gtest.h>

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
  for (const char * name :
       { "image", "iterations", "converged", "seconds", "voxels", "volume_mm3", "dice", "hausdorff95_mm" })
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
  }

  // The model was built once, and a second run has nothing to do.
  EXPECT_TRUE(itksys::SystemTools::FileExists(m_Directory + "/results/model.vtp", true));
  ASSERT_EQ(RunShell(snakemake + " --dry-run", runLog), 0) << ReadText(runLog);
  EXPECT_NE(ReadText(runLog).find("Nothing to be done"), std::string::npos) << ReadText(runLog);
}
