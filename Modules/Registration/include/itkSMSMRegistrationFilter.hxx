/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMRegistrationFilter_hxx
#define itkSMSMRegistrationFilter_hxx

#include "itkSMSMRegistrationFilter.h"

#include "itkImageRegionConstIterator.h"
#include "itkImageRegionIterator.h"
#include "detail/itkSMSMAbort.h"
#include "detail/itkSMSMModelPlacement.h"
#include "itkSMSMVoxelizeSurface.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace itk
{

template <typename TImage, typename TSegmentation>
SMSMRegistrationFilter<TImage, TSegmentation>::SMSMRegistrationFilter()
{
  this->SetPrimaryInputName("Model");
  this->AddRequiredInputName("Image");
  this->SetNumberOfRequiredOutputs(2);
  this->SetNthOutput(0, this->MakeOutput(0));
  this->SetNthOutput(1, this->MakeOutput(1));
}

template <typename TImage, typename TSegmentation>
ProcessObject::DataObjectPointer
SMSMRegistrationFilter<TImage, TSegmentation>::MakeOutput(DataObjectPointerArraySizeType idx)
{
  if (idx == 1)
  {
    return SegmentationType::New().GetPointer();
  }
  return ModelType::New().GetPointer();
}

template <typename TImage, typename TSegmentation>
auto
SMSMRegistrationFilter<TImage, TSegmentation>::GetOutputModel() -> ModelType *
{
  return dynamic_cast<ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TImage, typename TSegmentation>
auto
SMSMRegistrationFilter<TImage, TSegmentation>::GetSegmentation() -> SegmentationType *
{
  return dynamic_cast<SegmentationType *>(this->ProcessObject::GetOutput(1));
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::SetInitialTransform(const TransformType * transform)
{
  if (m_InitialTransform.GetPointer() != transform)
  {
    m_InitialTransform = transform;
    this->Modified();
  }
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::SetLandmarks(const PointListType & modelPoints,
                                                            const PointListType & imagePoints)
{
  if (modelPoints.size() != imagePoints.size())
  {
    itkExceptionMacro("SetLandmarks: " << modelPoints.size() << " model landmarks but " << imagePoints.size()
                                       << " image landmarks; give them in corresponding pairs.");
  }
  m_ModelLandmarks = modelPoints;
  m_ImageLandmarks = imagePoints;
  this->Modified();
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::ClearLandmarks()
{
  m_ModelLandmarks.clear();
  m_ImageLandmarks.clear();
  this->Modified();
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::SetGroupWeight(const std::string & groupName, double weight)
{
  if (!(weight >= 0.0) || !std::isfinite(weight))
  {
    itkExceptionMacro("The weight of sensor group '" << groupName << "' must be finite and >= 0, not " << weight
                                                     << ".");
  }
  m_GroupWeights[groupName] = weight;
  this->Modified();
}

template <typename TImage, typename TSegmentation>
double
SMSMRegistrationFilter<TImage, TSegmentation>::GetGroupWeight(const std::string & groupName) const
{
  const auto it = m_GroupWeights.find(groupName);
  return it == m_GroupWeights.end() ? 1.0 : it->second;
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::ClearGroupWeights()
{
  m_GroupWeights.clear();
  this->Modified();
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::SetTorsionFrame(TorsionFrameType frame)
{
  if (!m_TorsionFrameSet || m_TorsionFrame != frame)
  {
    m_TorsionFrame = frame;
    m_TorsionFrameSet = true;
    this->Modified();
  }
}

template <typename TImage, typename TSegmentation>
auto
SMSMRegistrationFilter<TImage, TSegmentation>::GetTorsionFrame() const -> TorsionFrameType
{
  if (m_TorsionFrameSet)
  {
    return m_TorsionFrame;
  }
  const ModelType * model = dynamic_cast<const ModelType *>(this->ProcessObject::GetInput("Model"));
  return model != nullptr ? model->GetTorsionFrame() : TorsionFrameType::Model;
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::UseModelTorsionFrame()
{
  if (m_TorsionFrameSet)
  {
    m_TorsionFrameSet = false;
    this->Modified();
  }
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::GenerateOutputInformation()
{
  // The default would copy the information of the primary input (a model) to the image output.
  const ImageType *  image = this->GetImage();
  SegmentationType * segmentation = this->GetSegmentation();
  if (image == nullptr || segmentation == nullptr)
  {
    return;
  }
  segmentation->SetLargestPossibleRegion(image->GetLargestPossibleRegion());
  segmentation->SetSpacing(image->GetSpacing());
  segmentation->SetOrigin(image->GetOrigin());
  segmentation->SetDirection(image->GetDirection());
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::GenerateInputRequestedRegion()
{
  Superclass::GenerateInputRequestedRegion();
  if (auto * image = const_cast<ImageType *>(this->GetImage()))
  {
    image->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::EnlargeOutputRequestedRegion(DataObject * output)
{
  Superclass::EnlargeOutputRequestedRegion(output);
  output->SetRequestedRegionToLargestPossibleRegion();
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::Warn(const std::string & message)
{
  m_Warnings += message + "\n";
  itkWarningMacro(<< message);
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::ExtractFeatureBlock(const ImageType *                image,
                                                                   const std::vector<SMSMVector3> & positions,
                                                                   unsigned int                     levels,
                                                                   SMSMImageBlock &                 block)
{
  SMSMVector3 lower{ NumericTraits<double>::max(), NumericTraits<double>::max(), NumericTraits<double>::max() };
  SMSMVector3 upper{ -NumericTraits<double>::max(), -NumericTraits<double>::max(), -NumericTraits<double>::max() };
  for (const SMSMVector3 & p : positions)
  {
    for (unsigned int a = 0; a < 3; ++a)
    {
      lower[a] = std::min(lower[a], p[a]);
      upper[a] = std::max(upper[a], p[a]);
    }
  }
  const double diagonal = std::hypot(upper[0] - lower[0], upper[1] - lower[1], upper[2] - lower[2]);
  double       margin = m_FeatureMargin;
  if (!(margin > 0.0))
  {
    const double travel = std::min(m_EffectiveMaximumStepLength * m_MaximumNumberOfIterations, 0.1 * diagonal + 2.0);
    const double coarsest = static_cast<double>(1u << (levels - 1));
    margin =
      m_EffectiveContourSearchDistance + m_IntensitySensorRadius + 3.0 * coarsest * m_EffectiveGradientSigma + travel;
  }
  block = SMSMExtractImageBlock(image, lower, upper, margin);
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::ResetResults()
{
  m_Warnings.clear();
  m_Converged = false;
  m_Quality = SMSMSegmentationQuality{};
  m_Status.clear();
  m_NumberOfIterationsRun = 0;
  m_CurrentIteration = 0;
  m_ClampedMassSteps = 0;
  m_LastMaximumDisplacement = 0.0;
  m_SpringEnergy = m_TorsionEnergy = m_IntensityEnergy = m_ContourEnergy = m_KineticEnergy = 0.0;
  m_ActiveContourSensors = m_ActiveIntensitySensors = 0;
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::CheckInputs(const ModelType * input, const ImageType * image)
{
  if (input->GetNumberOfMasses() == 0)
  {
    itkExceptionMacro("The model has no masses; generate a model first.");
  }
  if (input->GetNumberOfFaces() == 0)
  {
    itkExceptionMacro("The model has no faces: the segmentation is the volume inside the model's surface, so the "
                      "model needs a surface sensor group with faces.");
  }
  try
  {
    input->Validate();
  }
  catch (const ExceptionObject & e)
  {
    itkExceptionMacro("The model is not valid: " << e.GetDescription());
  }
  if constexpr (!NumericTraits<typename ImageType::PixelType>::is_integer)
  {
    // Non-finite voxels would reach the placement's and the quality's registration metrics (which abort on them).
    SizeValueType nonFinite = 0;
    for (ImageRegionConstIterator<ImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
    {
      nonFinite += std::isfinite(static_cast<double>(it.Get())) ? 0 : 1;
    }
    if (nonFinite > 0)
    {
      itkExceptionMacro("The image has " << nonFinite
                                         << " non-finite voxels (NaN or infinite); replace them (for "
                                            "example by the background value) before segmenting.");
    }
  }
}

template <typename TImage, typename TSegmentation>
std::vector<SMSMVector3>
SMSMRegistrationFilter<TImage, TSegmentation>::PlaceInitially(const ModelType * input, const ImageType * image)
{
  m_AutomaticPlacementResult = SMSMAutomaticPlacementResult{};
  m_UsedAutomaticPlacement = false;
  typename TransformType::ConstPointer transform = m_InitialTransform;
  if (m_AutomaticPlacement && m_InitialTransform.IsNull() && m_ModelLandmarks.empty())
  {
    m_AutomaticPlacementResult = SMSMFindAutomaticPlacement(*input, image, this->GetAbortablePlacementOptions());
    m_UsedAutomaticPlacement = true;
    transform = m_AutomaticPlacementResult.transform.GetPointer();
    for (const std::string & warning : m_AutomaticPlacementResult.warnings)
    {
      this->Warn("Automatic placement: " + warning + ".");
    }
  }
  std::vector<SMSMVector3> positions =
    SMSMPlaceModel(*input, transform.GetPointer(), m_ModelLandmarks, m_ImageLandmarks);
  m_EffectiveContourSearchDistance = m_ContourSearchDistance;
  if (m_ContourSearchDistance < 0.0)
  {
    const auto & spacing = image->GetSpacing();
    const double maximumSpacing = std::max(spacing[0], std::max(spacing[1], spacing[2]));
    m_EffectiveContourSearchDistance =
      std::min(6.0, std::max(2.0 * maximumSpacing, 0.5 * SMSMRootMeanSquareRadius(positions)));
  }
  m_PlacedPositions = positions;
  m_InitialPositions.resize(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i)
  {
    m_InitialPositions[i] = PointType(positions[i].data());
  }
  return positions;
}

/** The weight of each mass's sensor: its kind's weight times its group's. */
template <typename TImage, typename TSegmentation>
std::vector<double>
SMSMRegistrationFilter<TImage, TSegmentation>::ComputeSensorWeights(const ModelType & model) const
{
  std::vector<double> groupWeight(model.GetNumberOfGroups(), 1.0);
  for (const auto & entry : m_GroupWeights)
  {
    groupWeight[model.FindGroup(entry.first)] = entry.second;
  }
  std::vector<double> sensorWeights(model.GetNumberOfMasses());
  for (std::size_t i = 0; i < sensorWeights.size(); ++i)
  {
    const ModelType::Mass & mass = model.GetMasses()[i];
    const bool              contour = mass.sensorKind == StableMassSpringModelEnums::SensorKind::Contour;
    sensorWeights[i] = (contour ? m_ContourSensorWeight : m_IntensitySensorWeight) * groupWeight[mass.group];
  }
  return sensorWeights;
}

/** Warns when the adaptation did not converge, when the step cap held many steps back, and when no sensor saw
 * the image. */
template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::WarnAboutTheAdaptation(const ModelType & model,
                                                                      bool              blockEmpty,
                                                                      double            gradientPercentile99,
                                                                      SizeValueType     everActive)
{
  if (!m_Converged)
  {
    // Name the cause: a model that hardly moves is held back by the integration, not by oscillation.
    std::ostringstream msg;
    msg << "The adaptation did not converge within " << m_MaximumNumberOfIterations << " iterations";
    const bool   still = m_LastMaximumDisplacement < m_ConvergenceTolerance;
    const double dampingSteps = m_Damping * m_TimeStep;
    if (still && dampingSteps > 100.0)
    {
      msg << ": the model hardly moves (last maximum displacement " << m_LastMaximumDisplacement
          << " mm) although its forces are not in balance, because the time step (" << m_TimeStep
          << ") times the damping (" << m_Damping << ") is so large that each step covers only 1/(1 + " << dampingSteps
          << ") of the way to equilibrium; lower the time step (default 0.05).";
    }
    else if (still && m_TimeStep < 1e-3)
    {
      msg << ": the model hardly moves (last maximum displacement " << m_LastMaximumDisplacement
          << " mm) because the time step (" << m_TimeStep << ") is very small; raise the time step (default 0.05).";
    }
    else if (still)
    {
      msg << ": the model moves slowly (last maximum displacement " << m_LastMaximumDisplacement
          << " mm) but its forces are not yet in balance; raise the iteration cap.";
    }
    else
    {
      msg << " (last maximum displacement " << m_LastMaximumDisplacement
          << " mm); raise the iteration cap or the damping.";
    }
    this->Warn(msg.str());
  }
  const double clampedShare =
    static_cast<double>(m_ClampedMassSteps) /
    std::max<double>(1.0, static_cast<double>(m_NumberOfIterationsRun) * model.GetNumberOfMasses());
  if (clampedShare > 0.25)
  {
    std::ostringstream msg;
    msg << "The step cap (" << m_EffectiveMaximumStepLength << " mm per iteration) limited "
        << static_cast<int>(100.0 * clampedShare + 0.5)
        << "% of the mass steps; the time step may be too large or the damping too small.";
    this->Warn(msg.str());
  }
  if (!blockEmpty && !(gradientPercentile99 > 0.0))
  {
    this->Warn("The image has no contrast where the model is (constant intensity): no sensor sees an edge, so "
               "the model only kept its shape.");
  }
  else if (everActive == 0 && !blockEmpty && (m_ContourSensorWeight > 0.0 || m_IntensitySensorWeight > 0.0))
  {
    this->Warn("No sensor responded to the image (no edge above the contour threshold, no intensity near the "
               "sensors' targets): the model only kept its shape.");
  }
}

/** Voxelises the deformed model on the image's grid into the segmentation output. */
template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::WriteSegmentation(const ModelType & model, const ImageType * image)
{
  SegmentationType * segmentation = this->GetSegmentation();
  segmentation->SetRegions(segmentation->GetLargestPossibleRegion());
  segmentation->Allocate();
  const typename ImageType::RegionType region = image->GetLargestPossibleRegion();
  SMSMVoxelGrid                        grid;
  for (unsigned int a = 0; a < 3; ++a)
  {
    grid.size[a] = region.GetSize(a);
  }
  PointType origin;
  image->TransformIndexToPhysicalPoint(region.GetIndex(), origin);
  grid.origin = { origin[0], origin[1], origin[2] };
  grid.physicalToIndex = SMSMPhysicalToIndexMatrix(image);
  std::vector<unsigned char> mask;
  SMSMVoxelizeModel(model, grid, mask, m_SurfaceRefinementLevels);
  ImageRegionIterator<SegmentationType> it(segmentation, region);
  for (std::size_t v = 0; !it.IsAtEnd(); ++it, ++v)
  {
    it.Set(static_cast<typename SegmentationType::PixelType>(mask[v]));
  }
}

template <typename TImage, typename TSegmentation>
SMSMAutomaticPlacementOptions
SMSMRegistrationFilter<TImage, TSegmentation>::GetAbortablePlacementOptions()
{
  SMSMAutomaticPlacementOptions options = m_AutomaticPlacementOptions;
  const std::function<bool()>   userRequested = options.abortRequested;
  auto                          lastEvent = std::chrono::steady_clock::time_point{};
  options.abortRequested = [this, userRequested, lastEvent]() mutable {
    const auto now = std::chrono::steady_clock::now();
    if (now - lastEvent >= std::chrono::milliseconds(10))
    {
      lastEvent = now;
      this->UpdateProgress(this->GetProgress());
    }
    return this->GetAbortGenerateData() || (userRequested && userRequested());
  };
  return options;
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::GenerateData()
{
  const auto        start = std::chrono::steady_clock::now();
  const ModelType * input = this->GetModel();
  const ImageType * image = this->GetImage();
  if (input == nullptr || image == nullptr)
  {
    itkExceptionMacro("Both a model (SetModel) and an image (SetImage) are needed.");
  }
  this->ResetResults();
  this->CheckInputs(input, image);
  const auto & spacing = image->GetSpacing();
  const double minimumSpacing = std::min(spacing[0], std::min(spacing[1], spacing[2]));
  m_EffectiveMaximumStepLength = m_MaximumStepLength > 0.0 ? m_MaximumStepLength : 0.5 * minimumSpacing;
  m_EffectiveGradientSigma = m_GradientSigma >= 0.0 ? m_GradientSigma : std::cbrt(spacing[0] * spacing[1] * spacing[2]);

  std::vector<SMSMVector3>  positions = this->PlaceInitially(input, image);
  const std::vector<double> sensorWeights = this->ComputeSensorWeights(*input);

  // The image block the model can reach, and the coarse-to-fine schedule: one level per learned profile level
  // (coarsest first), a single level for a model without profiles.
  const ModelType::ProfileSettings & profiles = input->GetProfileSettings();
  const bool                         useProfiles = m_UseProfiles && profiles.IsEnabled();
  const unsigned int                 levels = useProfiles ? profiles.levels : 1;
  const bool                         adapt = m_MaximumNumberOfIterations > 0;
  SMSMImageBlock                     block;
  double                             gain = 1.0;
  if (adapt)
  {
    this->ExtractFeatureBlock(image, positions, levels, block);
    m_FeatureVoxels = block.size[0] * block.size[1] * block.size[2];
    if (block.IsEmpty())
    {
      this->Warn("The placed model lies entirely outside the image: no sensor sees the image, so the model only "
                 "relaxes to its rest shape. Check the initial transform or the landmarks.");
    }
    const double scale = SMSMInterquartileRange(block);
    if (useProfiles && profiles.intensityScale > 0.0 && scale > 0.0)
    {
      gain = scale / profiles.intensityScale;
    }
  }
  SMSMUpdateProgressOrAbort(this, 0.1);

  SMSMDynamicsEngine::Parameters parameters = this->DynamicsParameters(minimumSpacing, gain);
  SMSMDynamicsEngine             engine;
  SMSMImageFeatures              features;
  // The per-step loops are short (tens to hundreds of microseconds): one work unit per thread, because every
  // extra unit costs a hand-off to the pool in every step. The results do not depend on it.
  MultiThreaderBase * threader = this->GetMultiThreader();
  const auto          workUnits = std::max<ThreadIdType>(
    1, std::min<ThreadIdType>(this->GetNumberOfWorkUnits(), threader->GetMaximumNumberOfThreads()));
  SizeValueType everActive = 0;
  m_FeatureSeconds = 0.0;
  for (unsigned int level = levels; level-- > 0;)
  {
    // Level l smooths with 2^l sigma and searches the profiles of level l, over J steps of 2^l step each side:
    // the coarsest level reaches the contour search distance.
    const double factor = static_cast<double>(1u << level);
    const double sigma =
      useProfiles && m_GradientSigma < 0.0 ? profiles.sigma * factor : m_EffectiveGradientSigma * factor;
    if (adapt)
    {
      const auto featureStart = std::chrono::steady_clock::now();
      threader->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
      features.Compute(block, sigma, threader);
      m_FeatureSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - featureStart).count();
    }
    m_EffectiveContourThreshold =
      m_ContourThreshold > 0.0 ? m_ContourThreshold : 0.2 * features.GetGradientMagnitudePercentile99();
    parameters.contourThreshold = m_EffectiveContourThreshold;
    parameters.edgeSmoothingSigma = sigma;
    if (useProfiles)
    {
      const double coarsestStep = profiles.step * static_cast<double>(1u << (levels - 1));
      parameters.profileLevel = level;
      parameters.profileStep = profiles.step * factor;
      // Candidates lie half a step apart.
      parameters.profileSearchSteps = static_cast<unsigned int>(
        std::clamp(std::lround(2.0 * m_EffectiveContourSearchDistance / coarsestStep), 4L, 128L));
    }
    if (level + 1 == levels)
    {
      engine.Initialize(*input, positions, sensorWeights, parameters, adapt ? &features : nullptr);
    }
    else
    {
      engine.SetLevel(parameters, adapt ? &features : nullptr);
    }
    threader->SetNumberOfWorkUnits(workUnits);
    // The coarser levels get an equal share of the iterations at most; the finest gets what is left.
    const unsigned int budget =
      level == 0 ? m_MaximumNumberOfIterations - m_NumberOfIterationsRun : m_MaximumNumberOfIterations / levels;
    everActive += this->IterateLevel(engine, threader, budget, factor, 0.1 * minimumSpacing * factor);
    positions = engine.GetPositions();
  }
  if (adapt)
  {
    this->WarnAboutTheAdaptation(*input, block.IsEmpty(), features.GetGradientMagnitudePercentile99(), everActive);
  }
  this->MakeOutputModel(*input, image, engine, adapt);
  this->UpdateProgress(0.9f);
  this->WriteSegmentation(*this->GetOutputModel(), image);
  m_ElapsedSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  this->UpdateProgress(1.0f);
}

template <typename TImage, typename TSegmentation>
SMSMDynamicsEngine::Parameters
SMSMRegistrationFilter<TImage, TSegmentation>::DynamicsParameters(double minimumSpacing, double gain) const
{
  SMSMDynamicsEngine::Parameters parameters;
  parameters.springWeight = m_SpringWeight;
  parameters.torsionWeight = m_TorsionWeight;
  parameters.damping = m_Damping;
  parameters.timeStep = m_TimeStep;
  parameters.frame = this->GetTorsionFrame();
  parameters.sizeInvariant = m_SizeInvariant;
  parameters.maximumScaleChange = m_MaximumScaleChange;
  parameters.scalePrior = m_ScalePrior;
  parameters.maximumStepLength = m_EffectiveMaximumStepLength;
  parameters.intensitySensorRadius = m_IntensitySensorRadius;
  parameters.intensitySampleSpacing = std::max(0.5 * m_IntensitySensorRadius, 0.5 * minimumSpacing);
  parameters.contourSearchDistance = m_EffectiveContourSearchDistance;
  parameters.contourSampleStep = std::min(0.5 * minimumSpacing, std::max(m_EffectiveContourSearchDistance / 4.0, 1e-3));
  parameters.contourExponent = m_ContourExponent;
  parameters.contourDistancePenalty = m_ContourDistancePenalty;
  parameters.profileMinimumCorrelation = m_ProfileMinimumCorrelation;
  parameters.profileGain = gain;
  return parameters;
}

template <typename TImage, typename TSegmentation>
SizeValueType
SMSMRegistrationFilter<TImage, TSegmentation>::IterateLevel(SMSMDynamicsEngine & engine,
                                                            MultiThreaderBase *  threader,
                                                            unsigned int         budget,
                                                            double               factor,
                                                            double               voxelTolerance)
{
  SizeValueType everActive = 0;
  unsigned int  quiet = 0;
  m_Converged = false;
  // Converged also when, over a window of ConvergenceWindow steps, no mass moved by more than a tenth of a voxel
  // (2^l tenths on level l): the result no longer changes at the voxel scale.
  std::vector<SMSMVector3> windowStart = engine.GetPositions();
  unsigned int             windowSteps = 0;
  for (unsigned int step = 0; step < budget; ++step)
  {
    const SMSMDynamicsEngine::StepResult result = engine.Step(threader);
    const unsigned int                   iteration = ++m_NumberOfIterationsRun;
    m_CurrentIteration = iteration;
    m_LastMaximumDisplacement = result.maximumDisplacement;
    m_SpringEnergy = result.springEnergy;
    m_TorsionEnergy = result.torsionEnergy;
    m_IntensityEnergy = result.intensityEnergy;
    m_ContourEnergy = result.contourEnergy;
    m_KineticEnergy = result.kineticEnergy;
    m_ActiveContourSensors = result.activeContourSensors;
    m_ActiveIntensitySensors = result.activeIntensitySensors;
    m_ClampedMassSteps += result.clampedMasses;
    m_ModelRotation = engine.GetModelRotation();
    everActive += result.activeContourSensors + result.activeIntensitySensors;
    this->InvokeEvent(IterationEvent());
    this->UpdateProgress(static_cast<float>(0.1 + 0.8 * iteration / m_MaximumNumberOfIterations));
    // A coarser level only has to bring the model near: its tolerance grows with its step, 2^l.
    quiet = result.convergenceMeasure < m_ConvergenceTolerance * factor ? quiet + 1 : 0;
    if (quiet >= m_ConvergenceSteps)
    {
      m_Converged = true;
      break;
    }
    // Below a time step of 1e-3 stillness says nothing (each step moves the masses too little to tell).
    if (m_ConvergenceTolerance > 0.0 && m_TimeStep >= 1e-3 && ++windowSteps >= m_ConvergenceWindow)
    {
      const std::vector<SMSMVector3> & now = engine.GetPositions();
      double                           moved = 0.0;
      for (std::size_t i = 0; i < now.size(); ++i)
      {
        moved = std::max(
          moved,
          std::hypot(now[i][0] - windowStart[i][0], now[i][1] - windowStart[i][1], now[i][2] - windowStart[i][2]));
      }
      // Near equilibrium too (convergenceMeasure includes each mass's distance from the equilibrium of its
      // forces), so that a model held still by a tiny time step does not count as converged.
      if (moved < voxelTolerance && result.convergenceMeasure < voxelTolerance)
      {
        m_Converged = true;
        break;
      }
      windowStart = now;
      windowSteps = 0;
    }
    // An observer of the IterationEvent or the ProgressEvent may abort: the outputs are released and
    // itk::ProcessAborted is thrown.
    SMSMThrowIfAborted(this);
  }
  return everActive;
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::MakeOutputModel(const ModelType &          input,
                                                               const ImageType *          image,
                                                               const SMSMDynamicsEngine & engine,
                                                               bool                       adapt)
{
  ModelType * output = this->GetOutputModel();
  output->DeepCopy(&input);
  const std::vector<SMSMVector3> & finalPositions = engine.GetPositions();
  for (std::size_t i = 0; i < finalPositions.size(); ++i)
  {
    for (unsigned int a = 0; a < 3; ++a)
    {
      if (!std::isfinite(finalPositions[i][a]))
      {
        itkExceptionMacro("Mass " << i << " has a non-finite position after the adaptation.");
      }
      output->GetMasses()[i].position[a] = finalPositions[i][a];
    }
  }
  // Normals of the deformed surface.
  const std::vector<ModelType::VectorType> normals = output->ComputeVertexNormals();
  for (std::size_t i = 0; i < normals.size(); ++i)
  {
    if (output->GetMasses()[i].sensorKind == StableMassSpringModelEnums::SensorKind::Contour &&
        normals[i].GetNorm() > 0.0)
    {
      output->GetMasses()[i].normal = normals[i];
    }
  }
  double anatomy = -1.0;
  if (input.HasPlacementImage())
  {
    const double copySpacing =
      input.HasPlacementContext() ? input.GetPlacementContext().spacing[0] : input.GetPlacementImage().spacing[0];
    anatomy = SMSMResultAnatomyMatch(input, finalPositions, SMSMDownsampleForPlacement(image, copySpacing));
  }
  m_Quality =
    SMSMAssessSegmentation(input,
                           m_PlacedPositions,
                           finalPositions,
                           adapt ? engine.GetContourConfidences() : std::vector<double>(finalPositions.size(), 1.0),
                           m_UsedAutomaticPlacement ? &m_AutomaticPlacementResult : nullptr,
                           anatomy);
  output->SetMassQuality(m_Quality.massQuality);
  m_Status = !adapt ? "placed only" : (m_Converged ? "converged" : "not converged");
  output->Modified();
}

template <typename TImage, typename TSegmentation>
void
SMSMRegistrationFilter<TImage, TSegmentation>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "InitialTransform: " << (m_InitialTransform ? m_InitialTransform->GetNameOfClass() : "(none)")
     << std::endl;
  os << indent << "Landmarks: " << m_ModelLandmarks.size() << " pairs" << std::endl;
  os << indent << "AutomaticPlacement: " << m_AutomaticPlacement << " (affine " << m_AutomaticPlacementOptions.affine
     << ", used " << m_UsedAutomaticPlacement << ", metric " << m_AutomaticPlacementResult.metric << ")" << std::endl;
  os << indent << "GroupWeights:";
  for (const auto & entry : m_GroupWeights)
  {
    os << " " << entry.first << "=" << entry.second;
  }
  os << std::endl;
  os << indent << "SpringWeight: " << m_SpringWeight << std::endl;
  os << indent << "TorsionWeight: " << m_TorsionWeight << std::endl;
  os << indent << "IntensitySensorWeight: " << m_IntensitySensorWeight << std::endl;
  os << indent << "ContourSensorWeight: " << m_ContourSensorWeight << std::endl;
  os << indent << "Damping: " << m_Damping << std::endl;
  os << indent << "TimeStep: " << m_TimeStep << std::endl;
  os << indent << "TorsionFrame: " << (m_TorsionFrameSet ? ToString(m_TorsionFrame) : std::string("(model's)"))
     << std::endl;
  os << indent << "SizeInvariant: " << m_SizeInvariant << std::endl;
  os << indent << "MaximumStepLength: " << m_MaximumStepLength << std::endl;
  os << indent << "ConvergenceTolerance: " << m_ConvergenceTolerance << std::endl;
  os << indent << "ConvergenceSteps: " << m_ConvergenceSteps << std::endl;
  os << indent << "ConvergenceWindow: " << m_ConvergenceWindow << std::endl;
  os << indent << "MaximumNumberOfIterations: " << m_MaximumNumberOfIterations << std::endl;
  os << indent << "IntensitySensorRadius: " << m_IntensitySensorRadius << std::endl;
  os << indent << "ContourSearchDistance: " << m_ContourSearchDistance << std::endl;
  os << indent << "EffectiveContourSearchDistance: " << m_EffectiveContourSearchDistance << std::endl;
  os << indent << "GradientSigma: " << m_GradientSigma << std::endl;
  os << indent << "ContourThreshold: " << m_ContourThreshold << std::endl;
  os << indent << "ContourExponent: " << m_ContourExponent << std::endl;
  os << indent << "ContourDistancePenalty: " << m_ContourDistancePenalty << std::endl;
  os << indent << "FeatureMargin: " << m_FeatureMargin << std::endl;
  os << indent << "UseProfiles: " << m_UseProfiles << std::endl;
  os << indent << "ProfileMinimumCorrelation: " << m_ProfileMinimumCorrelation << std::endl;
  os << indent << "MaximumScaleChange: " << m_MaximumScaleChange << std::endl;
  os << indent << "ScalePrior: " << m_ScalePrior << std::endl;
  os << indent << "SurfaceRefinementLevels: " << m_SurfaceRefinementLevels << std::endl;
  os << indent << "CurrentIteration: " << m_CurrentIteration << std::endl;
  os << indent << "LastMaximumDisplacement: " << m_LastMaximumDisplacement << std::endl;
  os << indent << "Energies (spring, torsion, intensity, contour, kinetic): " << m_SpringEnergy << ", "
     << m_TorsionEnergy << ", " << m_IntensityEnergy << ", " << m_ContourEnergy << ", " << m_KineticEnergy << std::endl;
  os << indent << "ActiveContourSensors: " << m_ActiveContourSensors << std::endl;
  os << indent << "ActiveIntensitySensors: " << m_ActiveIntensitySensors << std::endl;
  os << indent << "NumberOfIterationsRun: " << m_NumberOfIterationsRun << std::endl;
  os << indent << "Converged: " << m_Converged << std::endl;
  os << indent << "Status: " << m_Status << std::endl;
  os << indent << "QualityScore: " << m_Quality.score << (m_Quality.review ? " (review)" : "") << std::endl;
  os << indent << "ElapsedSeconds: " << m_ElapsedSeconds << std::endl;
  os << indent << "FeatureSeconds: " << m_FeatureSeconds << std::endl;
  os << indent << "FeatureVoxels: " << m_FeatureVoxels << std::endl;
  os << indent << "ClampedMassSteps: " << m_ClampedMassSteps << std::endl;
  os << indent << "EffectiveMaximumStepLength: " << m_EffectiveMaximumStepLength << std::endl;
  os << indent << "EffectiveContourThreshold: " << m_EffectiveContourThreshold << std::endl;
  os << indent << "EffectiveGradientSigma: " << m_EffectiveGradientSigma << std::endl;
  os << indent << "InitialPositions: " << m_InitialPositions.size() << std::endl;
  os << indent << "ModelRotation: [" << m_ModelRotation[0] << " " << m_ModelRotation[1] << " " << m_ModelRotation[2]
     << "; " << m_ModelRotation[3] << " " << m_ModelRotation[4] << " " << m_ModelRotation[5] << "; "
     << m_ModelRotation[6] << " " << m_ModelRotation[7] << " " << m_ModelRotation[8] << "]" << std::endl;
  os << indent << "Warnings: " << m_Warnings << std::endl;
}

} // end namespace itk

#endif
