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
  return std::string(range.whole ? "a whole number in " : "a number in ") + (range.minimumOpen ? "(" : "[") +
         ShortNumber(range.minimum) + ", " + ShortNumber(range.maximum) + "]";
}

namespace
{
/** Empty when the value is acceptable, else what is wrong. */
std::string
Problem(double value, const NumberRange & range)
{
  if (!std::isfinite(value))
  {
    return ShortNumber(value) + " is not a finite number; give " + RangeText(range);
  }
  if (range.whole && value != std::floor(value))
  {
    return ShortNumber(value) + " is not a whole number; give " + RangeText(range);
  }
  const bool below = range.minimumOpen ? !(value > range.minimum) : !(value >= range.minimum);
  if (below || !(value <= range.maximum))
  {
    return ShortNumber(value) + " is out of range; give " + RangeText(range);
  }
  return {};
}
} // namespace

CLI::Validator
InRange(const NumberRange & range)
{
  return CLI::Validator(
    [range](std::string & text) -> std::string {
      const char * begin = text.c_str();
      char *       end = nullptr;
      errno = 0;
      const double value = std::strtod(begin, &end);
      if (text.empty() || end == begin || *end != '\0')
      {
        return "'" + Printable(text, 40) + "' is not a number; give " + RangeText(range);
      }
      if (errno == ERANGE && std::isinf(value))
      {
        return "'" + Printable(text, 40) + "' is too large; give " + RangeText(range);
      }
      const std::string problem = Problem(value, range);
      if (problem.empty() && range.whole)
      {
        // CLI11 converts whole numbers from their digits; "1e3" would not convert.
        char buffer[64];
        std::snprintf(buffer, sizeof(buffer), "%.0f", value);
        text = buffer;
      }
      return problem;
    },
    RangeText(range));
}

void
CheckInRange(double value, const NumberRange & range, const std::string & option)
{
  const std::string problem = Problem(value, range);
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
static_assert(smsm::range::SurfaceFaces.maximum == smsm::limits::MaximumSurfaceFaces, "one face limit");
