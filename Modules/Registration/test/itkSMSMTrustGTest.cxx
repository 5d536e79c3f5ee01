/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Trust in every result: the placement's limits, its independence of the image's storage order, the quality
// score's verdict on good and failed results, the convergence status, and thin objects that generate and place.
#include "itkSMSMAutomaticPlacement.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSMSMSegmentationMetrics.h"
#include "itkStableMassSpringModelGenerator.h"
#include "itkTranslationTransform.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

namespace
{
using ImageType = itk::SMSMPhantomImageType;
using MaskType = itk::SMSMPhantomLabelImageType;
using ModelType = itk::StableMassSpringModel;
using RegistrationType = itk::SMSMRegistrationFilter<ImageType, MaskType>;

itk::SMSMPhantomParameters
Ventricle(unsigned int seed, double scale = 1.0)
{
  itk::SMSMPhantomParameters p;
  p.kind = itk::SMSMPhantomKind::Ventricle;
  p.size = { { 72, 72, 72 } };
  p.spacing = { { 2.0, 2.0, 2.0 } };
  p.seed = seed;
  p.scale = scale;
  return p;
}

class Trust : public ::testing::Test
{
protected:
  static void
  SetUpTestSuite()
  {
    s_Sample = new itk::SMSMPhantom(itk::MakeSMSMPhantom(Ventricle(1)));
    auto generator = itk::StableMassSpringModelGenerator<MaskType, ImageType>::New();
    generator->ApplyPreset("ventricle");
    generator->SetSegmentation(s_Sample->segmentation);
    generator->SetIntensityImage(s_Sample->image);
    generator->Update();
    s_Model = generator->GetOutput();
    s_Model->DisconnectPipeline();
    auto p = Ventricle(7);
    p.translation = itk::SMSMPhantomVector(12.0, -8.0, 6.0);
    p.rotationDegrees = 15.0;
    p.rotationAxis = itk::SMSMPhantomVector(0.0, 0.0, 1.0);
    p.deformation = 1.0;
    s_Patient = new itk::SMSMPhantom(itk::MakeSMSMPhantom(p));
  }
  static void
  TearDownTestSuite()
  {
    delete s_Sample;
    delete s_Patient;
    s_Sample = s_Patient = nullptr;
    s_Model = nullptr;
  }

  static RegistrationType::Pointer
  Segment(const ImageType * image, const RegistrationType::TransformType * start, unsigned int iterations = 1000)
  {
    auto registration = RegistrationType::New();
    registration->SetModel(s_Model);
    registration->SetImage(image);
    if (start != nullptr)
    {
      registration->SetInitialTransform(start);
    }
    else
    {
      registration->AutomaticPlacementOn();
    }
    registration->SetMaximumNumberOfIterations(iterations);
    registration->Update();
    return registration;
  }

  static itk::SMSMPhantom * s_Sample;
  static itk::SMSMPhantom * s_Patient;
  static ModelType::Pointer s_Model;
};
itk::SMSMPhantom * Trust::s_Sample = nullptr;
itk::SMSMPhantom * Trust::s_Patient = nullptr;
ModelType::Pointer Trust::s_Model;

/** The same voxels with the first index axis stored the other way round (same physical image). */
ImageType::Pointer
ReversedAlongX(const ImageType * image)
{
  auto         out = ImageType::New();
  const auto & region = image->GetLargestPossibleRegion();
  out->SetRegions(region);
  out->SetSpacing(image->GetSpacing());
  ImageType::IndexType last = region.GetIndex();
  last[0] += static_cast<itk::IndexValueType>(region.GetSize(0)) - 1;
  ImageType::PointType origin;
  image->TransformIndexToPhysicalPoint(last, origin);
  out->SetOrigin(origin);
  auto direction = image->GetDirection();
  for (unsigned int r = 0; r < 3; ++r)
  {
    direction[r][0] = -direction[r][0];
  }
  out->SetDirection(direction);
  out->Allocate();
  const auto nx = static_cast<itk::IndexValueType>(region.GetSize(0));
  for (itk::ImageRegionIteratorWithIndex<ImageType> it(out, region); !it.IsAtEnd(); ++it)
  {
    ImageType::IndexType index = it.GetIndex();
    index[0] = nx - 1 - index[0];
    it.Set(image->GetPixel(index));
  }
  return out;
}
} // namespace

TEST_F(Trust, ModelCarriesAWideCopyAroundTheTightOne)
{
  ASSERT_TRUE(s_Model->HasPlacementImage());
  ASSERT_TRUE(s_Model->HasPlacementContext());
  const auto & tight = s_Model->GetPlacementImage();
  const auto & wide = s_Model->GetPlacementContext();
  for (unsigned int d = 0; d < 3; ++d)
  {
    // The wide copy covers the tight one (within the sample) on a grid at least as coarse.
    EXPECT_LE(wide.origin[d], tight.origin[d] + 1e-6);
    EXPECT_GE(wide.origin[d] + (wide.size[d] - 1) * wide.spacing[d],
              tight.origin[d] + (tight.size[d] - 1) * tight.spacing[d] - 1e-6);
    EXPECT_GE(wide.spacing[d], tight.spacing[d]);
  }
}

TEST_F(Trust, GoodResultIsTrustedAndConverges)
{
  const auto   registration = Segment(s_Patient->image, nullptr);
  const auto & quality = registration->GetQuality();
  const double dice =
    itk::ComputeSMSMSegmentationMetrics(s_Patient->segmentation, registration->GetSegmentation()).dice;
  EXPECT_GT(dice, 0.85);
  EXPECT_TRUE(registration->GetAutomaticPlacementResult().trusted);
  EXPECT_FALSE(quality.review) << quality.score;
  EXPECT_GE(quality.score, itk::SMSMSegmentationQuality::ReviewThreshold);
  EXPECT_GT(quality.anatomyMatch, 0.25);
  EXPECT_STREQ(registration->GetStatus(), "converged");
  EXPECT_TRUE(registration->GetConverged());
  const auto & perMass = registration->GetOutputModel()->GetMassQuality();
  ASSERT_EQ(perMass.size(), s_Model->GetNumberOfMasses());
  for (const float q : perMass)
  {
    EXPECT_GE(q, 0.0f);
    EXPECT_LE(q, 1.0f);
  }
}

TEST_F(Trust, ModelThatCannotReproduceItsSampleIsFlagged)
{
  // The same good run, with the model's recorded fidelity (its own rest shape against its sample) set to values a
  // model of a structure a few voxels across gets: the score falls with it, and the reason names the remedy.
  const double recorded = std::stod(s_Model->GetGenerationParameters().at("generator.fidelity_dice"));
  EXPECT_GE(recorded, 0.9);
  const auto good = Segment(s_Patient->image, nullptr);
  EXPECT_NEAR(good->GetQuality().modelFidelity, recorded, 1e-6);
  EXPECT_DOUBLE_EQ(good->GetQuality().factors[5], 1.0);
  const ModelType::ParameterMap parameters = s_Model->GetGenerationParameters();
  for (const double fidelity : { 0.78, 0.7, 0.5 })
  {
    auto copy = parameters;
    copy["generator.fidelity_dice"] = std::to_string(fidelity);
    s_Model->SetGenerationParameters(copy);
    const auto   run = Segment(s_Patient->image, nullptr);
    const auto & quality = run->GetQuality();
    EXPECT_NEAR(quality.modelFidelity, fidelity, 1e-6);
    EXPECT_NEAR(quality.factors[5], std::clamp((fidelity - 0.7) / 0.2, 0.0, 1.0), 1e-9);
    EXPECT_TRUE(quality.review) << fidelity << ": " << quality.score;
    ASSERT_FALSE(quality.reasons.empty());
    EXPECT_NE(quality.reasons.back().find("reproduces its own sample poorly"), std::string::npos);
  }
  // A model without the record (an older file, a hand-made model) is not penalised.
  auto copy = parameters;
  copy.erase("generator.fidelity_dice");
  s_Model->SetGenerationParameters(copy);
  const auto   unrecordedRun = Segment(s_Patient->image, nullptr);
  const auto & unrecorded = unrecordedRun->GetQuality();
  EXPECT_LT(unrecorded.modelFidelity, 0.0);
  EXPECT_DOUBLE_EQ(unrecorded.factors[5], 1.0);
  EXPECT_NEAR(unrecorded.score, good->GetQuality().score, 1e-9);
  s_Model->SetGenerationParameters(parameters);
}

TEST_F(Trust, WrongStartIsFlagged)
{
  // The model started 40 mm beside the patient's ventricle, without automatic placement.
  auto start = itk::TranslationTransform<double, 3>::New();
  auto offset = start->GetParameters();
  offset[0] = 52.0;
  offset[1] = -8.0;
  offset[2] = 6.0;
  start->SetParameters(offset);
  const auto   registration = Segment(s_Patient->image, start);
  const double dice =
    itk::ComputeSMSMSegmentationMetrics(s_Patient->segmentation, registration->GetSegmentation()).dice;
  EXPECT_LT(dice, 0.5);
  EXPECT_TRUE(registration->GetQuality().review) << registration->GetQuality().score;
  EXPECT_FALSE(registration->GetQuality().reasons.empty());
}

TEST_F(Trust, ImageWithoutTheStructureIsFlagged)
{
  // Noise of the patient's intensity range, nothing else: whatever the model finds is not its structure.
  auto noise = ImageType::New();
  noise->CopyInformation(s_Patient->image);
  noise->SetRegions(s_Patient->image->GetLargestPossibleRegion());
  noise->Allocate();
  unsigned int state = 12345;
  for (itk::ImageRegionIterator<ImageType> it(noise, noise->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    state = state * 1664525u + 1013904223u;
    it.Set(100.0f * static_cast<float>(state >> 8) / static_cast<float>(1u << 24));
  }
  try
  {
    const auto registration = Segment(noise, nullptr);
    EXPECT_TRUE(registration->GetQuality().review) << registration->GetQuality().score;
  }
  catch (const itk::ExceptionObject & e)
  {
    // A refusal is as good as a flag: no confident segmentation comes back.
    SUCCEED() << e.GetDescription();
  }
}

TEST_F(Trust, PlacementDoesNotDependOnTheStorageOrder)
{
  const auto   reversed = ReversedAlongX(s_Patient->image);
  const auto   a = itk::SMSMFindAutomaticPlacement(*s_Model, s_Patient->image.GetPointer());
  const auto   b = itk::SMSMFindAutomaticPlacement(*s_Model, reversed.GetPointer());
  const auto & box = s_Model->ComputeBoundingBox();
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    itk::Point<double, 3> p;
    for (unsigned int d = 0; d < 3; ++d)
    {
      p[d] = ((corner >> d) & 1u) ? box.second[d] : box.first[d];
    }
    EXPECT_LT(a.transform->TransformPoint(p).EuclideanDistanceTo(b.transform->TransformPoint(p)), 1e-3);
  }
}

TEST_F(Trust, BoundsAreLimitsOfTheSearch)
{
  // A patient 30% larger than the sample, searched with a scale limit of 1.1: no pose beyond the limit comes back.
  const auto                         larger = itk::MakeSMSMPhantom(Ventricle(7, 1.3));
  itk::SMSMAutomaticPlacementOptions options;
  options.maximumScale = 1.1;
  const auto limited = itk::SMSMFindAutomaticPlacement(*s_Model, larger.image.GetPointer(), options);
  EXPECT_LE(limited.scale, 1.1 + 1e-9);
  const auto free = itk::SMSMFindAutomaticPlacement(*s_Model, larger.image.GetPointer());
  EXPECT_NEAR(free.scale, 1.3, 0.08);
  // No pose within a rotation limit of 0 degrees (other than none): the identity start is the only candidate left,
  // so the result never rotates.
  options = itk::SMSMAutomaticPlacementOptions{};
  options.maximumRotationDegrees = 1e-6;
  const auto still = itk::SMSMFindAutomaticPlacement(*s_Model, s_Patient->image.GetPointer(), options);
  EXPECT_LE(still.rotationDegrees, 1e-3);
}

TEST_F(Trust, PlaceOnlySaysSo)
{
  const auto registration = Segment(s_Patient->image, nullptr, 0);
  EXPECT_STREQ(registration->GetStatus(), "placed only");
  EXPECT_FALSE(registration->GetConverged());
  EXPECT_EQ(registration->GetNumberOfIterationsRun(), 0u);
}

// Objects thinner than the placement copy's grid still generate with the defaults, keep their placement copy, and
// place themselves.
namespace
{
MaskType::Pointer
Mask(const std::function<bool(double, double, double)> & inside)
{
  auto               mask = MaskType::New();
  MaskType::SizeType size{ { 90, 60, 60 } };
  mask->SetRegions(MaskType::RegionType(size));
  ImageType::SpacingType spacing;
  spacing.Fill(1.0);
  mask->SetSpacing(spacing);
  mask->Allocate();
  for (itk::ImageRegionIteratorWithIndex<MaskType> it(mask, mask->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const auto & i = it.GetIndex();
    it.Set(inside(i[0] - 45.0, i[1] - 30.0, i[2] - 30.0) ? 1 : 0);
  }
  return mask;
}

void
ExpectGeneratesAndPlaces(const MaskType * mask, const std::string & what, bool surface = true)
{
  auto generator = itk::StableMassSpringModelGenerator<MaskType, ImageType>::New();
  generator->SetSegmentation(mask);
  if (!surface)
  {
    generator->GenerateSurfaceOff();
    generator->SetSensorSpacing(5.0);
  }
  ASSERT_NO_THROW(generator->Update()) << what;
  ModelType::Pointer model = generator->GetOutput();
  ASSERT_TRUE(model->HasPlacementImage()) << what;
  ASSERT_TRUE(model->HasPlacementContext()) << what;
  // The model places itself in its own sample image (the smoothed mask) where it lies.
  auto image = ImageType::New();
  image->CopyInformation(mask);
  image->SetRegions(mask->GetLargestPossibleRegion());
  image->Allocate();
  itk::ImageRegionConstIterator<MaskType> in(mask, mask->GetLargestPossibleRegion());
  for (itk::ImageRegionIterator<ImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it, ++in)
  {
    it.Set(in.Get() ? 100.0f : 10.0f);
  }
  const auto            found = itk::SMSMFindAutomaticPlacement(*model, image.GetPointer());
  const auto &          box = model->ComputeBoundingBox();
  itk::Point<double, 3> centre;
  for (unsigned int d = 0; d < 3; ++d)
  {
    centre[d] = 0.5 * (box.first[d] + box.second[d]);
  }
  EXPECT_LT(found.transform->TransformPoint(centre).EuclideanDistanceTo(centre), 3.0) << what;
}
} // namespace

TEST(ThinObjects, RodTwoVoxelsThick)
{
  const auto rod =
    Mask([](double x, double y, double z) { return std::abs(x) <= 30 && y >= 0 && y < 2 && z >= 0 && z < 2; });
  ExpectGeneratesAndPlaces(rod, "rod");
  ExpectGeneratesAndPlaces(rod, "rod, no surface, sensor spacing 5 mm", false);
}

TEST(ThinObjects, OneVoxelShell)
{
  ExpectGeneratesAndPlaces(Mask([](double x, double y, double z) {
                             const double r = std::sqrt(x * x + y * y + z * z);
                             return r >= 14.0 && r < 15.0;
                           }),
                           "shell");
}

TEST(ThinObjects, PlateOneVoxelThick)
{
  ExpectGeneratesAndPlaces(
    Mask([](double x, double y, double z) { return std::abs(x) <= 25 && std::abs(y) <= 18 && z == 0; }), "plate");
}

TEST(ThinObjects, CurvedSheet)
{
  ExpectGeneratesAndPlaces(Mask([](double x, double y, double z) {
                             const double r = std::sqrt(y * y + (z + 10) * (z + 10));
                             return std::abs(x) <= 25 && r >= 20.0 && r < 21.0 && z > -10;
                           }),
                           "curved sheet");
}

// Where the image shows no boundary, the model holds its shape: a ball whose neighbour on one side has the ball's
// own intensity (the boundary there is invisible) does not grow into the neighbour, and fewer of its contour
// sensors find a confident match than on the ball alone.
namespace
{
ImageType::Pointer
BallImage(bool neighbour, MaskType::Pointer * mask = nullptr)
{
  auto                image = ImageType::New();
  ImageType::SizeType size{ { 64, 64, 64 } };
  image->SetRegions(ImageType::RegionType(size));
  ImageType::SpacingType spacing;
  spacing.Fill(1.0);
  image->SetSpacing(spacing);
  image->Allocate();
  MaskType::Pointer ball = MaskType::New();
  ball->CopyInformation(image);
  ball->SetRegions(image->GetLargestPossibleRegion());
  ball->Allocate();
  unsigned int state = 99;
  for (itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const auto & i = it.GetIndex();
    const double x = i[0] - 31.5, y = i[1] - 31.5, z = i[2] - 31.5;
    const bool   inside = x * x + y * y + z * z <= 14.0 * 14.0;
    const bool   slab = neighbour && x > 8.0 && std::abs(y) < 9.0 && std::abs(z) < 9.0;
    state = state * 1664525u + 1013904223u;
    const float noise = 4.0f * (static_cast<float>(state >> 8) / static_cast<float>(1u << 24) - 0.5f);
    it.Set((inside || slab ? 100.0f : 20.0f) + noise);
    ball->SetPixel(i, inside ? 1 : 0);
  }
  if (mask != nullptr)
  {
    *mask = ball;
  }
  return image;
}
} // namespace

TEST(NoDriftWithoutEvidence, InvisibleBoundaryHoldsTheShape)
{
  MaskType::Pointer ball;
  const auto        sample = BallImage(false, &ball);
  auto              generator = itk::StableMassSpringModelGenerator<MaskType, ImageType>::New();
  generator->SetSegmentation(ball);
  generator->SetIntensityImage(sample);
  generator->Update();
  const ModelType::Pointer model = generator->GetOutput();
  const auto               segment = [&](const ImageType * image) {
    auto registration = RegistrationType::New();
    registration->SetModel(model);
    registration->SetImage(image);
    registration->Update();
    return registration;
  };
  const auto   alone = segment(BallImage(false));
  const auto   joined = segment(BallImage(true));
  const auto   metricsAlone = itk::ComputeSMSMSegmentationMetrics(ball, alone->GetSegmentation());
  const auto   metricsJoined = itk::ComputeSMSMSegmentationMetrics(ball, joined->GetSegmentation());
  const double shareAlone = alone->GetQuality().confidentContourShare;
  const double shareJoined = joined->GetQuality().confidentContourShare;
  std::cout << "ball alone: Dice " << metricsAlone.dice << ", confident contour sensors " << shareAlone
            << "; with a neighbour of its intensity: Dice " << metricsJoined.dice << ", " << shareJoined << std::endl;
  EXPECT_GT(metricsAlone.dice, 0.95);
  EXPECT_GT(metricsJoined.dice, 0.94);
  EXPECT_LT(shareJoined, shareAlone - 0.05);
  // The volume grows into the neighbour by less than 10% (the slab's sides, a few millimetres out, still give some
  // sensors an edge of their polarity).
  std::size_t volume = 0;
  for (itk::ImageRegionConstIterator<MaskType> it(joined->GetSegmentation(),
                                                  joined->GetSegmentation()->GetLargestPossibleRegion());
       !it.IsAtEnd();
       ++it)
  {
    volume += it.Get() ? 1 : 0;
  }
  EXPECT_LT(volume, 1.10 * (4.0 / 3.0) * M_PI * 14.0 * 14.0 * 14.0);
}
