/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMMessage.h"

#include <algorithm>
#include <cctype>
#include <regex>

namespace itk
{

std::string
SMSMOneLineMessage(std::string text)
{
  // ITK prefixes exception descriptions with "ITK ERROR: " and often "ClassName(0x...): ", also where one message
  // is quoted inside another ("Cannot read model: ITK ERROR: StableMassSpringModel(0x55ab...): Invalid model").
  // The prefixes go wherever they are, and so does any other pointer address ("(0x55ab9c3e1210)", 8 or more hex
  // digits: a short "(0x10)" is part of the message).
  static const std::regex prefixes("ITK (ERROR|WARNING): |[A-Za-z_][A-Za-z0-9_:<>]*\\(0x[0-9A-Fa-f]{8,}\\): ");
  static const std::regex addresses(" ?\\(0x[0-9A-Fa-f]{8,}\\)");
  text = std::regex_replace(text, prefixes, "");
  text = std::regex_replace(text, addresses, "");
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
