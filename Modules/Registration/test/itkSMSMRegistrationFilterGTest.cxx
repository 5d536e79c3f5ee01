/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMRegistrationFilter.h"

#include "itkCommand.h"
#include "itkEuler3DTransform.h"
#include "detail/itkSMSMImageFeatures.h"
#include "detail/itkSMSMModelPlacement.h"
#include "smsmRegistrationTestModels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace
{
using namespace smsmtest;
using FilterType = itk::SMSMRegistrationFilter<ImageType, MaskType>;

constexpr double R = 10.0;

FilterType::Pointer
MakeFilter(const ModelType * model, const ImageType * image)
{
  auto filter = FilterType::New();
  filter->SetModel(model);
  filter->SetImage(image);
  return filter;
}

double
MaxDistance(const std::vector<V3> & a, const std::vector<V3> & b)
{
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    m = std::max(m, std::hypot(a[i][0] - b[i][0], a[i][1] - b[i][1], a[i][2] - b[i][2]));
  }
  return m;
}

std::vector<V3>
ToV3(const FilterType::PointListType & points)
{
  std::vector<V3> v;
  for (const auto & p : points)
  {
    v.push_back({ p[0], p[1], p[2] });
  }
  return v;
}

V3
Centroid(const std::vector<V3> & points)
{
  V3 c{ 0, 0, 0 };
  for (const V3 & p : points)
  {
    for (unsigned int a = 0; a < 3; ++a)
    {
      c[a] += p[a] / static_cast<double>(points.size());
    }
  }
  return c;
}

double
RmsRadius(const std::vector<V3> & points)
{
  const V3 c = Centroid(points);
  double   sum = 0.0;
  for (const V3 & p : points)
  {
    sum += (p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2]);
  }
  return std::sqrt(sum / static_cast<double>(points.size()));
}

void
Report(const std::string & name, const FilterType * filter)
{
  std::cout << name << ": iterations " << filter->GetNumberOfIterationsRun() << ", converged " << filter->GetConverged()
            << ", seconds " << filter->GetElapsedSeconds() << " (features " << filter->GetFeatureSeconds() << ", "
            << filter->GetFeatureVoxels() << " voxels), last max displacement " << filter->GetLastMaximumDisplacement()
            << " mm, clamped mass-steps " << filter->GetClampedMassSteps() << ", active contour sensors "
            << filter->GetActiveContourSensors() << std::endl;
}

itk::Euler3DTransform<double>::Pointer
MakeRigid(double degrees, const V3 & shift)
{
  auto t = itk::Euler3DTransform<double>::New();
  t->SetRotation(degrees * M_PI / 180.0 * 0.6, degrees * M_PI / 180.0 * 0.0, degrees * M_PI / 180.0 * 0.8);
  itk::Euler3DTransform<double>::OutputVectorType v;
  v[0] = shift[0];
  v[1] = shift[1];
  v[2] = shift[2];
  t->SetTranslation(v);
  return t;
}
} // namespace

TEST(SMSMRegistrationFilter, RestIsRest)
{
  const auto model = MakeBallModel(R);
  for (const bool anisotropic : { false, true })
  {
    const auto image = anisotropic ? MakeGrid(40, 1.0, 1.3, 1.6, { 0.5, -0.3, 0.2 }, 25.0, { 1, 2, 3 })
                                   : MakeGrid(36, 1.0, 1.0, 1.0, { 0, 0, 0 });
    FillBall(image, { 0, 0, 0 }, R, 100.0, 0.0, 0.8, 3.0, 7);
    auto filter = MakeFilter(model, image);
    filter->Update();
    const double moved = MaxDistance(Positions(model), Positions(filter->GetOutputModel()));
    Report(anisotropic ? "rest (anisotropic rotated grid)" : "rest (isotropic grid)", filter);
    std::cout << "  largest movement " << moved << " mm; Dice "
              << DiceWithBall(filter->GetSegmentation(), { 0, 0, 0 }, R) << std::endl;
    EXPECT_LT(moved, 0.1 * 1.0);
    EXPECT_TRUE(filter->GetConverged());
  }
}

TEST(SMSMRegistrationFilter, RigidInvariance)
{
  const auto model = MakeBallModel(R);
  const auto image = MakeGrid(32, 1.5, 1.5, 1.5, { 0, 0, 0 });
  FillBall(image, { 0, 0, 0 }, R);
  const auto transform = MakeRigid(30.0, { 2.0, -1.0, 1.5 });
  for (const auto frame : { ModelType::TorsionFrame::Model, ModelType::TorsionFrame::Mass })
  {
    auto filter = MakeFilter(model, image);
    filter->SetInitialTransform(transform);
    filter->SetIntensitySensorWeight(0.0);
    filter->SetContourSensorWeight(0.0);
    filter->SizeInvariantOff(); // with sensors off nothing holds the size of a size-invariant model
    filter->SetTorsionFrame(frame);
    filter->SetMaximumNumberOfIterations(200);
    filter->Update();
    const double moved = MaxDistance(ToV3(filter->GetInitialPositions()), Positions(filter->GetOutputModel()));
    std::cout << "frame " << itk::ToString(frame) << ": largest movement of the rotated model " << moved << " mm"
              << std::endl;
    EXPECT_LT(moved, 0.05);
  }
  // World frame: torsion turns the model back towards the world directions.
  auto filter = MakeFilter(model, image);
  filter->SetInitialTransform(transform);
  filter->SetIntensitySensorWeight(0.0);
  filter->SetContourSensorWeight(0.0);
  filter->SizeInvariantOff();
  filter->SetTorsionFrame(ModelType::TorsionFrame::World);
  filter->SetMaximumNumberOfIterations(200);
  filter->Update();
  double before = 0.0;
  double after = 0.0;
  RigidResidual(Positions(model), ToV3(filter->GetInitialPositions()), &before);
  const double residual = RigidResidual(Positions(model), Positions(filter->GetOutputModel()), &after);
  std::cout << "frame world: rotation " << before << " -> " << after << " degrees, shape residual " << residual << " mm"
            << std::endl;
  EXPECT_GT(before, 25.0);
  EXPECT_LT(after, before - 5.0);
  EXPECT_LT(residual, 0.2);
}

TEST(SMSMRegistrationFilter, ShapeRecovery)
{
  const auto rest = MakeBallModel(R);
  const auto image = MakeGrid(32, 1.5, 1.5, 1.5, { 0, 0, 0 });
  for (const auto frame :
       { ModelType::TorsionFrame::World, ModelType::TorsionFrame::Model, ModelType::TorsionFrame::Mass })
  {
    auto perturbed = ModelType::New();
    perturbed->DeepCopy(rest);
    std::mt19937                           random(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (auto & m : perturbed->GetMasses())
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        m.position[a] += 1.0 * u(random);
      }
    }
    // Absolute rest lengths: the rest shape up to a rigid motion. Size-invariant ones: up to a similarity
    // (scale is a free mode when no sensor holds the size), compared after scaling to the rest size.
    for (const bool sizeInvariant : { false, true })
    {
      if (sizeInvariant && frame != ModelType::TorsionFrame::Model)
      {
        continue;
      }
      auto filter = MakeFilter(perturbed, image);
      filter->SetIntensitySensorWeight(0.0);
      filter->SetContourSensorWeight(0.0);
      filter->SetSizeInvariant(sizeInvariant);
      filter->SetTorsionFrame(frame);
      filter->SetMaximumNumberOfIterations(3000);
      filter->Update();
      std::vector<V3> result = Positions(filter->GetOutputModel());
      double          scale = 1.0;
      if (sizeInvariant)
      {
        scale = RmsRadius(Positions(rest)) / RmsRadius(result);
        const V3 c = Centroid(result);
        for (V3 & p : result)
        {
          p = { c[0] + scale * (p[0] - c[0]), c[1] + scale * (p[1] - c[1]), c[2] + scale * (p[2] - c[2]) };
        }
      }
      const double before = RigidResidual(Positions(perturbed), Positions(rest));
      const double after = RigidResidual(result, Positions(rest));
      Report("shape recovery", filter);
      std::cout << "  frame " << itk::ToString(frame) << (sizeInvariant ? ", size invariant" : ", absolute size")
                << ": RMS to the rest shape " << before << " -> " << after << " mm (after scaling by " << scale << ")"
                << std::endl;
      EXPECT_LT(after, 0.1);
    }
  }
}

TEST(SMSMRegistrationFilter, Capture)
{
  const auto model = MakeBallModel(R);
  const V3   centre{ 3.0, -2.0, 1.0 }; // 3.7 mm away
  for (const bool anisotropic : { false, true })
  {
    const auto image = anisotropic ? MakeGrid(40, 1.0, 1.2, 1.5, { 1, 0, 0 }, 20.0, { 1, 1, 0 })
                                   : MakeGrid(40, 1.0, 1.0, 1.0, { 1, 0, 0 });
    FillBall(image, centre, 1.1 * R, 100.0, 0.0, 0.8, 5.0, 11);
    auto placed = MakeFilter(model, image);
    placed->SetMaximumNumberOfIterations(0);
    placed->Update();
    const double diceBefore = DiceWithBall(placed->GetSegmentation(), centre, 1.1 * R);
    auto         absolute = MakeFilter(model, image);
    absolute->SizeInvariantOff();
    absolute->Update();
    const double diceAbsolute = DiceWithBall(absolute->GetSegmentation(), centre, 1.1 * R);
    // The object is 10% larger than the model: size-invariant rest lengths let the model grow.
    auto filter = MakeFilter(model, image); // size invariant by default
    filter->Update();
    const double dice = DiceWithBall(filter->GetSegmentation(), centre, 1.1 * R);
    Report(anisotropic ? "capture (anisotropic rotated grid)" : "capture", filter);
    std::cout << "  Dice placed " << diceBefore << " -> adapted " << diceAbsolute << " (absolute size), " << dice
              << " (size invariant)" << std::endl;
    EXPECT_GE(dice, 0.90);
    EXPECT_GT(diceAbsolute, diceBefore + 0.1);
    EXPECT_GT(dice, diceBefore + 0.1);
  }
}

TEST(SMSMRegistrationFilter, GapBridging)
{
  const auto model = MakeBallModel(R);
  const V3   centre{ 1.0, 0.5, -0.5 };
  const auto image = MakeGrid(40, 1.0, 1.0, 1.0, { 0, 0, 0 });
  // A dark cap covering 25% of the sphere (cos > 0.5 around +x).
  FillBall(image, centre, R, 100.0, 0.0, 0.8, 5.0, 5, 0.5, { 1, 0, 0 });
  auto filter = MakeFilter(model, image);
  filter->Update();
  const double dice = DiceWithBall(filter->GetSegmentation(), centre, R);
  Report("gap bridging", filter);
  std::cout << "  Dice vs the full ball " << dice << std::endl;
  EXPECT_GE(dice, 0.88);
}

TEST(SMSMRegistrationFilter, TorsionMatters)
{
  // A noisy ball with a dark sector: without torsion the surface is held only by springs, which hardly
  // resist bending, so it wrinkles and drifts into the gap; with torsion it keeps its shape.
  const auto model = MakeBallModel(R);
  const V3   centre{ 2.0, 1.0, -1.0 };
  const auto image = MakeGrid(40, 1.0, 1.0, 1.0, { 0, 0, 0 });
  FillBall(image, centre, R, 100.0, 0.0, 0.8, 12.0, 9, 0.5, { 1, 0, 0 });
  double residual[2];
  double dice[2];
  for (int withTorsion = 0; withTorsion < 2; ++withTorsion)
  {
    auto filter = MakeFilter(model, image);
    filter->SetTorsionWeight(withTorsion ? 25.0 : 0.0);
    filter->Update();
    residual[withTorsion] = RigidResidual(Positions(filter->GetOutputModel()), Positions(model));
    dice[withTorsion] = DiceWithBall(filter->GetSegmentation(), centre, R);
    Report(withTorsion ? "torsion 25" : "torsion 0", filter);
    std::cout << "  shape residual to the rest shape " << residual[withTorsion] << " mm, Dice " << dice[withTorsion]
              << std::endl;
  }
  EXPECT_GT(residual[0], 1.5 * residual[1]);
  EXPECT_GE(dice[1], dice[0]);
}

TEST(SMSMRegistrationFilter, Robustness)
{
  const auto model = MakeBallModel(R);
  const auto image = MakeGrid(32, 1.5, 1.5, 1.5, { 0, 0, 0 });
  FillBall(image, { 1, 0, 0 }, 1.1 * R, 100.0, 0.0, 0.8, 5.0);
  auto checkFinite = [](const ModelType * m) {
    for (const auto & mass : m->GetMasses())
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        ASSERT_TRUE(std::isfinite(mass.position[a]));
      }
    }
  };
  // Time steps 40 and 100 x too large, with zero and with the default damping: mass scaling keeps the
  // integration stable (masses stay finite and within the step cap); undamped it cannot settle and says so.
  for (const auto & setting : { std::make_pair(2.0, 0.0), std::make_pair(5.0, 6.0) })
  {
    auto filter = MakeFilter(model, image);
    filter->SetTimeStep(setting.first);
    filter->SetDamping(setting.second);
    filter->SetMaximumNumberOfIterations(300);
    double       largestStep = 0.0;
    FilterType * raw = filter;
    filter->AddObserver(itk::IterationEvent(), [raw, &largestStep](const itk::EventObject &) {
      largestStep = std::max(largestStep, raw->GetLastMaximumDisplacement());
    });
    filter->Update();
    checkFinite(filter->GetOutputModel());
    Report("time step " + std::to_string(setting.first) + ", damping " + std::to_string(setting.second), filter);
    std::cout << "  warnings: " << filter->GetWarnings();
    std::cout << "  largest step " << largestStep << " mm, cap " << filter->GetEffectiveMaximumStepLength()
              << std::endl;
    EXPECT_LE(largestStep, filter->GetEffectiveMaximumStepLength() + 1e-12);
    EXPECT_GT(largestStep, 0.0);
    if (setting.second == 0.0)
    {
      EXPECT_FALSE(filter->GetConverged());
      EXPECT_NE(filter->GetWarnings().find("did not converge"), std::string::npos);
    }
  }
  // An image of constant value: no sensor responds, the model keeps its shape.
  {
    auto flat = MakeGrid(32, 1.5, 1.5, 1.5, { 0, 0, 0 });
    flat->FillBuffer(42.0f);
    auto filter = MakeFilter(model, flat);
    filter->Update();
    checkFinite(filter->GetOutputModel());
    const double moved = MaxDistance(Positions(model), Positions(filter->GetOutputModel()));
    std::cout << "constant image: largest movement " << moved << " mm; warnings: " << filter->GetWarnings();
    EXPECT_LT(moved, 0.05);
    EXPECT_NE(filter->GetWarnings().find("no contrast"), std::string::npos);
  }
  // A model placed half outside the image.
  {
    auto transform = MakeRigid(0.0, { 24.0, 0.0, 0.0 });
    auto filter = MakeFilter(model, image);
    filter->SetInitialTransform(transform);
    filter->Update();
    checkFinite(filter->GetOutputModel());
    Report("half outside", filter);
    std::size_t inside = 0;
    for (itk::ImageRegionConstIterator<MaskType> it(filter->GetSegmentation(),
                                                    filter->GetSegmentation()->GetLargestPossibleRegion());
         !it.IsAtEnd();
         ++it)
    {
      inside += it.Get() ? 1 : 0;
    }
    std::cout << "  segmented voxels " << inside << std::endl;
    EXPECT_GT(inside, 0u);
  }
  // Fully outside: a warning, no crash.
  {
    auto transform = MakeRigid(0.0, { 500.0, 0.0, 0.0 });
    auto filter = MakeFilter(model, image);
    filter->SetInitialTransform(transform);
    filter->Update();
    checkFinite(filter->GetOutputModel());
    EXPECT_NE(filter->GetWarnings().find("outside"), std::string::npos);
  }
  // Bad input: no faces, unknown group, missing image.
  {
    auto noFaces = ModelType::New();
    noFaces->DeepCopy(model);
    noFaces->GetFaces().clear();
    auto filter = MakeFilter(noFaces, image);
    EXPECT_THROW(filter->Update(), itk::ExceptionObject);
    auto filter2 = MakeFilter(model, image);
    filter2->SetGroupWeight("no such group", 2.0);
    EXPECT_THROW(filter2->Update(), itk::ExceptionObject);
    auto filter3 = FilterType::New();
    filter3->SetModel(model);
    EXPECT_THROW(filter3->Update(), itk::ExceptionObject);
  }
}

TEST(SMSMRegistrationFilter, Landmarks)
{
  const auto model = MakeBallModel(R);
  const auto image = MakeGrid(32, 1.5, 1.5, 1.5, { 0, 0, 0 });
  // A known similarity: rotation, scale 1.2, translation.
  itk::SMSMSimilarityTransform truth;
  const auto                   rigid = MakeRigid(40.0, { 3.0, -2.0, 5.0 });
  for (unsigned int r = 0; r < 3; ++r)
  {
    for (unsigned int c = 0; c < 3; ++c)
    {
      truth.rotation[3 * r + c] = rigid->GetMatrix()[r][c];
    }
    truth.translation[r] = rigid->GetTranslation()[r];
  }
  truth.scale = 1.2;
  FilterType::PointListType modelPoints;
  FilterType::PointListType imagePoints;
  const double raw[6][3] = { { 8, 0, 0 }, { -7, 1, 0 }, { 0, 9, 1 }, { 1, -8, 2 }, { 0, 1, 7 }, { 2, 0, -9 } };
  for (const auto & p : raw)
  {
    modelPoints.push_back(ModelType::PointType(p));
    const V3 q = truth.Apply({ p[0], p[1], p[2] });
    imagePoints.push_back(ModelType::PointType(q.data()));
  }
  itk::SMSMSimilarityTransform fitted;
  const auto                   placed = itk::SMSMPlaceModel(*model, nullptr, modelPoints, imagePoints, &fitted);
  double                       error = std::abs(fitted.scale - truth.scale);
  for (unsigned int k = 0; k < 9; ++k)
  {
    error = std::max(error, std::abs(fitted.rotation[k] - truth.rotation[k]));
  }
  for (std::size_t i = 0; i < placed.size(); ++i)
  {
    const auto & p = model->GetMasses()[i].position;
    const V3     q = truth.Apply({ p[0], p[1], p[2] });
    error = std::max(error, std::hypot(q[0] - placed[i][0], q[1] - placed[i][1], q[2] - placed[i][2]));
  }
  std::cout << "landmark similarity: largest error " << error << std::endl;
  EXPECT_LT(error, 1e-6);
  // Through the filter (no adaptation): the same placement.
  auto filter = MakeFilter(model, image);
  filter->SetLandmarks(modelPoints, imagePoints);
  filter->SetMaximumNumberOfIterations(0);
  filter->Update();
  EXPECT_LT(MaxDistance(placed, Positions(filter->GetOutputModel())), 1e-9);
  // Perturbed image landmarks: the elastic correction puts every landmark exactly on its target.
  FilterType::PointListType moved = imagePoints;
  moved[2][0] += 1.5;
  moved[4][1] -= 1.0;
  std::vector<ModelType::PointType> landmarkModel;
  auto                              landmarkOnly = ModelType::New();
  landmarkOnly->DeepCopy(model);
  for (std::size_t i = 0; i < modelPoints.size(); ++i)
  {
    landmarkOnly->GetMasses()[i].position = modelPoints[i];
  }
  const auto warped = itk::SMSMPlaceModel(*landmarkOnly, nullptr, modelPoints, moved);
  double     landmarkError = 0.0;
  for (std::size_t i = 0; i < moved.size(); ++i)
  {
    landmarkError = std::max(
      landmarkError, std::hypot(warped[i][0] - moved[i][0], warped[i][1] - moved[i][1], warped[i][2] - moved[i][2]));
  }
  std::cout << "elastic correction: largest landmark error " << landmarkError << std::endl;
  EXPECT_LT(landmarkError, 1e-6);
  // A model landmark given twice with two targets: the spline cannot put one point in two places.
  FilterType::PointListType twiceModel = modelPoints;
  FilterType::PointListType twiceImage = moved;
  twiceModel.push_back(modelPoints[0]);
  twiceImage.push_back(moved[1]);
  try
  {
    itk::SMSMPlaceModel(*model, nullptr, twiceModel, twiceImage);
    ADD_FAILURE() << "a landmark given twice was accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("landmarks 0 and 6 coincide"), std::string::npos)
      << e.GetDescription();
  }
  // Collinear landmarks and too few pairs throw.
  FilterType::PointListType line;
  for (int i = 0; i < 5; ++i)
  {
    line.push_back(ModelType::PointType(V3{ 1.0 * i, 2.0 * i, -1.0 * i }.data()));
  }
  auto bad = MakeFilter(model, image);
  bad->SetLandmarks(line, line);
  EXPECT_THROW(bad->Update(), itk::ExceptionObject);
  FilterType::PointListType three(modelPoints.begin(), modelPoints.begin() + 3);
  auto                      few = MakeFilter(model, image);
  few->SetLandmarks(three, three);
  EXPECT_THROW(few->Update(), itk::ExceptionObject);
  EXPECT_THROW(few->SetLandmarks(three, modelPoints), itk::ExceptionObject);
  // Collinear landmarks on the image side only (issue 17): they would flatten the model onto a line.
  FilterType::PointListType imageLine;
  for (std::size_t i = 0; i < modelPoints.size(); ++i)
  {
    imageLine.push_back(ModelType::PointType(V3{ 2.0 * i, 1.0 * i, 0.5 * i }.data()));
  }
  auto flat = MakeFilter(model, image);
  flat->SetLandmarks(modelPoints, imageLine);
  try
  {
    flat->Update();
    ADD_FAILURE() << "collinear image landmarks were accepted";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("target points are collinear"), std::string::npos)
      << e.GetDescription();
  }
}

TEST(SMSMRegistrationFilter, Determinism)
{
  const auto model = MakeBallModel(R, { 0, 0, 0 }, 3);
  const V3   centre{ 2.0, -1.0, 1.0 };
  const auto image = MakeGrid(40, 1.0, 1.0, 1.0, { 0, 0, 0 });
  FillBall(image, centre, 1.1 * R, 100.0, 0.0, 0.8, 5.0, 2);
  std::vector<V3> result[2];
  for (const auto frame : { ModelType::TorsionFrame::Model, ModelType::TorsionFrame::Mass })
  {
    for (unsigned int threads = 1; threads <= 2; ++threads)
    {
      auto filter = MakeFilter(model, image);
      filter->SetTorsionFrame(frame);
      filter->SetNumberOfWorkUnits(threads);
      filter->SetMaximumNumberOfIterations(150);
      filter->Update();
      result[threads - 1] = Positions(filter->GetOutputModel());
      Report(threads == 1 ? "1 thread" : "2 threads", filter);
    }
    std::size_t differing = 0;
    for (std::size_t i = 0; i < result[0].size(); ++i)
    {
      differing += (result[0][i] != result[1][i]) ? 1 : 0;
    }
    std::cout << "frame " << itk::ToString(frame) << ": masses " << result[0].size() << ", differing " << differing
              << std::endl;
    EXPECT_EQ(differing, 0u);
  }
}

TEST(SMSMRegistrationFilter, Performance128)
{
  // A few hundred masses on a 128^3 image (numbers printed; no timing assertion).
  const auto model = MakeBallModel(R, { 0, 0, 0 }, 3);
  const auto image = MakeGrid(128, 1.0, 1.0, 1.0, { 0, 0, 0 });
  FillBall(image, { 1.5, 0.5, -1.0 }, 1.05 * R, 100.0, 0.0, 0.8, 5.0, 4);
  auto filter = MakeFilter(model, image);
  filter->Update();
  std::cout << "masses " << model->GetNumberOfMasses() << ", springs " << model->GetNumberOfSprings() << std::endl;
  Report("128^3", filter);
  std::cout << "  Dice " << DiceWithBall(filter->GetSegmentation(), { 1.5, 0.5, -1.0 }, 1.05 * R) << std::endl;
  EXPECT_TRUE(filter->GetConverged());
}

TEST(SMSMRegistrationFilter, AbortStopsAtTheRequestedIteration)
{
  const auto model = MakeBallModel(R);
  const auto image = MakeGrid(32, 1.5, 1.5, 1.5, { 0, 0, 0 });
  FillBall(image, { 1, 0, 0 }, 1.1 * R, 100.0, 0.0, 0.8, 5.0);
  auto         filter = MakeFilter(model, image);
  FilterType * raw = filter;
  unsigned int events = 0;
  filter->AddObserver(itk::IterationEvent(), [raw, &events](const itk::EventObject &) {
    ++events;
    if (raw->GetCurrentIteration() == 7)
    {
      raw->AbortGenerateDataOn();
    }
  });
  EXPECT_THROW(filter->Update(), itk::ProcessAborted);
  std::cout << "aborted after iteration " << filter->GetNumberOfIterationsRun() << " (" << events
            << " iteration events), segmentation buffer "
            << (filter->GetSegmentation()->GetBufferPointer() == nullptr ? "released" : "kept") << std::endl;
  EXPECT_EQ(filter->GetNumberOfIterationsRun(), 7u);
  EXPECT_EQ(events, 7u);
  EXPECT_EQ(filter->GetSegmentation()->GetBufferPointer(), nullptr);
  EXPECT_EQ(filter->GetOutputModel()->GetNumberOfMasses(), 0u);

  // Abort cleared: the same filter runs to the end and gives the result of a fresh filter.
  filter->RemoveAllObservers();
  filter->AbortGenerateDataOff();
  filter->Modified();
  filter->Update();
  auto fresh = MakeFilter(model, image);
  fresh->Update();
  EXPECT_TRUE(filter->GetConverged());
  EXPECT_EQ(filter->GetNumberOfIterationsRun(), fresh->GetNumberOfIterationsRun());
  EXPECT_EQ(MaxDistance(Positions(filter->GetOutputModel()), Positions(fresh->GetOutputModel())), 0.0);
}

// SMSMImageFeatures on a linear ramp over a rotated anisotropic block: the symmetric Gaussian keeps a linear
// function, and central differences of it are exact, so away from the replicated edges the smoothed intensity
// is the ramp and the gradient its physical slope. Without gradient the intensities are the same and no
// gradient is sampled.
TEST(SMSMImageFeatures, LinearRampKeepsValueAndSlope)
{
  const std::array<std::size_t, 3> size{ 30, 24, 20 };
  const itk::SMSMVector3           spacing{ 0.8, 1.1, 1.5 };
  const itk::SMSMVector3           origin{ -5.0, 3.0, 2.0 };
  const double                     c = std::cos(0.4), s = std::sin(0.4);
  const double                     direction[9] = { c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0 }; // columns: axes
  itk::SMSMMatrix3                 physicalToIndex{};
  for (unsigned int a = 0; a < 3; ++a)
  {
    for (unsigned int r = 0; r < 3; ++r)
    {
      physicalToIndex[3 * a + r] = direction[3 * r + a] / spacing[a]; // (D S)^-1 = S^-1 D^T
    }
  }
  const itk::SMSMVector3 slope{ 2.0, -1.0, 0.5 };
  const auto             physical = [&](double i, double j, double k) {
    const double     q[3] = { i * spacing[0], j * spacing[1], k * spacing[2] };
    itk::SMSMVector3 p{};
    for (unsigned int r = 0; r < 3; ++r)
    {
      p[r] = origin[r] + direction[3 * r] * q[0] + direction[3 * r + 1] * q[1] + direction[3 * r + 2] * q[2];
    }
    return p;
  };
  const auto ramp = [&](const itk::SMSMVector3 & p) {
    return 10.0 + slope[0] * p[0] + slope[1] * p[1] + slope[2] * p[2];
  };
  std::vector<float> block;
  for (std::size_t k = 0; k < size[2]; ++k)
    for (std::size_t j = 0; j < size[1]; ++j)
      for (std::size_t i = 0; i < size[0]; ++i)
        block.push_back(static_cast<float>(ramp(physical(double(i), double(j), double(k)))));

  itk::SMSMImageFeatures full;
  itk::SMSMImageFeatures intensityOnly;
  full.Compute(block, size, origin, spacing, physicalToIndex, 1.2);
  intensityOnly.Compute(block, size, origin, spacing, physicalToIndex, 1.2, nullptr, false);
  // Interior points: more than 4 sigma (4.8 mm, at most 6 voxels) from every face.
  for (const auto & q : std::vector<itk::SMSMVector3>{ { 15.0, 12.0, 10.0 }, { 8.3, 9.6, 7.2 }, { 20.5, 15.1, 12.9 } })
  {
    const itk::SMSMVector3 p = physical(q[0], q[1], q[2]);
    double                 value = 0.0, value2 = 0.0;
    itk::SMSMVector3       gradient{};
    ASSERT_TRUE(full.SampleIntensity(p, value));
    ASSERT_TRUE(full.SampleGradient(p, gradient));
    ASSERT_TRUE(intensityOnly.SampleIntensity(p, value2));
    EXPECT_NEAR(value, ramp(p), 1e-3);
    EXPECT_EQ(value, value2);
    for (unsigned int r = 0; r < 3; ++r)
    {
      EXPECT_NEAR(gradient[r], slope[r], 1e-3);
    }
    EXPECT_FALSE(intensityOnly.SampleGradient(p, gradient));
  }
  EXPECT_GT(full.GetGradientMagnitudePercentile99(), 0.0);
  EXPECT_EQ(intensityOnly.GetGradientMagnitudePercentile99(), 0.0);
  double value = 0.0;
  EXPECT_FALSE(full.SampleIntensity(physical(-2.0, 5.0, 5.0), value)); // outside the block
}
