/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The generation settings: their defaults are the generator's, values are checked against the table, they are
// applied after the preset, and a model beyond the limits is refused before the work.
#include "itkSMSMTestUtilities.h"
#include "itkSMSMGenerationSettings.h"
#include "itkStableMassSpringModelGenerator.h"

#include "itkSMSMMessage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
using ImageType = itk::Image<float, 3>;
using GeneratorType = itk::StableMassSpringModelGenerator<ImageType, ImageType>;
using Settings = itk::SMSMGenerationSettings;

using itk::SMSMTest::ExceptionMessage;

/** A cube of side `side` voxels of 1 mm inside an image of `size` voxels. */
ImageType::Pointer
Cube(unsigned int size, unsigned int side)
{
  auto                image = ImageType::New();
  ImageType::SizeType extent;
  extent.Fill(size);
  image->SetRegions(ImageType::RegionType(extent));
  image->Allocate(true);
  ImageType::IndexType index;
  for (index[2] = 1; index[2] <= static_cast<long>(side); ++index[2])
  {
    for (index[1] = 1; index[1] <= static_cast<long>(side); ++index[1])
    {
      for (index[0] = 1; index[0] <= static_cast<long>(side); ++index[0])
      {
        image->SetPixel(index, 1.0f);
      }
    }
  }
  return image;
}
} // namespace

TEST(SMSMGenerationSettings, DefaultsAreTheGeneratorsOwn)
{
  const Settings settings;
  auto           generator = GeneratorType::New();
  EXPECT_EQ(settings.GetNumber("label"), generator->GetInputObjectLabel());
  EXPECT_EQ(settings.GetNumber("min_component"), generator->GetMinimumComponentVolume());
  EXPECT_EQ(settings.GetNumber("tolerance"), generator->GetIntensityTolerance());
  EXPECT_EQ(settings.GetNumber("prune_factor"), generator->GetPruneFactor());
  EXPECT_EQ(settings.GetNumber("polarity"), generator->GetSurfacePolarity());
  EXPECT_EQ(itk::InnerRegionFromString(settings.GetChoice("inner")), generator->GetInnerRegionMethod());
  EXPECT_EQ(itk::TorsionFrameFromString(settings.GetChoice("frame")), generator->GetTorsionFrame());
  EXPECT_EQ(!settings.GetFlag("no_surface"), generator->GetGenerateSurface());
  EXPECT_EQ(!settings.GetFlag("no_appearance"), generator->GetLearnAppearance());
  EXPECT_EQ(!settings.GetFlag("no_placement_image"), generator->GetStorePlacementImage());
  // The defaults that follow the object have none in the table, and the generator's value means "automatic".
  EXPECT_TRUE(std::isnan(settings.GetNumber("sensor_spacing")));
  EXPECT_EQ(generator->GetSensorSpacing(), 0.0);
  EXPECT_EQ(generator->GetSurfaceEdgeLength(), 0.0);
}

// The preset first, explicit values after it; the flags; the placement image left out.
TEST(SMSMGenerationSettings, ApplyToSetsThePresetThenTheGivenValues)
{
  Settings settings;
  settings.SetChoice("preset", "ventricle");
  settings.SetNumber("sensor_spacing", 5.0);
  settings.SetNumber("surface_edge", 2.5);
  settings.SetFlag("no_placement_image", true);
  settings.SetFlag("no_appearance", true);
  auto generator = GeneratorType::New();
  settings.ApplyTo(generator.GetPointer());
  EXPECT_EQ(generator->GetSensorSpacing(), 5.0);
  EXPECT_EQ(generator->GetSurfaceEdgeLength(), 2.5);
  EXPECT_EQ(generator->GetSurfaceTargetNumberOfFaces(), 0u);
  EXPECT_EQ(generator->GetInnerRegionMethod(), itk::InnerRegionFromString("hull")); // the preset's
  EXPECT_FALSE(generator->GetStorePlacementImage());
  EXPECT_FALSE(generator->GetLearnAppearance());
  settings.SetChoice("inner", "fill");
  settings.SetChoice("frame", "mass");
  settings.SetNumber("polarity", -1);
  settings.ApplyTo(generator.GetPointer());
  EXPECT_EQ(generator->GetInnerRegionMethod(), itk::InnerRegionFromString("fill"));
  EXPECT_EQ(generator->GetTorsionFrame(), itk::TorsionFrameFromString("mass"));
  EXPECT_EQ(generator->GetSurfacePolarity(), -1);
}

TEST(SMSMGenerationSettings, EveryNumberIsCheckedAgainstItsRange)
{
  for (const itk::SMSMSetting & entry : Settings::Table())
  {
    if (entry.kind != itk::SMSMSetting::Kind::Number)
    {
      continue;
    }
    const double low = entry.range.minimumOpen ? entry.range.minimum + 1e-6 : entry.range.minimum;
    for (const double accepted : { low, entry.range.maximum })
    {
      Settings settings;
      settings.SetNumber(entry.name, accepted);
      EXPECT_NO_THROW(settings.Validate()) << entry.name << " = " << accepted;
    }
    // Beyond each end by at least 1 and by the bound's magnitude (-1e30 - 1 is -1e30).
    const double below = entry.range.minimumOpen ? entry.range.minimum
                                                 : entry.range.minimum - std::max(1.0, std::fabs(entry.range.minimum));
    const double above = entry.range.maximum + std::max(1.0, std::fabs(entry.range.maximum));
    for (const double refused : { below, above })
    {
      Settings settings;
      settings.SetNumber(entry.name, refused);
      const std::string message = ExceptionMessage([&] { settings.Validate(); });
      EXPECT_EQ(message.find(entry.name + " = " + itk::SMSMSettingNumber(refused) + " is out of range; give " +
                             itk::SMSMRangeText(entry.range)),
                0u)
        << message;
    }
    if (entry.range.whole)
    {
      Settings settings;
      settings.SetNumber(entry.name, std::floor((entry.range.minimum + entry.range.maximum) / 2.0) + 0.5);
      EXPECT_NE(ExceptionMessage([&] { settings.Validate(); }).find("is not a whole number"), std::string::npos)
        << entry.name;
    }
  }
}

TEST(SMSMGenerationSettings, SettingsThatExcludeEachOtherAreRefused)
{
  Settings settings;
  settings.SetNumber("surface_faces", 100);
  settings.SetNumber("surface_edge", 2.0);
  EXPECT_NE(ExceptionMessage([&] { settings.Validate(); }).find("exclude each other"), std::string::npos);
  settings.Unset("surface_edge");
  EXPECT_NO_THROW(settings.Validate());
  settings.SetFlag("no_surface", true);
  EXPECT_THROW(settings.Validate(), itk::InvalidArgumentError);
  settings.SetFlag("no_surface", false); // given, but off
  EXPECT_NO_THROW(settings.Validate());
  settings.SetText("label", "1e3");
  EXPECT_EQ(settings.GetNumber("label"), 1000.0);
  EXPECT_THROW(settings.SetText("label", "0x10"), itk::InvalidArgumentError);
}

// A spacing or an edge that would give more sensors or faces than the limits is refused before the work, with
// the smallest value allowed; the defaults are never refused.
TEST(SMSMGenerationSettings, ModelsBeyondTheLimitsAreRefusedBeforeTheWork)
{
  const auto cube = Cube(24, 20); // 8000 mm^3, 2400 mm^2 of voxel faces (1600 mm^2 of surface estimate)
  const auto size = Settings::ObjectSize(cube.GetPointer(), 0.0);
  EXPECT_DOUBLE_EQ(size.first, 8000.0);
  EXPECT_DOUBLE_EQ(size.second, 2400.0 / 1.5);
  Settings defaults;
  EXPECT_NO_THROW(defaults.CheckModelSize(cube.GetPointer()));
  Settings fine;
  fine.SetNumber("sensor_spacing", 0.01); // 8e9 sensors
  const std::string masses = ExceptionMessage([&] { fine.CheckModelSize(cube.GetPointer()); });
  EXPECT_NE(masses.find("give sensor_spacing (and inner_spacing) of at least 0.2 mm"), std::string::npos) << masses;
  fine.SetNumber("sensor_spacing", 0.2);
  EXPECT_NO_THROW(fine.CheckModelSize(cube.GetPointer()));
  Settings edge;
  edge.SetNumber("surface_edge", 0.01);
  const std::string faces = ExceptionMessage([&] { edge.CheckModelSize(cube.GetPointer()); });
  EXPECT_NE(faces.find("give surface_edge of at least"), std::string::npos) << faces;
  edge.SetFlag("no_surface", true);
  edge.Unset("surface_edge");
  EXPECT_NO_THROW(edge.CheckModelSize(cube.GetPointer()));
}

// The tables are text rows (SMSMSetting::ParseTable): every field, a range with an open minimum, whole numbers,
// choices, excludes, a row continued on the next line; a row without its eight fields is a programming error.
TEST(SMSMGenerationSettings, TableRowsAreParsed)
{
  const auto table = itk::SMSMSetting::ParseTable(R"(
size | number (0, 2.5e3] whole | 7 | the object's | mm | SetSize | shape colour | The size
  of the thing
shape | choice round flat | round | | | SetShape | | The shape
colour | flag | off | | | ColourOn | | Colour it
sizes | list [1, 9] whole | | one size | | SetSizes | | Several sizes
)");
  ASSERT_EQ(table.size(), 4u);
  const itk::SMSMSetting & size = table[0];
  EXPECT_EQ(size.name, "size");
  EXPECT_EQ(size.kind, itk::SMSMSetting::Kind::Number);
  EXPECT_EQ(size.range.minimum, 0.0);
  EXPECT_EQ(size.range.maximum, 2500.0);
  EXPECT_TRUE(size.range.minimumOpen);
  EXPECT_TRUE(size.range.whole);
  EXPECT_EQ(size.defaultValue, "7");
  EXPECT_EQ(size.defaultText, "the object's");
  EXPECT_EQ(size.unit, "mm");
  EXPECT_EQ(size.setter, "SetSize");
  EXPECT_EQ(size.excludes, (std::vector<std::string>{ "shape", "colour" }));
  EXPECT_EQ(size.documentation, "The size of the thing");
  EXPECT_EQ(table[1].kind, itk::SMSMSetting::Kind::Choice);
  EXPECT_EQ(table[1].choices, (std::vector<std::string>{ "round", "flat" }));
  EXPECT_FALSE(table[1].range.minimumOpen);
  EXPECT_EQ(table[2].kind, itk::SMSMSetting::Kind::Flag);
  EXPECT_EQ(table[2].defaultValue, "off");
  EXPECT_EQ(table[3].kind, itk::SMSMSetting::Kind::List);
  EXPECT_EQ(table[3].range.minimum, 1.0);
  EXPECT_EQ(table[3].range.maximum, 9.0);
  EXPECT_TRUE(table[3].range.whole);
  for (const char * bad : { "sizes | list 1, 9 | | | | SetSizes | | Several sizes",
                            "size | number [0, 1] | 7 | | mm | SetSize | The size",
                            "size | number 0, 1 | 7 | | mm | SetSize | | The size",
                            "size | number [0, x] | 7 | | mm | SetSize | | The size",
                            "size | | 7 | | mm | SetSize | | The size" })
  {
    EXPECT_THROW(itk::SMSMSetting::ParseTable(bad), std::logic_error) << bad;
  }
}

// The table's ranges agree with the limits and with the options of smsm mark-regions that take the same values.
TEST(SMSMGenerationSettings, TableRangesAgreeWithTheLimitsAndTheRegionOptions)
{
  const Settings settings;
  EXPECT_EQ(settings.Entry("surface_faces").range.maximum, itk::SMSMLimit::MaximumSurfaceFaces);
  for (const auto & pair : { std::make_pair("label", itk::SMSMRange::Label),
                             std::make_pair("min_component", itk::SMSMRange::MinimumComponent) })
  {
    const itk::SMSMNumberRange & range = settings.Entry(pair.first).range;
    EXPECT_EQ(range.minimum, pair.second.minimum) << pair.first;
    EXPECT_EQ(range.maximum, pair.second.maximum) << pair.first;
    EXPECT_EQ(range.minimumOpen, pair.second.minimumOpen) << pair.first;
    EXPECT_EQ(range.whole, pair.second.whole) << pair.first;
  }
}
