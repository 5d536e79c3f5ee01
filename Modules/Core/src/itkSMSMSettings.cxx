/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSettings.h"

#include "itkMacro.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace itk
{
namespace
{
std::string
Lower(std::string text)
{
  for (char & c : text)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return text;
}

std::string
Joined(const std::vector<std::string> & words, const char * separator)
{
  std::string text;
  for (std::size_t i = 0; i < words.size(); ++i)
  {
    text += (i ? separator : "") + words[i];
  }
  return text;
}

/** Markdown table cells hold no '|' nor line breaks. */
std::string
Cell(const std::string & text)
{
  std::string cell;
  for (const char c : text)
  {
    cell += c == '|' ? std::string("\\|") : std::string(1, c == '\n' ? ' ' : c);
  }
  return cell;
}
/** Settings out of their range, unknown or contradicting each other: an argument error (Python's ValueError). */
[[noreturn]] void
ThrowInvalid(const std::string & message)
{
  throw InvalidArgumentError(__FILE__, __LINE__, message, "SMSMSettings");
}
} // namespace

std::string
SMSMSettingNumber(double value)
{
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

std::string
SMSMSettingOption(const std::string & name)
{
  std::string option = "--" + name;
  std::replace(option.begin() + 2, option.end(), '_', '-');
  return option;
}

std::vector<SMSMSetting>
SMSMSetting::ParseTable(const std::string & rows)
{
  std::vector<std::string> lines;
  std::istringstream       text(rows);
  for (std::string line; std::getline(text, line);)
  {
    if (!line.empty() && line[0] == ' ' && !lines.empty())
    {
      lines.back() += ' ' + line.substr(line.find_first_not_of(' '));
    }
    else if (!line.empty())
    {
      lines.push_back(line);
    }
  }
  std::vector<SMSMSetting> table;
  for (const std::string & line : lines)
  {
    std::vector<std::string> field;
    std::istringstream       cells(line);
    for (std::string cell; std::getline(cells, cell, '|');)
    {
      const std::size_t first = cell.find_first_not_of(' ');
      field.push_back(first == std::string::npos ? std::string()
                                                 : cell.substr(first, cell.find_last_not_of(' ') + 1 - first));
    }
    std::istringstream       kindText(field.size() == 8 ? field[1] : std::string());
    std::vector<std::string> kind{ std::istream_iterator<std::string>(kindText), std::istream_iterator<std::string>() };
    std::istringstream       excludesText(field.size() == 8 ? field[6] : std::string());
    SMSMSetting              entry;
    entry.excludes.assign(std::istream_iterator<std::string>(excludesText), std::istream_iterator<std::string>());
    const bool ranged = !kind.empty() && (kind[0] == "number" || kind[0] == "list");
    const bool number = ranged && kind.size() >= 3 && kind[1].size() > 1 && (kind[1][0] == '[' || kind[1][0] == '(') &&
                        kind[2].back() == ']';
    if (field.size() != 8 || kind.empty() || (ranged && !number))
    {
      throw std::logic_error("Malformed settings row: " + line);
    }
    entry.name = field[0];
    entry.defaultValue = field[2];
    entry.defaultText = field[3];
    entry.unit = field[4];
    entry.setter = field[5];
    entry.documentation = field[7];
    if (number)
    {
      entry.range.minimumOpen = kind[1][0] == '(';
      const bool parsed = SMSMParseDecimal(kind[1].substr(1, kind[1].size() - 2), entry.range.minimum).empty() &&
                          SMSMParseDecimal(kind[2].substr(0, kind[2].size() - 1), entry.range.maximum).empty();
      entry.range.whole = kind.size() > 3 && kind[3] == "whole";
      entry.kind = kind[0] == "list" ? Kind::List : Kind::Number;
      if (!parsed)
      {
        throw std::logic_error("Malformed range in the settings row: " + line);
      }
    }
    else if (kind[0] == "choice")
    {
      entry.kind = Kind::Choice;
      entry.choices.assign(kind.begin() + 1, kind.end());
    }
    else
    {
      entry.kind = Kind::Flag;
    }
    table.push_back(entry);
  }
  return table;
}

SMSMSettings::SMSMSettings(const std::vector<SMSMSetting> & table)
    : m_Table(&table)
{}

const SMSMSetting &
SMSMSettings::Entry(const std::string & name) const
{
  for (const SMSMSetting & entry : *m_Table)
  {
    if (entry.name == name)
    {
      return entry;
    }
  }
  std::vector<std::string> names;
  for (const SMSMSetting & entry : *m_Table)
  {
    names.push_back(entry.name);
  }
  ThrowInvalid("Unknown setting '" + name + "'; the settings are: " + Joined(names, ", "));
}

void
SMSMSettings::SetNumber(const std::string & name, double value)
{
  const SMSMSetting & entry = this->Entry(name);
  if (entry.kind == SMSMSetting::Kind::Choice || entry.kind == SMSMSetting::Kind::List)
  {
    ThrowInvalid(name + " takes " + AllowedText(entry) + ", not a number");
  }
  Value & stored = m_Values[name];
  stored.number = entry.kind == SMSMSetting::Kind::Flag ? (value != 0.0 ? 1.0 : 0.0) : value;
  stored.text = SMSMSettingNumber(value);
}

void
SMSMSettings::SetChoice(const std::string & name, const std::string & value)
{
  const SMSMSetting & entry = this->Entry(name);
  if (entry.kind != SMSMSetting::Kind::Choice)
  {
    ThrowInvalid(name + " takes " + AllowedText(entry) + ", not '" + value + "'");
  }
  m_Values[name].text = Lower(value);
}

void
SMSMSettings::SetFlag(const std::string & name, bool value)
{
  const SMSMSetting & entry = this->Entry(name);
  if (entry.kind != SMSMSetting::Kind::Flag)
  {
    ThrowInvalid(name + " takes " + AllowedText(entry) + ", not on or off");
  }
  Value & stored = m_Values[name];
  stored.number = value ? 1.0 : 0.0;
  stored.text = value ? "on" : "off";
}

void
SMSMSettings::SetList(const std::string & name, const std::vector<double> & values)
{
  const SMSMSetting & entry = this->Entry(name);
  if (entry.kind != SMSMSetting::Kind::List)
  {
    ThrowInvalid(name + " takes " + AllowedText(entry) + ", not a list");
  }
  Value & stored = m_Values[name];
  stored.list = values;
  stored.text.clear();
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    stored.text += (i ? "," : "") + SMSMSettingNumber(values[i]);
  }
}

void
SMSMSettings::SetText(const std::string & name, const std::string & value)
{
  const SMSMSetting & entry = this->Entry(name);
  if (entry.kind == SMSMSetting::Kind::List)
  {
    std::vector<double> values;
    std::istringstream  items(value);
    for (std::string item; std::getline(items, item, ',');)
    {
      double            number = 0.0;
      const std::string problem = SMSMParseDecimal(item, number);
      if (!problem.empty())
      {
        ThrowInvalid(name + " = '" + value + "': '" + item + "' " + problem + "; give " + AllowedText(entry));
      }
      values.push_back(number);
    }
    this->SetList(name, values);
    return;
  }
  if (entry.kind == SMSMSetting::Kind::Choice)
  {
    this->SetChoice(name, value);
    return;
  }
  if (entry.kind == SMSMSetting::Kind::Flag && (Lower(value) == "on" || Lower(value) == "off"))
  {
    this->SetFlag(name, Lower(value) == "on");
    return;
  }
  double            number = 0.0;
  const std::string problem = SMSMParseDecimal(value, number);
  if (!problem.empty())
  {
    ThrowInvalid(name + " = '" + value + "' " + problem + "; give " + AllowedText(entry));
  }
  this->SetNumber(name, number);
}

void
SMSMSettings::Unset(const std::string & name)
{
  this->Entry(name);
  m_Values.erase(name);
}

bool
SMSMSettings::IsSet(const std::string & name) const
{
  this->Entry(name);
  return m_Values.count(name) > 0;
}

double
SMSMSettings::GetNumber(const std::string & name) const
{
  const SMSMSetting & entry = this->Entry(name);
  const auto          found = m_Values.find(name);
  if (found != m_Values.end())
  {
    return found->second.number;
  }
  if (entry.defaultValue.empty())
  {
    return std::nan("");
  }
  if (entry.kind == SMSMSetting::Kind::Flag)
  {
    return entry.defaultValue == "on" ? 1.0 : 0.0;
  }
  double number = 0.0;
  SMSMParseDecimal(entry.defaultValue, number);
  return number;
}

std::string
SMSMSettings::GetChoice(const std::string & name) const
{
  const SMSMSetting & entry = this->Entry(name);
  const auto          found = m_Values.find(name);
  return found != m_Values.end() ? found->second.text : entry.defaultValue;
}

bool
SMSMSettings::GetFlag(const std::string & name) const
{
  return this->GetNumber(name) != 0.0;
}

std::vector<double>
SMSMSettings::GetList(const std::string & name) const
{
  this->Entry(name);
  const auto found = m_Values.find(name);
  return found != m_Values.end() ? found->second.list : std::vector<double>{};
}

std::string
SMSMSettings::Describe(const std::string & name) const
{
  const SMSMSetting & entry = this->Entry(name);
  const auto          found = m_Values.find(name);
  const std::string   value = found != m_Values.end() ? found->second.text : entry.defaultValue;
  return name + " = " + value;
}

std::string
SMSMSettings::AllowedText(const SMSMSetting & entry)
{
  switch (entry.kind)
  {
    case SMSMSetting::Kind::Choice:
      return "one of " + Joined(entry.choices, ", ");
    case SMSMSetting::Kind::Flag:
      return "on or off";
    case SMSMSetting::Kind::List:
      return "numbers separated by commas, each " + SMSMRangeText(entry.range);
    default:
      return SMSMRangeText(entry.range);
  }
}

std::string
SMSMSettings::Problem(const SMSMSetting & entry, double value)
{
  if (entry.kind == SMSMSetting::Kind::Choice)
  {
    return SMSMSettingNumber(value) + " is not one of " + Joined(entry.choices, ", ");
  }
  if (entry.kind == SMSMSetting::Kind::Flag)
  {
    return {};
  }
  return SMSMRangeProblem(value, entry.range);
}

std::string
SMSMSettings::Problem(const SMSMSetting & entry, const std::string & choice)
{
  const auto & allowed = entry.choices;
  if (entry.kind != SMSMSetting::Kind::Choice)
  {
    return "'" + choice + "' is not " + AllowedText(entry);
  }
  if (std::find(allowed.begin(), allowed.end(), Lower(choice)) == allowed.end())
  {
    return "'" + choice + "' is not allowed; give one of " + Joined(allowed, ", ");
  }
  return {};
}

void
SMSMSettings::Validate() const
{
  for (const auto & item : m_Values)
  {
    const SMSMSetting & entry = this->Entry(item.first);
    std::string         problem =
      entry.kind == SMSMSetting::Kind::Choice ? Problem(entry, item.second.text) : Problem(entry, item.second.number);
    if (entry.kind == SMSMSetting::Kind::List)
    {
      problem = item.second.list.empty() ? "an empty list; give " + AllowedText(entry) : std::string();
      for (const double v : item.second.list)
      {
        problem = problem.empty() ? SMSMRangeProblem(v, entry.range) : problem;
      }
    }
    if (!problem.empty())
    {
      ThrowInvalid(entry.name + " = " + problem);
    }
  }
  for (const auto & item : m_Values)
  {
    const SMSMSetting & entry = this->Entry(item.first);
    const bool          on = entry.kind != SMSMSetting::Kind::Flag || item.second.number != 0.0;
    for (const std::string & other : entry.excludes)
    {
      const auto found = m_Values.find(other);
      const bool otherOn =
        found != m_Values.end() && (this->Entry(other).kind != SMSMSetting::Kind::Flag || found->second.number != 0.0);
      if (on && otherOn)
      {
        ThrowInvalid(this->Describe(entry.name) + " and " + this->Describe(other) +
                     " exclude each other; give one of them");
      }
    }
  }
}

std::string
SMSMSettings::MarkdownTable(const std::vector<SMSMSetting> & table)
{
  std::ostringstream out;
  out << "| Setting (Python) | Option (smsm) | Unit | Default | Allowed | C++ | What it does |\n"
      << "|---|---|---|---|---|---|---|\n";
  for (const SMSMSetting & entry : table)
  {
    std::string value = entry.defaultValue.empty() ? entry.defaultText : entry.defaultValue;
    if (!entry.defaultValue.empty() && !entry.defaultText.empty())
    {
      value += " (" + entry.defaultText + ")";
    }
    out << "| `" << entry.name << "` | `" << SMSMSettingOption(entry.name) << "` | " << Cell(entry.unit) << " | "
        << Cell(value) << " | " << Cell(AllowedText(entry)) << " | "
        << (entry.setter.empty() ? std::string() : "`" + entry.setter + "`") << " | " << Cell(entry.documentation)
        << " |\n";
  }
  return out.str();
}

} // end namespace itk
