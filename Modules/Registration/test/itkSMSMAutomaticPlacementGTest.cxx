/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Automatic placement on the phantoms: patients far from the sample's frame (translated up to 40 mm, rotated up to
// 30 degrees, scaled 0.8-1.25, on other grids and orientations) segment as well as when placed from their true
// transform.
#include "itkSMSMAutomaticPlacement.h"
#include "itkSMSMPlacementImage.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMRegistrationFilter.h"
#include "itkSMSMSegmentationMetrics.h"
#include "itkSimilarity3DTransform.h"
#include "itkStableMassSpringModelGenerator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace
{
using ImageType = itk::SMSMPhantomImageType;
using MaskType = itk::SMSMPhantomLabelImageType;
using ModelType = itk::StableMassSpringModel;
using RegistrationType = itk::SMSMRegistrationFilter<ImageType, MaskType>;

ModelType::Pointer
GenerateModel(const itk::SMSMPhantom & sample, const std::string & preset, bool withImage = true)
{
  auto generator = itk::StableMassSpringModelGenerator<MaskType, ImageType>::New();
  generator->ApplyPreset(preset);
  generator->SetSegmentation(sample.segmentation);
  if (withImage)
  {
    generator->SetIntensityImage(sample.image);
  }
  generator->Update();
  ModelType::Pointer model = generator->GetOutput();
  model->DisconnectPipeline();
  return model;
}

/** The similarity from the sample's frame to the patient's (both phantoms rotate about the world origin; the
 * sample is untransformed). */
itk::Similarity3DTransform<double>::Pointer
TrueTransform(const itk::SMSMPhantomParameters & patient)
{
  auto                   transform = itk::Similarity3DTransform<double>::New();
  itk::Versor<double>    versor;
  itk::Vector<double, 3> axis = patient.rotationAxis;
  axis.Normalize();
  versor.Set(axis, patient.rotationDegrees * M_PI / 180.0);
  transform->SetRotation(versor);
  transform->SetScale(patient.scale);
  transform->SetTranslation(patient.translation);
  return transform;
}

double
Dice(const ModelType *                       model,
     const itk::SMSMPhantom &                patient,
     const RegistrationType::TransformType * transform,
     RegistrationType::Pointer *             filterOut = nullptr)
{
  auto registration = RegistrationType::New();
  registration->SetModel(model);
  registration->SetImage(patient.image);
  if (transform != nullptr)
  {
    registration->SetInitialTransform(transform);
  }
  else
  {
    registration->AutomaticPlacementOn();
  }
  registration->Update();
  if (filterOut != nullptr)
  {
    *filterOut = registration;
  }
  return itk::ComputeSMSMSegmentationMetrics(patient.segmentation, registration->GetSegmentation()).dice;
}

itk::Matrix<double, 3, 3>
RotationAboutZ(double degrees)
{
  const double              c = std::cos(degrees * M_PI / 180.0);
  const double              s = std::sin(degrees * M_PI / 180.0);
  itk::Matrix<double, 3, 3> m;
  m.SetIdentity();
  m[0][0] = c;
  m[0][1] = -s;
  m[1][0] = s;
  m[1][1] = c;
  return m;
}

class VentriclePlacement : public ::testing::Test
{
protected:
  static void
  SetUpTestSuite()
  {
    itk::SMSMPhantomParameters p;
    p.kind = itk::SMSMPhantomKind::Ventricle;
    p.size = { { 64, 64, 64 } };
    p.spacing = { { 2.0, 2.0, 2.0 } };
    p.seed = 1;
    s_Sample = new itk::SMSMPhantom(itk::MakeSMSMPhantom(p));
    s_Model = GenerateModel(*s_Sample, "ventricle");
  }
  static void
  TearDownTestSuite()
  {
    delete s_Sample;
    s_Sample = nullptr;
    s_Model = nullptr;
  }

  /** A patient on a larger grid (so that the moved ventricle stays inside), seed 7, deformed 1.5 mm. */
  static itk::SMSMPhantomParameters
  Patient(double tx, double ty, double tz, double degrees, itk::Vector<double, 3> axis, double scale)
  {
    itk::SMSMPhantomParameters p;
    p.kind = itk::SMSMPhantomKind::Ventricle;
    p.size = { { 84, 84, 84 } };
    p.spacing = { { 2.2, 2.2, 2.2 } };
    p.seed = 7;
    p.translation = itk::SMSMPhantomVector(tx, ty, tz);
    p.rotationDegrees = degrees;
    p.rotationAxis = axis;
    p.scale = scale;
    p.deformation = 1.5;
    return p;
  }

  static void
  ExpectLikeTrueTransform(const itk::SMSMPhantomParameters & parameters, const std::string & what)
  {
    const auto                patient = itk::MakeSMSMPhantom(parameters);
    const auto                truth = TrueTransform(parameters);
    RegistrationType::Pointer automatic;
    const double              placed = Dice(s_Model, patient, truth);
    const double              found = Dice(s_Model, patient, nullptr, &automatic);
    const auto &              result = automatic->GetAutomaticPlacementResult();
    std::cout << what << ": Dice " << found << " placed automatically (MI " << -result.metric << ", scale "
              << result.scale << ", rotation " << result.rotationDegrees << " deg, " << result.seconds << " s), "
              << placed << " from the true transform" << std::endl;
    ASSERT_TRUE(result.transform);
    EXPECT_GE(found, placed - 0.01) << what;
    EXPECT_NEAR(result.scale, parameters.scale, 0.06 * parameters.scale) << what;
    EXPECT_TRUE(result.warnings.empty()) << what << ": " << (result.warnings.empty() ? "" : result.warnings[0]);
    // The point the model's centre goes to is where the truth sends it, within a few mm.
    const auto &          box = s_Model->ComputeBoundingBox();
    itk::Point<double, 3> centre;
    for (unsigned int d = 0; d < 3; ++d)
    {
      centre[d] = 0.5 * (box.first[d] + box.second[d]);
    }
    EXPECT_LT(result.transform->TransformPoint(centre).EuclideanDistanceTo(truth->TransformPoint(centre)), 4.0) << what;
  }

  static itk::SMSMPhantom * s_Sample;
  static ModelType::Pointer s_Model;
};
itk::SMSMPhantom * VentriclePlacement::s_Sample = nullptr;
ModelType::Pointer VentriclePlacement::s_Model;
} // namespace

TEST_F(VentriclePlacement, ModelCarriesACompactPlacementImage)
{
  ASSERT_TRUE(s_Model->HasPlacementImage());
  const auto & placement = s_Model->GetPlacementImage();
  EXPECT_FALSE(placement.fromMask);
  for (unsigned int d = 0; d < 3; ++d)
  {
    EXPECT_GE(placement.size[d], 20u);
    EXPECT_LE(placement.size[d], 48u);
    EXPECT_GE(placement.spacing[d], 2.0); // never finer than the sample
  }
  EXPECT_LT(3 * placement.GetNumberOfVoxels(), 1u << 20);
}

TEST_F(VentriclePlacement, Translated40mm)
{
  ExpectLikeTrueTransform(Patient(40.0, 0.0, 0.0, 0.0, itk::SMSMPhantomVector(1, 0, 0), 1.0), "40 mm along x");
}

TEST_F(VentriclePlacement, MovedRotatedAndLargerOnARotatedGrid)
{
  auto p = Patient(-22.0, 25.0, 15.0, 30.0, itk::SMSMPhantomVector(1, 1, 0), 1.2);
  p.gridDirection = RotationAboutZ(25.0);
  ExpectLikeTrueTransform(p, "(-22, 25, 15) mm, 30 deg about (1, 1, 0), scale 1.2, grid turned 25 deg");
}

TEST_F(VentriclePlacement, MovedRotatedAndSmallerOnAnAnisotropicGrid)
{
  auto p = Patient(0.0, -30.0, 25.0, -30.0, itk::SMSMPhantomVector(0, 1, 1), 0.8);
  p.size = { { 100, 84, 64 } };
  p.spacing = { { 1.8, 2.2, 2.9 } };
  p.defectFraction = 0.25;
  ExpectLikeTrueTransform(p, "(0, -30, 25) mm, -30 deg about (0, 1, 1), scale 0.8, anisotropic grid, defect");
}

TEST_F(VentriclePlacement, ExplicitTransformWins)
{
  const auto patient = itk::MakeSMSMPhantom(Patient(10.0, 0.0, 0.0, 0.0, itk::SMSMPhantomVector(1, 0, 0), 1.0));
  auto       registration = RegistrationType::New();
  registration->SetModel(s_Model);
  registration->SetImage(patient.image);
  registration->AutomaticPlacementOn();
  registration->SetInitialTransform(TrueTransform(patient.configuration));
  registration->SetMaximumNumberOfIterations(0);
  registration->Update();
  EXPECT_TRUE(registration->GetAutomaticPlacementResult().transform.IsNull());
}

TEST_F(VentriclePlacement, BadInputThrows)
{
  // A model without a placement image.
  auto bare = ModelType::New();
  bare->DeepCopy(s_Model);
  bare->RemovePlacementImage();
  const auto patient = itk::MakeSMSMPhantom(Patient(10.0, 0.0, 0.0, 0.0, itk::SMSMPhantomVector(1, 0, 0), 1.0));
  auto       registration = RegistrationType::New();
  registration->SetModel(bare);
  registration->SetImage(patient.image);
  registration->AutomaticPlacementOn();
  try
  {
    registration->Update();
    FAIL() << "no exception";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("no placement image"), std::string::npos) << e.GetDescription();
  }
  // An image far smaller than the object with its margin.
  itk::SMSMPhantomParameters tiny;
  tiny.kind = itk::SMSMPhantomKind::Ventricle;
  tiny.size = { { 12, 12, 12 } };
  tiny.spacing = { { 2.0, 2.0, 2.0 } };
  const auto small = itk::MakeSMSMPhantom(tiny);
  try
  {
    itk::SMSMFindAutomaticPlacement(*s_Model, small.image.GetPointer());
    FAIL() << "no exception";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string text = e.GetDescription();
    EXPECT_NE(text.find("does not overlap"), std::string::npos) << text;
    EXPECT_NE(text.find("at rest"), std::string::npos) << text;
  }
}

TEST_F(VentriclePlacement, DeterministicAndAffineOption)
{
  const auto patient = itk::MakeSMSMPhantom(Patient(20.0, -10.0, 5.0, 20.0, itk::SMSMPhantomVector(0, 0, 1), 1.1));
  const auto a = itk::SMSMFindAutomaticPlacement(*s_Model, patient.image.GetPointer());
  const auto b = itk::SMSMFindAutomaticPlacement(*s_Model, patient.image.GetPointer());
  EXPECT_EQ(a.transform->GetParameters(), b.transform->GetParameters());
  itk::SMSMAutomaticPlacementOptions options;
  options.affine = true;
  const auto c = itk::SMSMFindAutomaticPlacement(*s_Model, patient.image.GetPointer(), options);
  EXPECT_STREQ(c.transform->GetNameOfClass(), "AffineTransform");
  EXPECT_LE(c.metric, a.metric + 1e-9);
  EXPECT_NEAR(c.scale, 1.1, 0.08);
}

TEST(CartilagePlacement, MovedAndRotated)
{
  itk::SMSMPhantomParameters sampleParameters;
  sampleParameters.kind = itk::SMSMPhantomKind::Cartilage;
  sampleParameters.size = { { 80, 80, 80 } };
  sampleParameters.spacing = { { 0.8, 0.8, 0.8 } };
  const auto sample = itk::MakeSMSMPhantom(sampleParameters);
  const auto model = GenerateModel(sample, "cartilage");
  auto       patientParameters = sampleParameters;
  patientParameters.size = { { 96, 96, 96 } };
  patientParameters.seed = 11;
  patientParameters.scale = 1.1;
  patientParameters.rotationDegrees = 25.0;
  patientParameters.rotationAxis = itk::SMSMPhantomVector(0.0, 1.0, 1.0);
  patientParameters.translation = itk::SMSMPhantomVector(12.0, -8.0, 6.0);
  patientParameters.deformation = 0.5;
  patientParameters.gridDirection = RotationAboutZ(-15.0);
  const auto                patient = itk::MakeSMSMPhantom(patientParameters);
  const auto                truth = TrueTransform(patientParameters);
  RegistrationType::Pointer automatic;
  const double              placed = Dice(model, patient, truth);
  const double              found = Dice(model, patient, nullptr, &automatic);
  const auto &              result = automatic->GetAutomaticPlacementResult();
  std::cout << "cartilage: Dice " << found << " placed automatically (MI " << -result.metric << ", scale "
            << result.scale << ", " << result.seconds << " s), " << placed << " from the true transform" << std::endl;
  EXPECT_GE(found, placed - 0.01);
}

// The placement image is physical: one phantom on a coarse grid and on a grid 2.5 times finer (where blocks of
// the fine voxels are averaged before the smoothing) gives the same coarse copy, for the same object box.
TEST(PlacementImage, SameCopyFromCoarseAndFineSampleGrids)
{
  const auto make = [](unsigned int size, double spacing) {
    itk::SMSMPhantomParameters p;
    p.kind = itk::SMSMPhantomKind::Ventricle;
    p.size = { { size, size, size } };
    p.spacing = { { spacing, spacing, spacing } };
    p.noise = 0.0;
    p.blurFWHM = 2.0;
    return itk::MakeSMSMPhantom(p);
  };
  const itk::SMSMPhantom          coarse = make(64, 1.5);
  const itk::SMSMPhantom          fine = make(160, 0.6);
  const itk::SMSMVector3          lower{ -25.0, -25.0, -25.0 };
  const itk::SMSMVector3          upper{ 25.0, 25.0, 25.0 };
  const ModelType::PlacementImage a = itk::SMSMMakePlacementImage(coarse.image, coarse.segmentation, lower, upper, 20);
  const ModelType::PlacementImage b = itk::SMSMMakePlacementImage(fine.image, fine.segmentation, lower, upper, 20);
  ASSERT_EQ(a.size, b.size);
  ASSERT_EQ(a.GetNumberOfVoxels(), b.GetNumberOfVoxels());
  double            sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  std::size_t       sameMask = 0;
  const std::size_t n = a.GetNumberOfVoxels();
  for (std::size_t i = 0; i < n; ++i)
  {
    sa += a.intensities[i];
    sb += b.intensities[i];
    saa += double(a.intensities[i]) * a.intensities[i];
    sbb += double(b.intensities[i]) * b.intensities[i];
    sab += double(a.intensities[i]) * b.intensities[i];
    sameMask += a.mask[i] == b.mask[i];
  }
  const double correlation = (sab - sa * sb / n) / std::sqrt((saa - sa * sa / n) * (sbb - sb * sb / n));
  std::cout << "placement copies: " << a.size[0] << "^3 at " << a.spacing[0] << " mm, correlation " << correlation
            << ", mask agreement " << double(sameMask) / n << std::endl;
  EXPECT_GT(correlation, 0.995);
  EXPECT_GT(double(sameMask) / n, 0.97);
}
