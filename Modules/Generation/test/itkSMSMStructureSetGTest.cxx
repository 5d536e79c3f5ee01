/*=========================================================================
 *
 *  StableMassSpringModels: tests of models of several structures
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMStructureSet.h"
#include "itkSMSMStructureSetSettings.h"
#include "itkSMSMStructureSetPhantom.h"
#include "itkSMSMTestUtilities.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include "gtest/gtest.h"

#include <fstream>
#include <map>
#include <regex>
#include <set>

namespace
{
using ModelType = itk::StableMassSpringModel;

struct Sample
{
  itk::SMSMTest::StructureSetPhantom     phantom;
  ModelType::Pointer                     set;
  std::vector<itk::SMSMStructureSummary> summaries;
};

const Sample &
TheSample()
{
  static const Sample sample = []() {
    Sample       s;
    const double noShift[3] = { 0.0, 0.0, 0.0 };
    s.phantom = itk::SMSMTest::MakeStructureSetPhantom(noShift, 1.0, 4.0);
    auto generator = itk::SMSMStructureGeneratorType::New();
    generator->SetSegmentation(s.phantom.labels);
    generator->SetIntensityImage(s.phantom.image);
    s.set = itk::SMSMGenerateStructureSet(generator, { 11, 12, 13 }, &s.summaries);
    return s;
  }();
  return sample;
}

int
StructureOf(const ModelType & model, ModelType::MassIndexType mass)
{
  return model.GetGroups()[model.GetMasses()[mass].group].structure;
}

template <typename F>
void
ExpectThrowWith(F f, const std::string & text)
{
  try
  {
    f();
    ADD_FAILURE() << "no exception; expected one with '" << text << "'";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find(text), std::string::npos) << e.GetDescription();
  }
}
} // namespace

TEST(SMSMStructureSet, OneSubModelPerLabelWithTheSampleContacts)
{
  const Sample &    sample = TheSample();
  const ModelType & set = *sample.set;
  EXPECT_EQ(set.GetStructureLabels(), (std::vector<int>{ 11, 12, 13 }));
  EXPECT_NO_THROW(set.Validate());
  EXPECT_TRUE(set.HasPlacementImage());
  std::size_t total = 0;
  for (std::size_t s = 0; s < 3; ++s)
  {
    const int  label = set.GetStructureLabels()[s];
    const auto sub = itk::SMSMExtractStructure(set, label);
    EXPECT_NO_THROW(sub->Validate());
    EXPECT_FALSE(sub->HasStructures());
    EXPECT_GT(sub->GetNumberOfFaces(), 40u) << label;
    const auto check = sub->CheckSurface();
    EXPECT_TRUE(check.closed && check.manifold) << label;
    // Its volume within 15% of the sample's voxels of that label (the automatic detail of a 10 mm slab is coarse).
    const auto & summary = sample.summaries[s];
    EXPECT_EQ(summary.label, label);
    EXPECT_NEAR(check.enclosedVolume, summary.volume, 0.15 * summary.volume) << label;
    EXPECT_GT(summary.fidelity, 0.9) << label;
    EXPECT_EQ(sub->GetGenerationParameters().count("generator.fidelity_dice"), 1u);
    EXPECT_EQ(sub->GetGroup(0).name, "object");
    EXPECT_EQ(set.GetGroup(static_cast<ModelType::GroupIndexType>(2 * s)).name,
              "label " + std::to_string(label) + " object");
    total += sub->GetNumberOfMasses();
  }
  EXPECT_EQ(total, set.GetNumberOfMasses());
  // The exact sample volumes: the voxels of each label.
  std::map<int, double> voxels;
  for (itk::ImageRegionConstIterator<itk::Image<float, 3>> it(sample.phantom.labels,
                                                              sample.phantom.labels->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    voxels[static_cast<int>(it.Get())] += 1.0;
  }
  for (const auto & summary : sample.summaries)
  {
    EXPECT_DOUBLE_EQ(summary.volume, voxels[summary.label]);
  }
  // Contacts: 11 touches 12 and 12 touches 13 in both directions; 11 and 13 never meet. Each pair of masses lies
  // within about a surface edge (they sit on the two sides of one boundary).
  std::set<std::pair<int, int>> pairs;
  for (const ModelType::Contact & c : set.GetContacts())
  {
    const int a = StructureOf(set, c.first);
    const int b = StructureOf(set, c.second);
    pairs.insert({ a, b });
    EXPECT_LT(set.GetMasses()[c.first].position.EuclideanDistanceTo(set.GetMasses()[c.second].position), 6.0);
  }
  EXPECT_EQ(pairs, (std::set<std::pair<int, int>>{ { 11, 12 }, { 12, 11 }, { 12, 13 }, { 13, 12 } }));
  // The flat contact faces hold a part of each surface, not the whole.
  EXPECT_GT(set.GetContacts().size(), 20u);
  EXPECT_LT(set.GetContacts().size(), set.GetNumberOfMasses() / 2);
}

TEST(SMSMStructureSet, FileRoundTripKeepsStructuresAndContacts)
{
  const ModelType &              set = *TheSample().set;
  itk::SMSMTest::TemporaryFolder folder;
  const std::string              file = folder.File("set.vtp");
  itk::WriteStableMassSpringModel(&set, file);
  const std::string text = itk::SMSMTest::ReadTextFile(file);
  EXPECT_NE(text.find("SMSMGroupStructures"), std::string::npos);
  const auto read = itk::ReadStableMassSpringModel(file);
  EXPECT_EQ(read->GetStructureLabels(), set.GetStructureLabels());
  ASSERT_EQ(read->GetContacts().size(), set.GetContacts().size());
  for (std::size_t c = 0; c < set.GetContacts().size(); ++c)
  {
    EXPECT_EQ(read->GetContacts()[c].first, set.GetContacts()[c].first);
    EXPECT_EQ(read->GetContacts()[c].second, set.GetContacts()[c].second);
  }
  const auto sub = itk::SMSMExtractStructure(*read, 12);
  const auto original = itk::SMSMExtractStructure(set, 12);
  EXPECT_EQ(sub->GetNumberOfMasses(), original->GetNumberOfMasses());
  EXPECT_EQ(sub->GetProfileSettings().intensityScale, original->GetProfileSettings().intensityScale);
  EXPECT_EQ(sub->GetGenerationParameters(), original->GetGenerationParameters());

  // A model of one structure is still written as version 4 (no structure arrays) and reads as before.
  const std::string single = folder.File("single.vtp");
  itk::WriteStableMassSpringModel(original, single);
  const std::string singleText = itk::SMSMTest::ReadTextFile(single);
  EXPECT_EQ(singleText.find("SMSMGroupStructures"), std::string::npos);
  EXPECT_FALSE(itk::ReadStableMassSpringModel(single)->HasStructures());

  // The structure arrays in a file that says version 4: refused, naming what is wrong.
  const std::regex  versionArray("<DataArray[^>]*Name=\"SMSMFormatVersion\"[^>]*>[^<]*</DataArray>");
  const std::string edited =
    std::regex_replace(text,
                       versionArray,
                       "<DataArray type=\"Int32\" Name=\"SMSMFormatVersion\" NumberOfTuples=\"1\" format=\"binary\">"
                       "AQAAAACAAAAEAAAADAAAAA==eJxjYWBgAAAAFAAF</DataArray>");
  const std::string version4 = folder.File("version4.vtp");
  std::ofstream(version4, std::ios::binary) << edited;
  ExpectThrowWith([&]() { itk::ReadStableMassSpringModel(version4); }, "several structures");
}

TEST(SMSMStructureSet, RefusesWhatIsNotASetOfLabels)
{
  const Sample & sample = TheSample();
  auto           generator = itk::SMSMStructureGeneratorType::New();
  generator->SetSegmentation(sample.phantom.labels);
  ExpectThrowWith([&]() { itk::SMSMGenerateStructureSet(generator, { 11, 99 }); }, "label 99");
  ExpectThrowWith([&]() { itk::SMSMGenerateStructureSet(generator, { 11 }); }, "at least two labels");
  ExpectThrowWith([&]() { itk::SMSMGenerateStructureSet(generator, { 11, 12, 11 }); }, "given twice");
  ExpectThrowWith([&]() { itk::SMSMExtractStructure(*sample.set, 14); }, "no structure of label 14");
  // An intensity image is not a label map.
  ExpectThrowWith([&]() { itk::SMSMLabelsInImage(sample.phantom.image, 0.0); }, "not a label");
  // --all-labels: every label, or those of at least the minimum volume.
  EXPECT_EQ(itk::SMSMLabelsInImage(sample.phantom.labels, 0.0), (std::vector<int>{ 11, 12, 13 }));
  // 11 and 13 are mirror images of each other (the same volume); 12, the slab between them, is larger.
  EXPECT_EQ(sample.summaries[0].volume, sample.summaries[2].volume);
  EXPECT_EQ(itk::SMSMLabelsInImage(sample.phantom.labels, sample.summaries[0].volume),
            (std::vector<int>{ 11, 12, 13 }));
  EXPECT_EQ(itk::SMSMLabelsInImage(sample.phantom.labels, sample.summaries[0].volume + 1.0), (std::vector<int>{ 12 }));

  // A model whose groups belong to a structure only in part, and contacts that are not between two structures.
  auto broken = ModelType::New();
  broken->DeepCopy(sample.set);
  broken->GetGroup(0).structure = 0;
  ExpectThrowWith([&]() { broken->Validate(); }, "belong to a structure");
  broken->DeepCopy(sample.set);
  const ModelType::Contact first = broken->GetContacts().front();
  broken->SetContacts({ { first.first, first.first } });
  ExpectThrowWith([&]() { broken->Validate(); }, "not surface masses of two different structures");
  broken->SetContacts({ { first.first, static_cast<ModelType::MassIndexType>(broken->GetNumberOfMasses()) } });
  ExpectThrowWith([&]() { broken->Validate(); }, "contact 0 joins");
}

TEST(SMSMStructureSetSettings, TheTableChoosesTheLabelsAndRefusesContradictions)
{
  const Sample & sample = TheSample();
  const auto     labelsOf = [&](const std::vector<std::pair<std::string, std::string>> & given) {
    itk::SMSMStructureSetSettings settings;
    for (const auto & entry : given)
    {
      settings.SetText(entry.first, entry.second);
    }
    return settings.Labels(sample.phantom.labels);
  };
  EXPECT_EQ(labelsOf({ { "labels", "13,11" } }), (std::vector<int>{ 13, 11 }));
  EXPECT_EQ(labelsOf({ { "all_labels", "on" } }), (std::vector<int>{ 11, 12, 13 }));
  EXPECT_EQ(labelsOf({ { "all_labels", "on" }, { "min_volume", std::to_string(sample.summaries[0].volume - 1.0) } }),
            (std::vector<int>{ 11, 12, 13 }));
  itk::SMSMStructureSetSettings none;
  EXPECT_FALSE(none.Requested());
  EXPECT_FALSE(none.GetFlag("all_labels"));
  // Settings out of range or contradicting each other: argument errors, naming the setting.
  for (const auto & bad : std::vector<std::vector<std::pair<std::string, std::string>>>{
         { { "labels", "11" } },
         { { "labels", "11,11" } },
         { { "labels", "11,0" } },
         { { "labels", "11,2.5" } },
         { { "labels", "11,70000" } },
         { { "labels", "11,12" }, { "all_labels", "on" } },
         { { "min_volume", "5" } },
         { { "all_labels", "on" }, { "min_volume", "-1" } } })
  {
    EXPECT_THROW(labelsOf(bad), itk::InvalidArgumentError) << bad.front().first << " = " << bad.front().second;
  }
  itk::SMSMStructureSetSettings text;
  EXPECT_THROW(text.SetText("labels", "11,x"), itk::InvalidArgumentError);
  EXPECT_THROW(text.SetNumber("labels", 11.0), itk::InvalidArgumentError);
  // Fewer than two labels of the minimum volume: what the image holds, not an argument error.
  ExpectThrowWith([&]() { labelsOf({ { "all_labels", "on" }, { "min_volume", "1e9" } }); }, "needs two");
}
