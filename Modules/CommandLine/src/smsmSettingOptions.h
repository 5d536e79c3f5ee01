/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The options of the library's settings tables (itk::SMSMGenerationSettings, itk::SMSMSegmentationSettings): one
// option per setting, named after it ("sensor_spacing": --sensor-spacing), with its help, default and range from
// the table, and the translation of the library's messages, which name settings, into the program's options.
#ifndef smsmSettingOptions_h
#define smsmSettingOptions_h

#include <CLI/CLI.hpp>

#include "itkSMSMSettings.h"

#include <map>
#include <string>
#include <vector>

namespace smsm
{

/** The options of a settings table on a subcommand. Numbers are checked against their range (a usage error naming
 * the option and the range), choices against their values (any case); settings that exclude each other are
 * exclusive options. */
class SettingOptions
{
public:
  SettingOptions(CLI::App * command, const std::vector<itk::SMSMSetting> & table);
  SettingOptions(const SettingOptions &) = delete;
  SettingOptions &
  operator=(const SettingOptions &) = delete;

  /** Stores the options given on the command line into the settings. */
  void
  Store(itk::SMSMSettings & settings) const;

  CLI::Option *
  Option(const std::string & name) const
  {
    return m_Options.at(name);
  }

private:
  std::map<std::string, std::string>   m_Texts;
  std::map<std::string, bool>          m_Flags;
  std::map<std::string, CLI::Option *> m_Options;
};

/** The help text of a setting: its documentation, unit, default and allowed values. */
std::string
SettingHelp(const itk::SMSMSetting & entry);

/** A library message with the settings named as the program's options: "placement = rest" becomes
 * "--placement rest", "no_placement_image = on" "--no-placement-image", and a name with an underscore
 * ("initial_transform") its option ("--initial-transform"). */
std::string
WithOptionNames(const std::string & message);

/** Documentation/Parameters.md's tables of the settings (smsm parameters --markdown). */
std::string
ParametersMarkdown();

} // namespace smsm

#endif
