/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The registration filter on the phantoms: a model generated from one sample segments another "patient".
#include "itkSMSMRegistrationFilter.h"

#include "itkSMSMOtsuBaseline.h"
#include "itkSMSMPhantom.h"
#include "itkSMSMSegmentationMetrics.h"
#include "itkStableMassSpringModelGenerator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>

namespace
{
using ImageType = itk::SMSMPhantomImageType;
using MaskType = itk::SMSMPhantomLabelImageType;
using ModelType = itk::StableMassSpringModel;
using RegistrationType = itk::SMSMRegistrationFilter<ImageType, MaskType>;
using Configure = std::function<void(RegistrationType *)>;

itk::SMSMPhantomParameters
VentricleSample()
{
  itk::SMSMPhantomParameters p;
  p.kind = itk::SMSMPhantomKind::Ventricle;
  p.size = { { 64, 64, 64 } };
  p.spacing = { { 2.0, 2.0, 2.0 } };
  p.seed = 1;
  return p;
}

/** The other "patient": scale 1.1, shifted 4 mm, rotated 10 degrees, smoothly deformed. */
itk::SMSMPhantomParameters
VentriclePatient(double defect)
{
  itk::SMSMPhantomParameters p = itk::SMSMAnotherPatient(VentricleSample());
  p.defectFraction = defect;
  return p;
}

ModelType::Pointer
GenerateModel(const itk::SMSMPhantom & sample, const std::string & preset)
{
  auto generator = itk::StableMassSpringModelGenerator<MaskType, ImageType>::New();
  generator->ApplyPreset(preset);
  generator->SetSegmentation(sample.segmentation);
  generator->SetIntensityImage(sample.image);
  generator->Update();
  ModelType::Pointer model = generator->GetOutput();
  model->DisconnectPipeline();
  return model;
}

struct Result
{
  double                    dice{ 0.0 };
  double                    hausdorff95{ 0.0 };
  double                    seconds{ 0.0 };
  unsigned                  iterations{ 0 };
  bool                      converged{ false };
  double                    maximumMotion{ 0.0 };
  RegistrationType::Pointer filter;
};

Result
Segment(const ModelType * model, const itk::SMSMPhantom & patient, const Configure & configure = {})
{
  auto registration = RegistrationType::New();
  registration->SetModel(model);
  registration->SetImage(patient.image);
  // The filter's defaults: size-invariant rest lengths (the patient is another size than the sample) and
  // contour weight 30.
  if (configure)
  {
    configure(registration);
  }
  registration->Update();
  Result     r;
  const auto metrics = itk::ComputeSMSMSegmentationMetrics(patient.segmentation, registration->GetSegmentation());
  r.dice = metrics.dice;
  r.hausdorff95 = metrics.hausdorff95;
  r.seconds = registration->GetElapsedSeconds();
  r.iterations = registration->GetNumberOfIterationsRun();
  r.converged = registration->GetConverged();
  const auto & before = model->GetMasses();
  const auto & after = registration->GetOutputModel()->GetMasses();
  for (std::size_t i = 0; i < before.size(); ++i)
  {
    EXPECT_TRUE(std::isfinite(after[i].position[0]) && std::isfinite(after[i].position[1]) &&
                std::isfinite(after[i].position[2]));
    r.maximumMotion = std::max(r.maximumMotion, before[i].position.EuclideanDistanceTo(after[i].position));
  }
  r.filter = registration;
  return r;
}

void
Print(const std::string & what, const Result & r)
{
  std::cout << what << ": Dice " << r.dice << ", 95% Hausdorff " << r.hausdorff95 << " mm, " << r.iterations
            << " iterations" << (r.converged ? " (converged)" : " (not converged)") << ", " << r.seconds << " s"
            << std::endl;
}

double
OtsuDice(const itk::SMSMPhantom & patient)
{
  auto otsu = itk::SMSMOtsuLargestComponent(patient.image, true);
  return itk::ComputeSMSMSegmentationMetrics(patient.segmentation, otsu).dice;
}

class VentricleRegistration : public ::testing::Test
{
protected:
  static void
  SetUpTestSuite()
  {
    s_Sample = new itk::SMSMPhantom(itk::MakeSMSMPhantom(VentricleSample()));
    s_Model = GenerateModel(*s_Sample, "ventricle");
    const auto stats = s_Model->ComputeStatistics();
    std::cout << "ventricle model: " << stats.sensors << " sensors, " << stats.springs << " springs, " << stats.faces
              << " faces" << std::endl;
  }
  static void
  TearDownTestSuite()
  {
    delete s_Sample;
    s_Sample = nullptr;
    s_Model = nullptr;
  }
  static itk::SMSMPhantom * s_Sample;
  static ModelType::Pointer s_Model;
};
itk::SMSMPhantom * VentricleRegistration::s_Sample = nullptr;
ModelType::Pointer VentricleRegistration::s_Model;
} // namespace

TEST_F(VentricleRegistration, RestIsRest)
{
  // A generated model in the image it was built from, at its rest shape, stays where it is. The exact
  // 0.1-voxel criterion is tested in itkSMSMRegistrationFilterGTest on a model that lies exactly on the image's
  // edges; a generated model's surface is a smoothed, decimated voxel surface that lies up to about half a
  // voxel from the true boundary, and its contour sensors settle on the image's edges. So here: the largest
  // motion stays below half a voxel on a sharp noise-free sample and the segmentation stays good, also on the
  // SPECT-like sample (8 mm blur, noise), where a 9 mm wall's blurred edges are not at the boundary. (Measured:
  // Dice 0.95 placed, 0.92-0.93 adapted: the adapted wall is about 3.5% thinner than the truth.)
  auto parameters = VentricleSample();
  parameters.blurFWHM = 2.0;
  parameters.noise = 0.0;
  const auto   sharp = itk::MakeSMSMPhantom(parameters);
  const auto   model = GenerateModel(sharp, "ventricle");
  const Result placed = Segment(model, sharp, [](RegistrationType * f) { f->SetMaximumNumberOfIterations(0); });
  const Result r = Segment(model, sharp);
  Print("sharp sample, its own model placed", placed);
  Print("sharp sample segmented by its own model", r);
  std::cout << "largest mass motion " << r.maximumMotion << " mm (voxel 2 mm)" << std::endl;
  EXPECT_LT(r.maximumMotion, 0.5 * 2.0);
  EXPECT_GE(r.dice, 0.90);
  const Result blurredPlaced =
    Segment(s_Model, *s_Sample, [](RegistrationType * f) { f->SetMaximumNumberOfIterations(0); });
  const Result blurred = Segment(s_Model, *s_Sample);
  Print("SPECT-like sample, its own model placed", blurredPlaced);
  Print("SPECT-like sample segmented by its own model", blurred);
  std::cout << "largest mass motion " << blurred.maximumMotion << " mm" << std::endl;
  EXPECT_LT(blurred.maximumMotion, 1.0 * 2.0);
  EXPECT_GE(blurred.dice, 0.88);
}

TEST_F(VentricleRegistration, CapturesAnotherPatient)
{
  const auto   patient = itk::MakeSMSMPhantom(VentriclePatient(0.0));
  const Result placed = Segment(s_Model, patient, [](RegistrationType * f) { f->SetMaximumNumberOfIterations(0); });
  const Result r = Segment(s_Model, patient);
  Print("patient, model placed at the identity, not adapted", placed);
  Print("patient, adapted", r);
  EXPECT_GE(r.dice, 0.90);
  EXPECT_GT(r.dice, placed.dice);
}

TEST_F(VentricleRegistration, BridgesAPerfusionDefect)
{
  const auto   patient = itk::MakeSMSMPhantom(VentriclePatient(0.25));
  const Result r = Segment(s_Model, patient);
  const double otsu = OtsuDice(patient);
  Print("patient with a 25% perfusion defect", r);
  std::cout << "Otsu + largest component on the same image: Dice " << otsu << std::endl;
  EXPECT_GE(r.dice, 0.88);
  EXPECT_GT(r.dice, otsu + 0.05);

  // Torsion matters: without it the model keeps less of its shape across the defect.
  const Result noTorsion = Segment(s_Model, patient, [](RegistrationType * f) { f->SetTorsionWeight(0.0); });
  Print("same, torsion weight 0", noTorsion);
  EXPECT_LT(noTorsion.dice, r.dice);
}

TEST_F(VentricleRegistration, SameResultOnAnisotropicRotatedGrid)
{
  auto patientParameters = VentriclePatient(0.25);
  patientParameters.noise = 0.0;
  const auto iso = itk::MakeSMSMPhantom(patientParameters);
  auto       anisoParameters = patientParameters;
  anisoParameters.size = { { 80, 64, 48 } };
  anisoParameters.spacing = { { 1.6, 2.0, 2.6 } };
  const double c = std::cos(20.0 * M_PI / 180.0);
  const double s = std::sin(20.0 * M_PI / 180.0);
  // A rotation of the grid by 20 degrees about z.
  anisoParameters.gridDirection[0][0] = c;
  anisoParameters.gridDirection[0][1] = -s;
  anisoParameters.gridDirection[1][0] = s;
  anisoParameters.gridDirection[1][1] = c;
  const auto   aniso = itk::MakeSMSMPhantom(anisoParameters);
  const Result a = Segment(s_Model, iso);
  const Result b = Segment(s_Model, aniso);
  Print("isotropic grid", a);
  Print("anisotropic rotated grid", b);
  EXPECT_NEAR(a.dice, b.dice, 0.02);
}

TEST(CartilageRegistration, BridgesUnossifiedGaps)
{
  itk::SMSMPhantomParameters sampleParameters;
  sampleParameters.kind = itk::SMSMPhantomKind::Cartilage;
  sampleParameters.size = { { 80, 80, 80 } };
  sampleParameters.spacing = { { 0.8, 0.8, 0.8 } };
  sampleParameters.translation = itk::SMSMPhantomVector(0.0, 8.0, -3.5);
  const auto sample = itk::MakeSMSMPhantom(sampleParameters);
  auto       patientParameters = sampleParameters;
  patientParameters.seed = 11;
  patientParameters.scale = 1.04;
  patientParameters.rotationDegrees = 5.0;
  patientParameters.rotationAxis = itk::SMSMPhantomVector(0.0, 0.0, 1.0);
  patientParameters.translation = itk::SMSMPhantomVector(1.0, 8.5, -3.0);
  patientParameters.deformation = 1.0;
  patientParameters.gaps = 4;
  const auto patient = itk::MakeSMSMPhantom(patientParameters);
  const auto model = GenerateModel(sample, "cartilage");
  std::cout << "cartilage model: " << model->GetNumberOfMasses() << " sensors, " << model->GetNumberOfFaces()
            << " faces" << std::endl;
  const Result r = Segment(model, patient);
  Print("cartilage patient with 4 unossified gaps", r);
  std::cout << "Otsu + largest component: Dice " << OtsuDice(patient) << std::endl;
  EXPECT_GE(r.dice, 0.85);
  // The horns are present in the result: the segmentation covers each horn tip's neighbourhood.
  const auto       landmarks = itk::SMSMPhantomLandmarks(patient);
  const MaskType * segmentation = r.filter->GetSegmentation();
  for (unsigned int k = 1; k <= 4; ++k)
  {
    // A point 2 mm back from the tip along the horn (towards the plate's middle height).
    auto p = landmarks[k];
    p[2] += (p[2] > 0 ? -2.0 : 2.0);
    unsigned int hits = 0;
    for (int dz = -2; dz <= 2; ++dz)
    {
      for (int dy = -2; dy <= 2; ++dy)
      {
        for (int dx = -2; dx <= 2; ++dx)
        {
          auto q = p;
          q[0] += 0.5 * dx;
          q[1] += 0.5 * dy;
          q[2] += 0.5 * dz;
          MaskType::IndexType index;
          if (segmentation->TransformPhysicalPointToIndex(q, index) && segmentation->GetPixel(index) != 0)
          {
            ++hits;
          }
        }
      }
    }
    std::cout << "horn " << k << ": " << hits << " of 125 points near the tip inside the segmentation" << std::endl;
    EXPECT_GT(hits, 0u) << "horn " << k;
  }
}
