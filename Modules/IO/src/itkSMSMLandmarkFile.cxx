/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMLandmarkFile.h"

#include "itkMacro.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace itk
{
namespace
{
constexpr std::uintmax_t MaximumLandmarkFileBytes = 64u << 20;

bool
IsSeparator(char c)
{
  return c == ',' || c == ';' || c == '\t';
}

bool
IsSpace(char c)
{
  return c == ' ' || c == '\v' || c == '\f';
}

/** The fields of one line (comment removed); an empty field stands for two separators with nothing between
 * them, or a quote that is not closed. */
std::vector<std::string>
SplitFields(const std::string & line)
{
  std::vector<std::string> fields;
  const std::size_t        n = line.size();
  std::size_t              i = 0;
  const auto               skipSpaces = [&]() {
    while (i < n && IsSpace(line[i]))
    {
      ++i;
    }
  };
  skipSpaces();
  if (i < n && IsSeparator(line[i]))
  {
    fields.emplace_back(); // a leading separator: an empty first field
  }
  while (i < n)
  {
    if (IsSeparator(line[i]))
    {
      ++i;
      skipSpaces();
      if (i >= n)
      {
        break; // one trailing separator is allowed
      }
      if (IsSeparator(line[i]))
      {
        fields.emplace_back(); // nothing between two separators
        continue;
      }
    }
    if (line[i] == '"')
    {
      const auto close = line.find('"', i + 1);
      if (close == std::string::npos)
      {
        fields.emplace_back(); // an unclosed quote
        break;
      }
      fields.push_back(line.substr(i + 1, close - i - 1));
      i = close + 1;
      if (i < n && !IsSeparator(line[i]) && !IsSpace(line[i]))
      {
        fields.back().clear(); // characters right after the closing quote ("1"2)
      }
    }
    else
    {
      const std::size_t start = i;
      while (i < n && !IsSeparator(line[i]) && !IsSpace(line[i]))
      {
        ++i;
      }
      fields.push_back(line.substr(start, i - start));
    }
    skipSpaces();
  }
  return fields;
}

enum class NumberKind
{
  NotANumber,
  NonFinite,
  Finite
};

/** Whether the whole field is a decimal number (C locale), and whether it is a finite double. */
NumberKind
ParseNumber(std::string field, double & value)
{
  const auto begin = field.find_first_not_of(" \t");
  if (begin == std::string::npos)
  {
    return NumberKind::NotANumber;
  }
  field = field.substr(begin, field.find_last_not_of(" \t") - begin + 1);
  const char * first = field.data();
  const char * last = field.data() + field.size();
  if (*first == '+' && last - first > 1 && (first[1] == '.' || (first[1] >= '0' && first[1] <= '9')))
  {
    ++first; // std::from_chars does not take a leading '+'
  }
  const auto result = std::from_chars(first, last, value, std::chars_format::general);
  if (result.ptr != last)
  {
    return NumberKind::NotANumber;
  }
  if (result.ec == std::errc::result_out_of_range || !std::isfinite(value))
  {
    return NumberKind::NonFinite; // reads as a number, but is no usable coordinate
  }
  return result.ec == std::errc() ? NumberKind::Finite : NumberKind::NotANumber;
}

/** The line as shown in a message: control characters replaced, long lines shortened. */
std::string
Printable(const std::string & line)
{
  constexpr std::size_t maximumLength = 80;
  std::string           shown = line.substr(0, maximumLength);
  for (char & c : shown)
  {
    // Control characters and bytes outside printable ASCII (binary data, broken UTF-8) never reach a terminal.
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f)
    {
      c = '?';
    }
  }
  if (line.size() > maximumLength)
  {
    shown += "...";
  }
  return shown;
}
} // namespace

std::vector<Point<double, 3>>
ParseSMSMLandmarks(const std::string & text, const std::string & sourceName)
{
  std::vector<Point<double, 3>> points;
  std::size_t                   position = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0)
  {
    position = 3; // UTF-8 byte order mark
  }
  std::size_t lineNumber = 0;
  bool        firstContent = true;
  while (position < text.size())
  {
    const auto  end = text.find_first_of("\r\n", position);
    std::string line = text.substr(position, end == std::string::npos ? std::string::npos : end - position);
    if (end == std::string::npos)
    {
      position = text.size();
    }
    else
    {
      position = end + ((text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ? 2 : 1);
    }
    ++lineNumber;

    // A '#' outside double quotes starts a comment.
    bool inQuotes = false;
    for (std::size_t i = 0; i < line.size(); ++i)
    {
      if (line[i] == '"')
      {
        inQuotes = !inQuotes;
      }
      else if (line[i] == '#' && !inQuotes)
      {
        line.resize(i);
        break;
      }
    }
    if (line.find_first_not_of(" \t\v\f") == std::string::npos)
    {
      continue;
    }

    const auto fields = SplitFields(line);
    double     xyz[3] = { 0.0, 0.0, 0.0 };
    bool       ok = fields.size() == 3;
    bool       anyNumber = false;
    for (std::size_t k = 0; k < fields.size(); ++k)
    {
      double     value = 0.0;
      const auto kind = ParseNumber(fields[k], value);
      anyNumber = anyNumber || kind != NumberKind::NotANumber;
      if (kind != NumberKind::Finite)
      {
        ok = false;
      }
      else if (k < 3)
      {
        xyz[k] = value;
      }
    }
    if (!ok)
    {
      if (firstContent && !anyNumber)
      {
        firstContent = false; // a header line
        continue;
      }
      itkGenericExceptionMacro("Landmark file '" << sourceName << "', line " << lineNumber
                                                 << ": expected three numbers x,y,z (mm), found '" << Printable(line)
                                                 << "'.");
    }
    firstContent = false;
    if (points.size() >= SMSMMaximumNumberOfLandmarks)
    {
      itkGenericExceptionMacro("Landmark file '" << sourceName << "' holds more than " << SMSMMaximumNumberOfLandmarks
                                                 << " landmarks (line " << lineNumber
                                                 << "); a landmark file lists a few corresponding points, one x,y,z "
                                                    "line each. Check that this is the landmark file.");
    }
    Point<double, 3> p;
    p[0] = xyz[0];
    p[1] = xyz[1];
    p[2] = xyz[2];
    points.push_back(p);
  }
  if (points.empty())
  {
    itkGenericExceptionMacro("Landmark file '" << sourceName << "' holds no landmarks (x,y,z lines).");
  }
  return points;
}

std::vector<Point<double, 3>>
ReadSMSMLandmarks(const std::string & fileName)
{
  std::error_code error;
  const auto      status = std::filesystem::status(fileName, error);
  if (error || !std::filesystem::exists(status) || std::filesystem::is_directory(status))
  {
    itkGenericExceptionMacro("Cannot read landmark file '" << fileName << "': no such file or not readable.");
  }
  if (std::filesystem::is_regular_file(status))
  {
    const auto size = std::filesystem::file_size(fileName, error);
    if (!error && size > MaximumLandmarkFileBytes)
    {
      itkGenericExceptionMacro("Landmark file '" << fileName << "' is " << size << " bytes, more than any landmark "
                                                 << "file (at most " << SMSMMaximumNumberOfLandmarks
                                                 << " x,y,z lines); check that this is the landmark file.");
    }
  }
  std::ifstream in(fileName, std::ios::binary);
  if (!in)
  {
    itkGenericExceptionMacro("Cannot read landmark file '" << fileName << "': no such file or not readable.");
  }
  // Read in pieces, so that a stream without end (a device, a pipe) is refused at the size limit.
  std::string contents;
  char        buffer[65536];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0)
  {
    contents.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (contents.size() > MaximumLandmarkFileBytes)
    {
      itkGenericExceptionMacro("Landmark file '" << fileName << "' is more than " << MaximumLandmarkFileBytes
                                                 << " bytes, more than any landmark file (at most "
                                                 << SMSMMaximumNumberOfLandmarks
                                                 << " x,y,z lines); check that this is the landmark file.");
    }
  }
  if (in.bad())
  {
    itkGenericExceptionMacro("Cannot read landmark file '" << fileName << "': no such file or not readable.");
  }
  return ParseSMSMLandmarks(contents, fileName);
}

} // end namespace itk
