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
#include <sstream>

namespace itk
{

std::string
SMSMOneLineMessage(std::string text)
{
  // ITK prefixes exception descriptions with "ITK ERROR: " and often "ClassName(0x...): ", also where one message
  // is quoted inside another ("Cannot read model: ITK ERROR: StableMassSpringModel(0x55ab...): Invalid model").
  // The prefixes go wherever they are, and so does any other pointer address ("(0x55ab9c3e1210)", 8 or more hex
  // digits: a short "(0x10)" is part of the message).
  static const std::regex prefixes("(ITK |itk::)(ERROR|WARNING): |[A-Za-z_][A-Za-z0-9_:<>]*\\(0x[0-9A-Fa-f]{8,}\\): ");
  static const std::regex addresses(" ?\\(0x[0-9A-Fa-f]{8,}\\)");
  // Lines that only locate a source ("/usr/include/ITK-5.2/itkImageFileReader.hxx:123:") and NRRD's chain of
  // "[nrrd] nrrdLoad: trouble reading ..." lines say nothing to a user; the line that says what is wrong stays.
  static const std::regex location("^\\s*\\S+\\.(h|hxx|cxx|txx):[0-9]+:?\\s*$");
  static const std::regex trouble("^\\s*\\[[A-Za-z]+\\] [^ ]+: trouble ");
  std::istringstream      lines(text);
  std::string             joined;
  for (std::string line; std::getline(lines, line);)
  {
    if (!std::regex_search(line, location) && !std::regex_search(line, trouble))
    {
      joined += (joined.empty() ? "" : " ") + line;
    }
  }
  text = std::regex_replace(joined, prefixes, "");
  text = std::regex_replace(text, addresses, "");
  // One printable line: control and binary bytes become '?', runs of more than 20 digits (a huge number printed
  // in full) are cut, except inside a DICOM UID (digits and at least two single dots, at most 64 characters, which
  // the user must be able to copy), and the whole is at most 2000 characters (room for a list of UIDs).
  std::string clean;
  std::size_t digits = 0;
  std::size_t uidEnd = 0;
  for (std::size_t i = 0; i < text.size(); ++i)
  {
    const char c = text[i];
    const auto u = static_cast<unsigned char>(c);
    if (i >= uidEnd && std::isdigit(u) &&
        (i == 0 || (text[i - 1] != '.' && !std::isdigit(static_cast<unsigned char>(text[i - 1])))))
    {
      std::size_t end = i;
      std::size_t dots = 0;
      bool        single = true;
      while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.'))
      {
        if (text[end] == '.')
        {
          ++dots;
          single = single && end + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[end + 1]));
        }
        ++end;
      }
      if (dots >= 2 && single && end - i <= 64)
      {
        uidEnd = end;
      }
    }
    digits = std::isdigit(u) && i >= uidEnd ? digits + 1 : 0;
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
  text = clean.size() > 2000 ? clean.substr(0, 2000) + "..." : clean;
  while (!text.empty() && (text.back() == ' ' || text.back() == '.'))
  {
    text.pop_back();
  }
  return text;
}

std::string
SMSMOneLineWarning(std::string text)
{
  // "WARNING: In /path/file.hxx, line 170" (or ERROR, DEBUG) on a line of its own, then "ClassName (0x...): ".
  static const std::regex location("(WARNING|ERROR|DEBUG|Debug): In [^\\n]*, line [0-9]+\\s*");
  static const std::regex owner("^\\s*[A-Za-z_][A-Za-z0-9_:<>]* \\(0x[0-9A-Fa-f]+\\): ");
  text = std::regex_replace(text, location, "");
  text = std::regex_replace(text, owner, "");
  return SMSMOneLineMessage(text);
}

void
SMSMOneLineOutputWindow::SetCallback(CallbackType callback)
{
  const std::lock_guard<std::mutex> lock(m_Mutex);
  m_Callback = std::move(callback);
}

void
SMSMOneLineOutputWindow::DisplayText(const char * text)
{
  const std::string                 line = SMSMOneLineWarning(text == nullptr ? std::string() : std::string(text));
  const std::lock_guard<std::mutex> lock(m_Mutex);
  if (!line.empty() && m_Callback)
  {
    m_Callback(line);
  }
}

} // end namespace itk
