/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMMessage.h"

#include <algorithm>
#include <cctype>

namespace itk
{

std::string
SMSMOneLineMessage(std::string text)
{
  // ITK prefixes exception descriptions with "ITK ERROR: " and often "ClassName(0x...): ".
  const std::string prefix = "ITK ERROR: ";
  if (text.compare(0, prefix.size(), prefix) == 0)
  {
    text.erase(0, prefix.size());
  }
  const auto open = text.find("(0x");
  const auto close = text.find("): ");
  if (open != std::string::npos && close != std::string::npos && open < close && text.find(' ') > open)
  {
    text.erase(0, close + 3);
  }
  std::replace(text.begin(), text.end(), '\n', ' ');
  // One printable line: control and binary bytes become '?', runs of more than 20 digits (a huge number printed
  // in full) are cut, and the whole is at most 600 characters.
  std::string clean;
  std::size_t digits = 0;
  for (const char c : text)
  {
    const auto u = static_cast<unsigned char>(c);
    digits = std::isdigit(u) ? digits + 1 : 0;
    if (digits == 21)
    {
      clean += "...";
    }
    if (digits > 20)
    {
      continue;
    }
    clean += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  text = clean.size() > 600 ? clean.substr(0, 600) + "..." : clean;
  while (!text.empty() && (text.back() == ' ' || text.back() == '.'))
  {
    text.pop_back();
  }
  return text;
}

} // end namespace itk
