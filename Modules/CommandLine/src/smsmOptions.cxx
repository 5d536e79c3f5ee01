/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmOptions.h"

#include "smsmCommand.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>

namespace smsm
{

std::string
ShortNumber(double value)
{
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

std::string
Printable(const std::string & text, std::size_t maxLength)
{
  std::string out;
  for (const char c : text)
  {
    if (out.size() >= maxLength)
    {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  return out;
}

std::string
RangeText(const NumberRange & range)
{
  return itk::SMSMRangeText(range);
}

CLI::Validator
InRange(const NumberRange & range)
{
  return CLI::Validator(
    [range](std::string & text) -> std::string {
      double            value = 0.0;
      const std::string syntax = itk::SMSMParseDecimal(text, value);
      if (!syntax.empty())
      {
        return "'" + Printable(text, 40) + "' " + syntax + "; give " + RangeText(range);
      }
      const std::string problem = itk::SMSMRangeProblem(value, range);
      if (problem.empty())
      {
        // CLI11 converts whole numbers from their digits (with base prefixes) and reals with strtod: give it the
        // value in a form both read exactly.
        char buffer[64];
        std::snprintf(buffer, sizeof(buffer), range.whole ? "%.0f" : "%.17g", value);
        text = buffer;
      }
      return problem;
    },
    RangeText(range));
}

void
CheckInRange(double value, const NumberRange & range, const std::string & option)
{
  const std::string problem = itk::SMSMRangeProblem(value, range);
  if (!problem.empty())
  {
    throw CLI::ValidationError(option, problem);
  }
}

double
PhysicalMemory()
{
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long pageSize = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && pageSize > 0 ? static_cast<double>(pages) * static_cast<double>(pageSize) : 0.0;
}

void
CheckMemory(double bytes, const std::string & what)
{
  const double memory = PhysicalMemory();
  if (memory > 0.0 && bytes > limits::MemoryShare * memory)
  {
    char buffer[512];
    std::snprintf(buffer,
                  sizeof(buffer),
                  "%s would need about %.3g GB of memory; the limit is %.0f%% of this machine's %.3g GB: "
                  "make it smaller",
                  what.c_str(),
                  bytes / 1e9,
                  100.0 * limits::MemoryShare,
                  memory / 1e9);
    throw CommandError(buffer);
  }
}

} // namespace smsm
