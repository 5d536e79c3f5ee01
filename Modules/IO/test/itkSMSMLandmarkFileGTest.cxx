/*=========================================================================
 *
 *  StableMassSpringModels: landmark files (x,y,z per line)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMLandmarkFile.h"

#include "itkMacro.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace
{
using PointList = std::vector<itk::Point<double, 3>>;

PointList
Parse(const std::string & text)
{
  return itk::ParseSMSMLandmarks(text, "a.csv");
}

/** The exception's description without the "ITK ERROR: " that itkGenericExceptionMacro puts first. */
std::string
Description(const itk::ExceptionObject & e)
{
  const std::string description = e.GetDescription();
  const std::string prefix = "ITK ERROR: ";
  return description.compare(0, prefix.size(), prefix) == 0 ? description.substr(prefix.size()) : description;
}

/** The exception's description; fails the test when the text is accepted. */
std::string
Refusal(const std::string & text)
{
  try
  {
    const auto points = Parse(text);
    ADD_FAILURE() << "accepted " << points.size() << " landmarks from:\n" << text;
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cout << "refused: " << e.GetDescription() << std::endl;
    return Description(e);
  }
  return std::string();
}

void
ExpectPoints(const PointList & points, const std::vector<std::array<double, 3>> & expected)
{
  ASSERT_EQ(points.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      EXPECT_EQ(points[i][d], expected[i][d]) << "landmark " << i << ", coordinate " << d;
    }
  }
}

std::string
LineError(unsigned int line, const std::string & shown)
{
  return "Landmark file 'a.csv', line " + std::to_string(line) + ": expected three numbers x,y,z (mm), found '" +
         shown + "'.";
}

const std::string NoLandmarks = "Landmark file 'a.csv' holds no landmarks (x,y,z lines).";
} // namespace

TEST(SMSMLandmarkFile, ReadsSeparatorsHeadersCommentsAndLineEnds)
{
  const std::vector<std::array<double, 3>> expected = { { 1.5, -2.0, 3e-3 }, { 0.0, 40.0, -7.25 } };
  ExpectPoints(Parse("1.5,-2,3e-3\n0,40,-7.25\n"), expected);
  ExpectPoints(Parse("1.5,-2,3e-3\n0,40,-7.25"), expected); // no final line end
  ExpectPoints(Parse("x,y,z\r\n1.5;-2;3e-3\r\n0;40;-7.25\r\n"), expected);
  ExpectPoints(Parse("x_mm\ty_mm\tz_mm\r1.5\t-2\t3e-3\r0\t40\t-7.25\r"), expected); // old Mac line ends
  ExpectPoints(Parse("  1.5   -2  3e-3\n\n   \n0 40 -7.25\n"), expected);           // spaces, blank lines
  ExpectPoints(Parse("1.5, -2, 3e-3,\n+0 , +40 ,-7.25\n"), expected); // spaces, one trailing separator, '+'
  ExpectPoints(Parse("\"x\",\"y\",\"z\"\n\"1.5\",\"-2\",\"3e-3\"\n\"0\",40,\" -7.25 \"\n"), expected); // quotes
  ExpectPoints(Parse("# landmarks of the apex\n  # indented comment\nx,y,z # header\n1.5,-2,3e-3 # apex\n"
                     "0,40,-7.25#base\n"),
               expected);
  ExpectPoints(Parse("\xEF\xBB\xBFx,y,z\n1.5,-2,3e-3\n0,40,-7.25\n"), expected); // UTF-8 byte order mark
  ExpectPoints(Parse("1E2,.5,-0.0\n"), { { 100.0, 0.5, 0.0 } });
}

TEST(SMSMLandmarkFile, RefusesBadLinesWithTheirNumber)
{
  // What the CLI gave before the parser moved into the library, word for word.
  EXPECT_EQ(Refusal("x,y,z\n8,0,0\n-8,zero,0\n"), LineError(3, "-8,zero,0"));
  EXPECT_EQ(Refusal(""), NoLandmarks);
  EXPECT_EQ(Refusal("x,y,z\n# nothing\n\n"), NoLandmarks);
  EXPECT_EQ(Refusal("\r\n\r\n"), NoLandmarks);

  // Missing and extra columns, empty fields.
  EXPECT_EQ(Refusal("1,2,3\n4,5\n"), LineError(2, "4,5"));
  EXPECT_EQ(Refusal("1,2,3\n4,5,6,7\n"), LineError(2, "4,5,6,7"));
  EXPECT_EQ(Refusal("1,2,3\n4,,5,6\n"), LineError(2, "4,,5,6")); // an empty column is not skipped
  EXPECT_EQ(Refusal("1,2,3\n,4,5\n"), LineError(2, ",4,5"));
  EXPECT_EQ(Refusal("1,2,3\n4,5,6,,\n"), LineError(2, "4,5,6,,"));
  // A first line with a number in it is data, not a header.
  EXPECT_EQ(Refusal("1,2\n3,4,5\n"), LineError(1, "1,2"));
  EXPECT_EQ(Refusal("x,2,z\n3,4,5\n"), LineError(1, "x,2,z"));
  // Only one header line.
  EXPECT_EQ(Refusal("x,y,z\nmm,mm,mm\n1,2,3\n"), LineError(2, "mm,mm,mm"));

  // Numbers that are no coordinates: NaN, infinity, out of range, units, hexadecimal, bad quotes.
  EXPECT_EQ(Refusal("1,2,3\nnan,0,0\n"), LineError(2, "nan,0,0"));
  EXPECT_EQ(Refusal("NaN,0,0\n"), LineError(1, "NaN,0,0")); // a first line of non-finite numbers is no header
  EXPECT_EQ(Refusal("1,2,3\n0,inf,0\n"), LineError(2, "0,inf,0"));
  EXPECT_EQ(Refusal("1,2,3\n0,0,-Infinity\n"), LineError(2, "0,0,-Infinity"));
  EXPECT_EQ(Refusal("1,2,3\n1e400,0,0\n"), LineError(2, "1e400,0,0"));
  EXPECT_EQ(Refusal("1,2,3\n3mm,0,0\n"), LineError(2, "3mm,0,0"));
  EXPECT_EQ(Refusal("1,2,3\n0x10,0,0\n"), LineError(2, "0x10,0,0"));
  EXPECT_EQ(Refusal("1,2,3\n\"1\"2,0,0\n"), LineError(2, "\"1\"2,0,0"));
  EXPECT_EQ(Refusal("1,2,3\n\"1,0,0\n"), LineError(2, "\"1,0,0"));
  EXPECT_EQ(Refusal(std::string("1,2,3\n1,2,3\0\n", 13)), LineError(2, "1,2,3?"));

  // Line numbers count "\r\n" as one line end and "\r" alone as one.
  EXPECT_EQ(Refusal("x,y,z\r\n1,2,3\r\n\r\n1,2\r\n"), LineError(4, "1,2"));
  EXPECT_EQ(Refusal("1,2,3\r1,2,3\r\r1,2\r"), LineError(4, "1,2"));

  // A long line is shortened in the message.
  const std::string longLine(200, '7');
  EXPECT_EQ(Refusal("1,2,3\n" + longLine + "\n"), LineError(2, std::string(80, '7') + "..."));
}

TEST(SMSMLandmarkFile, RefusesHugeCounts)
{
  std::string text;
  text.reserve(6 * (itk::SMSMMaximumNumberOfLandmarks + 1));
  for (std::size_t i = 0; i < itk::SMSMMaximumNumberOfLandmarks; ++i)
  {
    text += "1,2,3\n";
  }
  const auto points = Parse(text);
  EXPECT_EQ(points.size(), itk::SMSMMaximumNumberOfLandmarks);
  text += "# one more\n4,5,6\n";
  EXPECT_EQ(Refusal(text),
            "Landmark file 'a.csv' holds more than 100000 landmarks (line 100002); a landmark file "
            "lists a few corresponding points, one x,y,z line each. Check that this is the landmark "
            "file.");
}

TEST(SMSMLandmarkFile, ReadsFiles)
{
  const std::string folder = std::string(testing::TempDir()) + "smsm-landmarks-" + std::to_string(getpid());
  ASSERT_EQ(system(("mkdir -p '" + folder + "'").c_str()), 0);
  const std::string file = folder + "/pairs.csv";
  {
    std::ofstream out(file, std::ios::binary);
    out << "x,y,z\r\n8,0,0\r\n-8,0.5,0\r\n";
  }
  ExpectPoints(itk::ReadSMSMLandmarks(file), { { 8.0, 0.0, 0.0 }, { -8.0, 0.5, 0.0 } });
  {
    std::ofstream out(file, std::ios::binary);
    out << "x,y,z\n8,0,0\n-8,zero,0\n";
  }
  try
  {
    itk::ReadSMSMLandmarks(file);
    ADD_FAILURE() << "bad file accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_EQ(Description(e),
              "Landmark file '" + file + "', line 3: expected three numbers x,y,z (mm), found '-8,zero,0'.");
  }
  for (const std::string & missing : { folder + "/missing.csv", folder })
  {
    try
    {
      itk::ReadSMSMLandmarks(missing);
      ADD_FAILURE() << "read " << missing;
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_EQ(Description(e), "Cannot read landmark file '" + missing + "': no such file or not readable.");
    }
  }
  std::remove(file.c_str());
  std::remove(folder.c_str());
}
