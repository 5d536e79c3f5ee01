/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Learned contour profiles in the model and in the model file (format version 2): the round trip is exact, a
// model without profiles writes none and reads back disabled, and out-of-range settings or profiles are refused.
#include "itkSMSMTestModels.h"
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "gtest/gtest.h"

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>

namespace
{
using ModelType = itk::StableMassSpringModel;
using Settings = ModelType::ProfileSettings;

bool
SameBits(double a, double b)
{
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

bool
SameBits(float a, float b)
{
  return std::memcmp(&a, &b, sizeof(float)) == 0;
}

/** Settings of two levels, half length 3 (8 values per level), with awkward doubles. */
Settings
TwoLevelSettings()
{
  Settings s;
  s.step = 0.5 + 1.0 / 3.0;
  s.sigma = 0.7 + 1e-9;
  s.halfLength = 3;
  s.levels = 2;
  s.intensityScale = 42.0 + 1.0 / 7.0;
  return s;
}

/** The octahedron model (6 contour masses, 1 intensity mass) with profiles on contour masses 0-4; contour mass 5
 * and the intensity mass have none. The values are awkward floats (subnormal, negative zero, large, tiny). */
ModelType::Pointer
ProfileModel()
{
  auto model = itk::SMSMTest::MakeOctahedronModel();
  model->SetProfileSettings(TwoLevelSettings());
  const unsigned int values = model->GetProfileSettings().Width() * model->GetProfileSettings().levels;
  EXPECT_EQ(values, 16u);
  for (ModelType::MassIndexType i = 0; i < 5; ++i)
  {
    std::vector<float> & p = model->GetMasses()[i].profile;
    for (unsigned int c = 0; c < values; ++c)
    {
      p.push_back(static_cast<float>((c % 2 ? -1.0 : 1.0) / (3.0 + i + 7.0 * c)));
    }
  }
  std::vector<float> & p = model->GetMasses()[0].profile;
  p[1] = std::numeric_limits<float>::denorm_min();
  p[2] = -0.0f;
  p[3] = 3.0e38f;
  p[4] = 1.0e-30f;
  p[7] = 0.0f;
  return model;
}
} // namespace

TEST(SMSMProfileFile, SettingsAreDisabledByDefault)
{
  auto model = ModelType::New();
  EXPECT_FALSE(model->GetProfileSettings().IsEnabled());
  EXPECT_EQ(model->GetProfileSettings().step, 0.0);
  EXPECT_EQ(model->GetProfileSettings().levels, 0u);
  const Settings s = TwoLevelSettings();
  EXPECT_EQ(s.Width(), 8u);
  EXPECT_TRUE(s.IsEnabled());
  model->SetProfileSettings(s);
  EXPECT_TRUE(model->GetProfileSettings().IsEnabled());
  EXPECT_TRUE(SameBits(model->GetProfileSettings().step, s.step));
  // All zero: disabled, and every field reset.
  model->SetProfileSettings(Settings{});
  EXPECT_FALSE(model->GetProfileSettings().IsEnabled());
  EXPECT_EQ(model->GetProfileSettings().halfLength, 0u);
}

TEST(SMSMProfileFile, RoundTripIsExact)
{
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = ProfileModel();
  ASSERT_NO_THROW(model->Validate());
  const std::string file = folder.File("profiles.vtp");
  itk::WriteStableMassSpringModel(model, file);
  const std::string text = itk::SMSMTest::ReadTextFile(file);
  EXPECT_NE(text.find("\"ContourProfile\""), std::string::npos);
  EXPECT_NE(text.find("\"HasContourProfile\""), std::string::npos);
  EXPECT_NE(text.find("\"SMSMProfileSettings\""), std::string::npos);

  const auto read = itk::ReadStableMassSpringModel(file);
  ASSERT_NO_THROW(read->Validate());
  const Settings & a = model->GetProfileSettings();
  const Settings & b = read->GetProfileSettings();
  EXPECT_TRUE(b.IsEnabled());
  EXPECT_TRUE(SameBits(a.step, b.step)) << b.step;
  EXPECT_TRUE(SameBits(a.sigma, b.sigma)) << b.sigma;
  EXPECT_TRUE(SameBits(a.intensityScale, b.intensityScale)) << b.intensityScale;
  EXPECT_EQ(b.halfLength, 3u);
  EXPECT_EQ(b.levels, 2u);

  ASSERT_EQ(read->GetNumberOfMasses(), model->GetNumberOfMasses());
  std::size_t floats = 0;
  for (ModelType::MassIndexType i = 0; i < model->GetNumberOfMasses(); ++i)
  {
    const std::vector<float> & pa = model->GetMass(i).profile;
    const std::vector<float> & pb = read->GetMass(i).profile;
    ASSERT_EQ(pa.size(), pb.size()) << "mass " << i;
    for (std::size_t c = 0; c < pa.size(); ++c)
    {
      EXPECT_TRUE(SameBits(pa[c], pb[c])) << "mass " << i << " value " << c << ": " << pa[c] << " -> " << pb[c];
      ++floats;
    }
    // The rest of the mass is unchanged by the new arrays.
    EXPECT_EQ(model->GetMass(i).sensorKind, read->GetMass(i).sensorKind);
    EXPECT_TRUE(SameBits(model->GetMass(i).targetIntensity, read->GetMass(i).targetIntensity));
  }
  EXPECT_EQ(floats, 5u * 16u);
  // The masses without a profile stay without one.
  EXPECT_TRUE(read->GetMass(5).profile.empty());
  EXPECT_TRUE(read->GetMass(6).profile.empty());
  EXPECT_EQ(read->GetMass(6).sensorKind, ModelType::SensorKind::Intensity);
  // The negative zero keeps its sign.
  EXPECT_TRUE(std::signbit(read->GetMass(0).profile[2]));

  // Writing what was read gives the same file.
  const std::string again = folder.File("again.vtp");
  itk::WriteStableMassSpringModel(read, again);
  EXPECT_EQ(itk::SMSMTest::ReadTextFile(again), text);
}

TEST(SMSMProfileFile, ModelWithoutProfilesWritesNone)
{
  itk::SMSMTest::TemporaryFolder folder;
  const auto                     model = itk::SMSMTest::MakeOctahedronModel();
  ASSERT_FALSE(model->GetProfileSettings().IsEnabled());
  const std::string file = folder.File("plain.vtp");
  itk::WriteStableMassSpringModel(model, file);
  const std::string text = itk::SMSMTest::ReadTextFile(file);
  EXPECT_EQ(text.find("ContourProfile"), std::string::npos);
  EXPECT_EQ(text.find("SMSMProfileSettings"), std::string::npos);
  const auto       read = itk::ReadStableMassSpringModel(file);
  const Settings & s = read->GetProfileSettings();
  EXPECT_FALSE(s.IsEnabled());
  EXPECT_EQ(s.step, 0.0);
  EXPECT_EQ(s.sigma, 0.0);
  EXPECT_EQ(s.halfLength, 0u);
  EXPECT_EQ(s.levels, 0u);
  EXPECT_EQ(s.intensityScale, 0.0);
  for (const auto & m : read->GetMasses())
  {
    EXPECT_TRUE(m.profile.empty());
  }
}

TEST(SMSMProfileFile, AppendAndDeepCopyKeepTheSettings)
{
  const auto model = ProfileModel();
  auto       copy = ModelType::New();
  copy->DeepCopy(model);
  EXPECT_TRUE(SameBits(copy->GetProfileSettings().step, model->GetProfileSettings().step));
  EXPECT_EQ(copy->GetProfileSettings().levels, 2u);
  EXPECT_EQ(copy->GetMass(0).profile, model->GetMass(0).profile);
  ASSERT_NO_THROW(copy->Validate());

  // Appending a model with profiles to one without takes its settings; the profiles come along.
  auto plain = itk::SMSMTest::MakeOctahedronModel();
  plain->Append(*model);
  EXPECT_TRUE(plain->GetProfileSettings().IsEnabled());
  EXPECT_EQ(plain->GetProfileSettings().halfLength, 3u);
  EXPECT_EQ(plain->GetMass(7).profile, model->GetMass(0).profile);
  EXPECT_TRUE(plain->GetMass(0).profile.empty());

  // Appending to a model with settings keeps its own.
  auto     other = itk::SMSMTest::MakeOctahedronModel();
  Settings s = TwoLevelSettings();
  s.step = 2.0;
  s.halfLength = 5;
  other->SetProfileSettings(s);
  other->Append(*plain);
  EXPECT_EQ(other->GetProfileSettings().step, 2.0);
  EXPECT_EQ(other->GetProfileSettings().halfLength, 5u);

  // Initialize() clears them.
  copy->Initialize();
  EXPECT_FALSE(copy->GetProfileSettings().IsEnabled());
}

TEST(SMSMProfileFile, OutOfRangeSettingsAreRefused)
{
  auto           model = ProfileModel();
  const Settings good = TwoLevelSettings();
  auto           expectRefused = [&model, &good](const Settings & s, const char * what) {
    EXPECT_THROW(model->SetProfileSettings(s), itk::ExceptionObject) << what;
    // A refused value leaves the settings as they were.
    EXPECT_TRUE(SameBits(model->GetProfileSettings().step, good.step)) << what;
    EXPECT_EQ(model->GetProfileSettings().levels, good.levels) << what;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Settings     s = good;
  s.levels = 9;
  expectRefused(s, "levels 9");
  s.levels = 5;
  expectRefused(s, "levels 5");
  s = good;
  s.levels = 0; // step > 0 with no levels: half enabled
  expectRefused(s, "levels 0 with a step");
  s = good;
  s.step = 0.0; // levels > 0 with no step
  expectRefused(s, "step 0 with levels");
  s.step = -1.0;
  expectRefused(s, "negative step");
  s.step = nan;
  expectRefused(s, "NaN step");
  s.step = inf;
  expectRefused(s, "infinite step");
  s = good;
  s.sigma = -0.5;
  expectRefused(s, "negative sigma");
  s.sigma = nan;
  expectRefused(s, "NaN sigma");
  s = good;
  s.halfLength = 0;
  expectRefused(s, "half length 0");
  s.halfLength = 33;
  expectRefused(s, "half length 33");
  s = good;
  s.intensityScale = -1.0;
  expectRefused(s, "negative intensity scale");
  s.intensityScale = inf;
  expectRefused(s, "infinite intensity scale");

  // The limits themselves are accepted.
  s = good;
  s.levels = 4;
  s.halfLength = 32;
  s.sigma = 0.0;
  s.intensityScale = 0.0;
  EXPECT_NO_THROW(model->SetProfileSettings(s));
  s.levels = 1;
  s.halfLength = 1;
  EXPECT_NO_THROW(model->SetProfileSettings(s));
}

TEST(SMSMProfileFile, ValidateChecksTheProfiles)
{
  {
    auto model = ProfileModel();
    ASSERT_NO_THROW(model->Validate());
    model->GetMasses()[1].profile.pop_back(); // 15 values, settings ask for 16
    EXPECT_THROW(model->Validate(), itk::ExceptionObject);
  }
  {
    auto model = ProfileModel();
    model->GetMasses()[1].profile.push_back(0.5f); // 17 values
    EXPECT_THROW(model->Validate(), itk::ExceptionObject);
  }
  {
    // One level's worth only.
    auto model = ProfileModel();
    model->GetMasses()[2].profile.resize(8);
    EXPECT_THROW(model->Validate(), itk::ExceptionObject);
  }
  for (const float bad : { std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity() })
  {
    auto model = ProfileModel();
    model->GetMasses()[3].profile[9] = bad;
    try
    {
      model->Validate();
      ADD_FAILURE() << "a profile with " << bad << " was accepted";
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string what = e.GetDescription();
      EXPECT_NE(what.find("non-finite"), std::string::npos) << what;
      EXPECT_NE(what.find("mass 3"), std::string::npos) << what;
    }
  }
  {
    // A profile in a model without settings.
    auto model = itk::SMSMTest::MakeOctahedronModel();
    model->GetMasses()[0].profile.assign(16, 0.25f);
    EXPECT_THROW(model->Validate(), itk::ExceptionObject);
  }
  {
    // The writer validates: a bad profile is not written.
    itk::SMSMTest::TemporaryFolder folder;
    auto                           model = ProfileModel();
    model->GetMasses()[4].profile[0] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(itk::WriteStableMassSpringModel(model, folder.File("bad.vtp")), itk::ExceptionObject);
  }
  {
    // Settings changed under existing profiles: the sizes no longer match.
    auto     model = ProfileModel();
    Settings s = TwoLevelSettings();
    s.levels = 3;
    model->SetProfileSettings(s);
    EXPECT_THROW(model->Validate(), itk::ExceptionObject);
  }
}
