/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMTransformFileCheck.h"

#include "itkMacro.h"
#include "itkMatrixOffsetTransformBase.h"
#include "itkObjectFactoryBase.h"
#include "itkTransformBase.h"
#include "itkTransformFactoryBase.h"
#include "itkTranslationTransform.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace itk
{
namespace
{
std::string
Trim(const std::string & s)
{
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos)
  {
    return std::string();
  }
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

/** The numbers after a "Key:" prefix; throws when a value is not a finite number. */
std::vector<double>
ParseValues(const std::string & values, const std::string & sourceName, std::size_t lineNumber)
{
  std::vector<double> result;
  std::size_t         i = 0;
  while (i < values.size())
  {
    while (i < values.size() && (values[i] == ' ' || values[i] == '\t' || values[i] == '\r'))
    {
      ++i;
    }
    if (i >= values.size())
    {
      break;
    }
    const std::size_t start = i;
    while (i < values.size() && values[i] != ' ' && values[i] != '\t' && values[i] != '\r')
    {
      ++i;
    }
    const std::string token = values.substr(start, i - start);
    char *            end = nullptr;
    errno = 0;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    {
      itkGenericExceptionMacro("Transform file '" << sourceName << "', line " << lineNumber << ": '" << token
                                                  << "' is not a finite number.");
    }
    result.push_back(v);
  }
  return result;
}
} // namespace

void
SMSMCheckTextTransformFile(const std::string & text, const std::string & sourceName)
{
  if (text.compare(0, 23, "#Insight Transform File") != 0)
  {
    return;
  }
  static const bool registered = []() {
    TransformFactoryBase::RegisterDefaultTransforms();
    return true;
  }();
  (void)registered;
  std::istringstream in(text);
  std::string        line;
  std::size_t        lineNumber = 0;
  // Expected parameter count of the current transform; 0 = not fixed (composite, B-spline, fields).
  std::size_t expected = 0;
  bool        haveTransform = false;
  while (std::getline(in, line))
  {
    ++lineNumber;
    for (const char c : line)
    {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 && c != '\t' && c != '\r')
      {
        itkGenericExceptionMacro("Transform file '" << sourceName << "', line " << lineNumber
                                                    << " holds a control character; the file is corrupt.");
      }
    }
    const auto colon = line.find(':');
    if (line.empty() || line[0] == '#' || colon == std::string::npos)
    {
      continue;
    }
    const std::string key = Trim(line.substr(0, colon));
    const std::string value = line.substr(colon + 1);
    if (key == "Transform")
    {
      const std::string    name = Trim(value);
      LightObject::Pointer instance = ObjectFactoryBase::CreateInstance(name.c_str());
      auto *               transform = dynamic_cast<TransformBaseTemplate<double> *>(instance.GetPointer());
      if (transform == nullptr)
      {
        itkGenericExceptionMacro("Transform file '" << sourceName << "', line " << lineNumber << ": '" << name
                                                    << "' is not a transform ITK knows (of doubles).");
      }
      expected = 0;
      if (dynamic_cast<MatrixOffsetTransformBase<double, 3, 3> *>(transform) != nullptr ||
          dynamic_cast<TranslationTransform<double, 3> *>(transform) != nullptr)
      {
        expected = transform->GetNumberOfParameters();
      }
      haveTransform = true;
    }
    else if (key == "Parameters" || key == "FixedParameters")
    {
      if (!haveTransform)
      {
        itkGenericExceptionMacro("Transform file '" << sourceName << "', line " << lineNumber << ": " << key
                                                    << " before any Transform: line.");
      }
      const std::vector<double> values = ParseValues(value, sourceName, lineNumber);
      if (key == "Parameters" && expected > 0 && values.size() != expected)
      {
        itkGenericExceptionMacro("Transform file '" << sourceName << "', line " << lineNumber << ": " << values.size()
                                                    << " parameters, but the transform has " << expected << ".");
      }
    }
  }
}

} // end namespace itk
