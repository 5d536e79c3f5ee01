/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMSettings_h
#define itkSMSMSettings_h

#include "itkSMSMOptionRanges.h"

#include <map>
#include <string>
#include <vector>

namespace itk
{

/** \class SMSMSetting
 * \brief One parameter of a settings table: its name, kind, default, range (or allowed values), unit and a one-line
 * documentation.
 *
 * The name is the Python keyword ("sensor_spacing"); the smsm program's option is the name with dashes
 * ("--sensor-spacing"). A number has a range; a list is numbers of that range ("11,12,13"); a choice its allowed
 * values (compared without case); a flag is off unless given. The default is what the library uses when the setting is
 * not given: a value ("1000"), or, when the default follows the data, words ("from the object's thickness and the voxel
 * size"). \ingroup StableMassSpringModels */
struct SMSMSetting
{
  enum class Kind
  {
    Number,
    Choice,
    Flag,
    List
  };
  std::string              name;
  Kind                     kind{ Kind::Number };
  SMSMNumberRange          range{ 0, 0, false, false };
  std::vector<std::string> choices;
  /** The value used when the setting is not given, as text ("1000", "none"); empty when it follows the data. */
  std::string defaultValue;
  /** What the default is when it follows the data (or a note on the value: "0: binary input"). */
  std::string defaultText;
  std::string unit;
  std::string documentation;
  /** The C++ call that the setting makes ("SetSensorSpacing"). */
  std::string setter;
  /** Settings that cannot be given together with this one. */
  std::vector<std::string> excludes;

  /** A table written one setting a row: "name | kind | default | default text | unit | setter | excludes |
   * documentation". The kind is "number [min, max]" ("(min, max]" for an open minimum, then "whole" for whole
   * numbers), "list [min, max]" for numbers separated by commas, each in the range, "choice" and its values, or
   * "flag"; excludes are names separated by spaces. A line that starts with
   * a space continues the row above it. Throws std::logic_error for a row that does not have these fields. */
  static std::vector<SMSMSetting>
  ParseTable(const std::string & rows);
};

/** \class SMSMSettings
 * \brief Values of the settings of one table, by name; what is not given keeps the table's default.
 *
 * Set() stores a value; Validate() checks every value given against its table entry and the pairs that exclude
 * each other, and throws one itk::ExceptionObject that names the setting, the value and the range ("surface_faces =
 * 1e+09 is out of range; give a whole number in [4, 1e+06]"). Set() of a name the table does not have throws at
 * once.
 * \ingroup StableMassSpringModels */
class SMSMSettings
{
public:
  explicit SMSMSettings(const std::vector<SMSMSetting> & table);

  const std::vector<SMSMSetting> &
  GetTable() const
  {
    return *m_Table;
  }

  /** The entry of a name; throws for an unknown name. */
  const SMSMSetting &
  Entry(const std::string & name) const;

  /** Stores a number (Number), 0 or 1 (Flag). */
  void
  SetNumber(const std::string & name, double value);
  /** Stores a choice (lower-cased). */
  void
  SetChoice(const std::string & name, const std::string & value);
  void
  SetFlag(const std::string & name, bool value);
  /** Stores a list (List). */
  void
  SetList(const std::string & name, const std::vector<double> & values);
  /** Stores a value given as text: a decimal number, a choice, for a flag "on"/"off", for a list numbers separated
   * by commas. */
  void
  SetText(const std::string & name, const std::string & value);
  /** Forgets a value: the default applies again. */
  void
  Unset(const std::string & name);

  bool
  IsSet(const std::string & name) const;
  /** The number given, else the default (NaN when the default follows the data). */
  double
  GetNumber(const std::string & name) const;
  /** The choice given, else the default. */
  std::string
  GetChoice(const std::string & name) const;
  /** The flag given, else off. */
  bool
  GetFlag(const std::string & name) const;
  /** The list given, else empty. */
  std::vector<double>
  GetList(const std::string & name) const;
  /** "name = value" for a message, with the value as given. */
  std::string
  Describe(const std::string & name) const;

  /** Throws itk::ExceptionObject for the first value out of its range, a choice not allowed, or two settings
   * given together that exclude each other. */
  void
  Validate() const;

  /** Empty when the value fits the entry, else what is wrong, without the name ("1e+09 is out of range; give a
   * whole number in [4, 1e+06]"). */
  static std::string
  Problem(const SMSMSetting & entry, double value);
  static std::string
  Problem(const SMSMSetting & entry, const std::string & choice);

  /** The allowed values of an entry as text: "a number in (0, 1000]", "one of none, fill, hull", "on or off". */
  static std::string
  AllowedText(const SMSMSetting & entry);

  /** The table as Markdown: one row per setting with its name, option, unit, default, allowed values, setter and
   * documentation. */
  static std::string
  MarkdownTable(const std::vector<SMSMSetting> & table);

private:
  struct Value
  {
    double              number{ 0.0 };
    std::string         text;
    std::vector<double> list;
  };
  const std::vector<SMSMSetting> * m_Table;
  std::map<std::string, Value>     m_Values;
};

/** The smsm program's option of a setting: "--" and the name with dashes ("sensor_spacing": "--sensor-spacing").
 * \ingroup StableMassSpringModels */
std::string
SMSMSettingOption(const std::string & name);

/** A number as the tables write it (%g). \ingroup StableMassSpringModels */
std::string
SMSMSettingNumber(double value);

} // end namespace itk

#endif
