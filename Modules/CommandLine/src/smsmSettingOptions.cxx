/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmSettingOptions.h"

#include "smsmCommand.h"
#include "smsmOptions.h"

#include "itkSMSMGenerationSettings.h"
#include "itkSMSMSegmentationSettings.h"
#include "itkSMSMStructureSetSettings.h"

#include <algorithm>
#include <cctype>
#include <iostream>
#include <sstream>

namespace smsm
{

std::string
SettingHelp(const itk::SMSMSetting & entry)
{
  std::string help = entry.documentation;
  if (!entry.unit.empty())
  {
    help += " (" + entry.unit + ")";
  }
  if (entry.kind == itk::SMSMSetting::Kind::Flag)
  {
    return help;
  }
  const std::string value = entry.defaultValue.empty() ? entry.defaultText : entry.defaultValue;
  help += "; default " + (value.empty() ? std::string("none") : value);
  if (!entry.defaultValue.empty() && !entry.defaultText.empty())
  {
    help += " (" + entry.defaultText + ")";
  }
  return help;
}

SettingOptions::SettingOptions(CLI::App * command, const std::vector<itk::SMSMSetting> & table)
{
  for (const itk::SMSMSetting & entry : table)
  {
    const std::string option = itk::SMSMSettingOption(entry.name);
    CLI::Option *     added = nullptr;
    switch (entry.kind)
    {
      case itk::SMSMSetting::Kind::Flag:
        added = command->add_flag(option, m_Flags[entry.name], SettingHelp(entry));
        break;
      case itk::SMSMSetting::Kind::Choice:
        added = command->add_option(option, m_Texts[entry.name], SettingHelp(entry))
                  ->check(CLI::IsMember(entry.choices, CLI::ignore_case));
        break;
      case itk::SMSMSetting::Kind::List:
        added = command->add_option(option, m_Texts[entry.name], SettingHelp(entry))
                  ->check([&table, name = entry.name](const std::string & text) {
                    itk::SMSMSettings settings(table);
                    try
                    {
                      settings.SetText(name, text);
                      settings.Validate();
                    }
                    catch (const itk::ExceptionObject & e)
                    {
                      return WithOptionNames(e.GetDescription());
                    }
                    return std::string();
                  });
        break;
      default:
        added = command->add_option(option, m_Texts[entry.name], SettingHelp(entry))->transform(InRange(entry.range));
        break;
    }
    m_Options[entry.name] = added;
  }
  for (const itk::SMSMSetting & entry : table)
  {
    for (const std::string & other : entry.excludes)
    {
      m_Options.at(entry.name)->excludes(m_Options.at(other));
    }
  }
}

void
SettingOptions::Store(itk::SMSMSettings & settings) const
{
  for (const auto & item : m_Options)
  {
    if (item.second->count() == 0)
    {
      continue;
    }
    const auto flag = m_Flags.find(item.first);
    if (flag != m_Flags.end())
    {
      settings.SetFlag(item.first, flag->second);
    }
    else
    {
      settings.SetText(item.first, m_Texts.at(item.first));
    }
  }
}

namespace
{
bool
WordCharacter(char c)
{
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
}

/** Every setting name of both tables with its kind, and the inputs that are settings in Python. */
std::vector<std::pair<std::string, itk::SMSMSetting::Kind>>
SettingNames()
{
  std::vector<std::pair<std::string, itk::SMSMSetting::Kind>> names;
  for (const auto * table : { &itk::SMSMGenerationSettings::Table(),
                              &itk::SMSMSegmentationSettings::Table(),
                              &itk::SMSMStructureSetSettings::Table() })
  {
    for (const itk::SMSMSetting & entry : *table)
    {
      names.emplace_back(entry.name, entry.kind);
    }
  }
  names.emplace_back("initial_transform", itk::SMSMSetting::Kind::Choice);
  // Longer names first, so that "inner_spacing" is not read as "inner".
  std::sort(names.begin(), names.end(), [](const auto & a, const auto & b) { return a.first.size() > b.first.size(); });
  return names;
}
} // namespace

std::string
WithOptionNames(const std::string & message)
{
  static const auto names = SettingNames();
  std::string       out;
  std::size_t       i = 0;
  while (i < message.size())
  {
    bool replaced = false;
    if (i == 0 || !WordCharacter(message[i - 1]))
    {
      for (const auto & name : names)
      {
        const std::string & word = name.first;
        const std::size_t   end = i + word.size();
        if (message.compare(i, word.size(), word) != 0 || (end < message.size() && WordCharacter(message[end])))
        {
          continue;
        }
        const bool assigned = message.compare(end, 3, " = ") == 0;
        const bool flag = name.second == itk::SMSMSetting::Kind::Flag;
        if (assigned && flag && message.compare(end + 3, 2, "on") == 0 &&
            (end + 5 >= message.size() || !WordCharacter(message[end + 5])))
        {
          out += itk::SMSMSettingOption(word);
          i = end + 5;
        }
        else if (assigned)
        {
          out += itk::SMSMSettingOption(word) + " ";
          i = end + 3;
        }
        else if (word.find('_') != std::string::npos)
        {
          out += itk::SMSMSettingOption(word);
          i = end;
        }
        else
        {
          continue;
        }
        replaced = true;
        break;
      }
    }
    if (!replaced)
    {
      out += message[i++];
    }
  }
  return out;
}

std::string
ParametersMarkdown()
{
  std::ostringstream out;
  out << "<!-- Made by `smsm parameters --markdown` from the library's settings tables "
         "(itkSMSMGenerationSettings.cxx, itkSMSMStructureSetSettings.cxx, itkSMSMSegmentationSettings.cxx); edit the "
         "tables, not this block. -->\n"
      << "### Generation settings (`smsm generate`, `smsm.generate`, `itk::SMSMGenerationSettings`)\n\n"
      << itk::SMSMSettings::MarkdownTable(itk::SMSMGenerationSettings::Table()) << "\n"
      << "### Structure-set settings (`smsm generate`, `smsm.generate`, `itk::SMSMStructureSetSettings`)\n\n"
      << itk::SMSMSettings::MarkdownTable(itk::SMSMStructureSetSettings::Table()) << "\n"
      << "### Segmentation settings (`smsm segment`, `smsm.segment`, `itk::SMSMSegmentationSettings`)\n\n"
      << itk::SMSMSettings::MarkdownTable(itk::SMSMSegmentationSettings::Table())
      << "<!-- End of the block made by `smsm parameters --markdown`. -->\n";
  return out.str();
}

} // namespace smsm

// A hidden command: prints Documentation/Parameters.md's tables of the settings.
SMSM_REGISTER_COMMAND(900, [](CLI::App & app, const smsm::GlobalOptions &) {
  auto       markdown = std::make_shared<bool>(false);
  CLI::App * sub = app.add_subcommand("parameters", "");
  sub->group("");
  sub->add_flag("--markdown", *markdown, "Print the tables of Documentation/Parameters.md")->required();
  sub->callback([]() { std::cout << smsm::ParametersMarkdown(); });
});
