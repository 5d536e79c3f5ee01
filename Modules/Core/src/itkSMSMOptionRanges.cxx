/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMOptionRanges.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace itk
{
namespace
{
std::string
Short(double value)
{
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

std::string
Lower(std::string text)
{
  for (char & c : text)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return text;
}
} // namespace

const std::vector<SMSMOptionRange> &
SMSMOptionRanges()
{
  namespace r = SMSMRange;
  static const std::vector<SMSMOptionRange> table = {
    { "", "--threads", "generate", "threads", r::Threads },
    { "", "--threads", "segment", "threads", r::Threads },
    { "mark-regions", "--label", "", "", r::Label },
    { "mark-regions", "--min-component", "", "", r::MinimumComponent },
    { "phantom", "--seed", "phantom", "seed", r::Seed },
    { "demo", "--seed", "", "", r::Seed },
    { "phantom", "--size", "phantom", "size", r::PhantomSize },
    { "demo", "--size", "", "", r::DemoSize },
    { "phantom", "--spacing", "phantom", "spacing", r::Spacing },
    { "demo", "--spacing", "", "", r::Spacing },
    { "phantom", "--scale", "phantom", "scale", r::Scale },
    { "phantom", "--rotate", "phantom", "rotate", r::Angle },
    { "phantom", "--rotate-axis", "phantom", "rotate_axis", r::Translation },
    { "phantom", "--translate", "phantom", "translate", r::Translation },
    { "phantom", "--deform", "phantom", "deform", r::Deformation },
    { "phantom", "--defect", "phantom", "defect", r::DefectFraction },
    { "phantom", "--noise", "phantom", "noise", r::Noise },
    { "phantom", "--blur", "phantom", "blur", r::Blur },
    { "phantom", "--gaps", "phantom", "gaps", r::Gaps },
    { "render", "--width", "", "", r::PictureSize },
    { "render", "--height", "", "", r::PictureSize },
    { "render-slices", "--width", "", "", r::PictureSize },
    { "render-slices", "--height", "", "", r::PictureSize },
    { "render", "--background", "", "", r::Colour },
    { "render", "--azimuth", "", "", r::Angle },
    { "render", "--elevation", "", "", r::Angle },
  };
  return table;
}

std::string
SMSMRangeText(const SMSMNumberRange & range)
{
  return std::string(range.whole ? "a whole number in " : "a number in ") + (range.minimumOpen ? "(" : "[") +
         Short(range.minimum) + ", " + Short(range.maximum) + "]";
}

std::string
SMSMRangeProblem(double value, const SMSMNumberRange & range)
{
  if (!std::isfinite(value))
  {
    return Short(value) + " is not a finite number; give " + SMSMRangeText(range);
  }
  if (range.whole && value != std::floor(value))
  {
    return Short(value) + " is not a whole number; give " + SMSMRangeText(range);
  }
  const bool below = range.minimumOpen ? !(value > range.minimum) : !(value >= range.minimum);
  if (below || !(value <= range.maximum))
  {
    return Short(value) + " is out of range; give " + SMSMRangeText(range);
  }
  return {};
}

std::string
SMSMParseDecimal(const std::string & text, double & value)
{
  // Digits with an optional sign, point and exponent; strtod alone would also read hexadecimal ("0x10"), leading
  // spaces and words such as "infinity".
  const std::string lower = Lower(text);
  const std::size_t sign = (!lower.empty() && (lower[0] == '+' || lower[0] == '-')) ? 1 : 0;
  const std::string word = lower.substr(sign);
  if (word == "nan" || word == "inf" || word == "infinity")
  {
    value = std::strtod(text.c_str(), nullptr);
    return {};
  }
  std::size_t i = sign;
  std::size_t digits = 0;
  while (i < lower.size() && std::isdigit(static_cast<unsigned char>(lower[i])))
  {
    ++i;
    ++digits;
  }
  if (i < lower.size() && lower[i] == '.')
  {
    ++i;
    while (i < lower.size() && std::isdigit(static_cast<unsigned char>(lower[i])))
    {
      ++i;
      ++digits;
    }
  }
  bool valid = digits > 0;
  if (valid && i < lower.size() && lower[i] == 'e')
  {
    ++i;
    if (i < lower.size() && (lower[i] == '+' || lower[i] == '-'))
    {
      ++i;
    }
    std::size_t exponentDigits = 0;
    while (i < lower.size() && std::isdigit(static_cast<unsigned char>(lower[i])))
    {
      ++i;
      ++exponentDigits;
    }
    valid = exponentDigits > 0;
  }
  if (!valid || i != lower.size())
  {
    return "is not a decimal number";
  }
  errno = 0;
  value = std::strtod(text.c_str(), nullptr);
  if (errno == ERANGE && std::isinf(value))
  {
    return "is too large";
  }
  return {};
}

} // end namespace itk
