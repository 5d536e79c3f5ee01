/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkStableMassSpringModelGenerator_hxx
#define itkStableMassSpringModelGenerator_hxx

#include "itkStableMassSpringModelGenerator.h"

#include "itkDelaunaySpringFilter.h"
#include "itkImageRegionConstIterator.h"
#include "itkCastImageFilter.h"
#include "itkModelAssemblyFilter.h"
#include "itkSMSMModelFidelity.h"
#include "itkSMSMPlacementImage.h"
#include "itkSMSMSensorAppearance.h"
#include "itkProgressAccumulator.h"
#include "detail/itkSMSMAbort.h"
#include "itkSensorCentroidThinningFilter.h"
#include "itkSurfaceSensorMeshFilter.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <type_traits>

namespace itk
{

template <typename TSegmentation, typename TIntensityImage>
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::StableMassSpringModelGenerator()
{
  this->SetPrimaryInputName("Segmentation");
  this->AddRequiredInputName("Segmentation");
  this->AddOptionalInputName("IntensityImage");
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

template <typename TSegmentation, typename TIntensityImage>
ProcessObject::DataObjectPointer
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::MakeOutput(DataObjectPointerArraySizeType)
{
  return ModelType::New().GetPointer();
}

template <typename TSegmentation, typename TIntensityImage>
auto
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::GetOutput() -> ModelType *
{
  return static_cast<ModelType *>(this->ProcessObject::GetOutput(0));
}

template <typename TSegmentation, typename TIntensityImage>
void
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::ApplyPreset(const std::string & name)
{
  if (name == "ventricle" || name == "lv")
  {
    // Left ventricle in perfusion SPECT (paper section 6.1): wall and blood pool volumetric, wall surface.
    m_Preset = "ventricle";
    m_InnerRegionMethod = InnerRegionEnum::Hull;
    m_ObjectGroupName = "wall";
    m_InnerGroupName = "blood-pool";
    m_SensorSpacing = 9.0;
    m_InnerSensorSpacing = 0.0;
    m_GenerateSurface = true;
    // The paper's model had 124 faces. The surface here follows the wall (an automatic edge length, refined
    // until the rest surface is faithful to the sample), which keeps its inner and outer sides apart.
    m_SurfaceTargetNumberOfFaces = 0;
    m_SurfaceEdgeLength = 0.0;
    m_PruneFactor = 1.8;
  }
  else if (name == "cartilage")
  {
    // Thyroid cartilage in CT (paper section 6.2): one volumetric group and its surface; thin plates and horns.
    m_Preset = "cartilage";
    m_InnerRegionMethod = InnerRegionEnum::None;
    m_ObjectGroupName = "cartilage";
    m_InnerGroupName = "inner";
    m_SensorSpacing = 4.0;
    m_InnerSensorSpacing = 0.0;
    m_GenerateSurface = true;
    m_SurfaceTargetNumberOfFaces = 0;
    m_SurfaceEdgeLength = 3.0;
    m_PruneFactor = 1.8;
  }
  else
  {
    itkExceptionMacro("Unknown preset '" << name << "': use ventricle or cartilage.");
  }
  this->Modified();
}

template <typename TSegmentation, typename TIntensityImage>
void
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::GenerateData()
{
  using Clock = std::chrono::steady_clock;
  m_StepTimes.clear();
  this->SetCurrentStep("");
  m_Regions = nullptr;
  const auto total = Clock::now();
  this->VerifyIntensityGrid();

  // The steps run one after the other, each on this generator's work units. The accumulator adds their
  // progress to this generator's and passes an abort request of this generator on to the step running, which
  // stops at its next check (itk::ProcessAborted); between steps the generator checks its own flag.
  auto progress = ProgressAccumulator::New();
  progress->SetMiniPipelineFilter(this);
  const auto run = [&](ProcessObject * step, const std::string & name) {
    this->SetCurrentStep(name);
    const auto start = Clock::now();
    step->Update();
    SMSMThrowIfAborted(this);
    m_StepTimes.emplace_back(name, std::chrono::duration<double>(Clock::now() - start).count());
  };
  const auto addStep = [&](ProcessObject * step, float weight) {
    step->SetNumberOfWorkUnits(this->GetNumberOfWorkUnits());
    progress->RegisterInternalFilter(step, weight);
  };

  // 1. Region marking.
  using MarkingType = RegionMarkingFilter<SegmentationType, LabelImageType>;
  auto marking = MarkingType::New();
  marking->SetInput(this->GetSegmentation());
  marking->SetInputObjectLabel(m_InputObjectLabel);
  marking->SetInnerRegionMethod(m_InnerRegionMethod);
  marking->SetMinimumComponentVolume(m_MinimumComponentVolume);
  addStep(marking, 0.15f);
  run(marking, "region marking");
  typename LabelImageType::Pointer regions = marking->GetOutput();
  regions->DisconnectPipeline();
  this->ChooseDetail(regions, marking->GetLabelledRegion());
  const bool innerPresent = marking->GetNumberOfInnerVoxels() > 0;
  if (m_InnerRegionMethod != InnerRegionEnum::None && !innerPresent)
  {
    itkWarningMacro("No inner region was found by the " << m_InnerRegionMethod
                                                        << " method; the model has no inner group.");
  }

  // The intensity image as a view: the steps must not update the pipeline of this generator's input.
  typename IntensityImageType::Pointer intensity;
  if (this->GetIntensityImage() != nullptr)
  {
    intensity = IntensityImageType::New();
    intensity->Graft(this->GetIntensityImage());
  }
  struct Region
  {
    unsigned char label;
    std::string   name;
    double        spacing;
    double        givenIntensity;
    double        binaryValue;
  };
  std::vector<Region> volumes{
    { MarkingType::ObjectLabel, m_ObjectGroupName, m_EffectiveSensorSpacing, m_ObjectIntensity, 1.0 }
  };
  if (innerPresent)
  {
    volumes.push_back({ MarkingType::InnerLabel,
                        m_InnerGroupName,
                        m_InnerSensorSpacing > 0.0 ? m_InnerSensorSpacing : m_EffectiveSensorSpacing,
                        m_InnerIntensity,
                        0.0 });
  }
  if (!intensity && (std::isnan(m_ObjectIntensity) || (innerPresent && std::isnan(m_InnerIntensity))))
  {
    itkWarningMacro("No sample intensity image and no given target intensities: the object's sensors target 1 "
                    "and the inner region's 0, the values of a binary image. Give an image or the intensities.");
  }

  // 2. Per region, the sensor thinning and then the Delaunay springs: a volumetric submodel.
  auto        assembly = ModelAssemblyFilter::New();
  const float regionWeight = 0.55f / static_cast<float>(volumes.size());
  for (const Region & region : volumes)
  {
    using ThinningType = SensorCentroidThinningFilter<LabelImageType, IntensityImageType>;
    auto thinning = ThinningType::New();
    thinning->SetRegionImage(regions);
    thinning->SetRegionLabel(region.label);
    thinning->SetNeighbourhoodRadius(region.spacing);
    thinning->SetIntensityTolerance(m_IntensityTolerance);
    thinning->SetGroupName(region.name);
    thinning->SetSearchRegion(marking->GetLabelledRegion());
    if (!std::isnan(region.givenIntensity) || !intensity)
    {
      thinning->SetTargetIntensity(std::isnan(region.givenIntensity) ? region.binaryValue : region.givenIntensity);
      thinning->UseGivenTargetIntensityOn();
    }
    else
    {
      thinning->SetIntensityImage(intensity);
    }
    addStep(thinning, regionWeight * 0.8f);
    run(thinning, "sensor thinning (" + region.name + ")");

    using DelaunayType = DelaunaySpringFilter<LabelImageType>;
    auto delaunay = DelaunayType::New();
    delaunay->SetInput(thinning->GetOutput());
    delaunay->SetRegionImage(regions);
    delaunay->SetRegionLabel(region.label);
    delaunay->SetPruneFactor(m_PruneFactor);
    addStep(delaunay, regionWeight * 0.2f);
    run(delaunay, "Delaunay springs (" + region.name + ")");
    typename ModelType::Pointer submodel = delaunay->GetOutput();
    submodel->DisconnectPipeline();
    assembly->AddInput(submodel);
  }

  // 3. The surface submodel of the object; with an automatic edge length, made again with shorter edges while
  // its rest surface is not faithful to the object.
  m_Fidelity = 0.0;
  m_SurfaceMeanEdgeLength = 0.0;
  if (m_GenerateSurface)
  {
    const bool   automaticEdge = m_SurfaceTargetNumberOfFaces == 0 && !(m_SurfaceEdgeLength > 0.0);
    const auto & spacing = regions->GetSpacing();
    const double minimumEdge =
      std::max(1.2 * std::cbrt(spacing[0] * spacing[1] * spacing[2]), m_BudgetSurfaceEdgeLength);
    typename ModelType::Pointer submodel;
    for (unsigned int attempt = 0;; ++attempt)
    {
      using SurfaceType = SurfaceSensorMeshFilter<LabelImageType, IntensityImageType>;
      auto surface = SurfaceType::New();
      surface->SetInput(regions);
      surface->SetRegionLabel(MarkingType::ObjectLabel);
      surface->SetSearchRegion(marking->GetLabelledRegion());
      if (intensity)
      {
        surface->SetIntensityImage(intensity);
      }
      surface->SetTargetNumberOfFaces(m_SurfaceTargetNumberOfFaces);
      surface->SetTargetEdgeLength(m_EffectiveSurfaceEdgeLength);
      surface->SetMaximumEdgeLength(m_SurfaceMaximumEdgeLength);
      surface->SetPolarity(m_SurfacePolarity);
      surface->SetGroupName(m_ObjectGroupName + "-surface");
      addStep(surface, attempt == 0 ? 0.25f : 0.0f);
      run(surface, "surface mesh");
      submodel = surface->GetOutput();
      submodel->DisconnectPipeline();
      m_Fidelity = this->MeasureFidelity(*submodel, regions);
      if (!automaticEdge || !this->NeedsFinerSurface(*submodel) || m_EffectiveSurfaceEdgeLength <= minimumEdge ||
          attempt >= 3)
      {
        break;
      }
      m_EffectiveSurfaceEdgeLength = std::max(minimumEdge, 0.7 * m_EffectiveSurfaceEdgeLength);
    }
    m_SurfaceMeanEdgeLength = MeanFaceEdgeLength(*submodel);
    assembly->AddInput(submodel);
    if (m_Fidelity < 0.95)
    {
      itkWarningMacro("The rest surface's fidelity to the sample is "
                      << m_Fidelity
                      << " (Dice, below 0.95): the model cannot segment better than that; give a shorter surface_edge "
                         "or more surface_faces.");
    }
  }

  // 4. Assembly.
  assembly->SetTorsionFrame(m_TorsionFrame);
  addStep(assembly, 0.05f);
  run(assembly, "assembly");

  ModelType * output = this->GetOutput();
  output->Graft(assembly->GetOutput());
  this->EstimateSegmentationCost(*output, regions);
  if (intensity && m_LearnAppearance)
  {
    this->SetCurrentStep("sensor appearance");
    const auto start = Clock::now();
    this->LearnAppearance(*output, intensity, regions);
    m_StepTimes.emplace_back("sensor appearance", std::chrono::duration<double>(Clock::now() - start).count());
  }
  if (m_StorePlacementImage)
  {
    this->SetCurrentStep("placement image");
    const auto                             start = Clock::now();
    typename Image<float, 3>::ConstPointer floatIntensity;
    if (intensity)
    {
      if constexpr (std::is_same<IntensityImageType, Image<float, 3>>::value)
      {
        floatIntensity = intensity.GetPointer();
      }
      else
      {
        auto cast = CastImageFilter<IntensityImageType, Image<float, 3>>::New();
        cast->SetInput(intensity);
        cast->Update();
        floatIntensity = cast->GetOutput();
      }
    }
    // The tight copy that placement refines on, and the wide one its global search uses (the object with a margin
    // of its own extent, at least 20 mm, on a grid of the same number of voxels): a small structure is found by
    // the anatomy around it. A copy that cannot be made leaves the model without automatic placement, with a
    // warning; the model itself is fine.
    try
    {
      output->SetPlacementImage(SMSMMakePlacementImage(floatIntensity, regions, m_ObjectLower, m_ObjectUpper));
      output->SetPlacementContext(
        SMSMMakePlacementImage(floatIntensity, regions, m_ObjectLower, m_ObjectUpper, 40, 1.0, 20.0));
    }
    catch (const ExceptionObject & e)
    {
      output->RemovePlacementImage();
      itkWarningMacro("The model has no placement image, so it cannot place itself in a new image (give it an "
                      "initial transform or landmarks): "
                      << e.GetDescription());
    }
    m_StepTimes.emplace_back("placement image", std::chrono::duration<double>(Clock::now() - start).count());
  }
  this->RecordParameters(output);
  m_Regions = regions;
  m_StepTimes.emplace_back("total", std::chrono::duration<double>(Clock::now() - total).count());
  this->SetCurrentStep("");
}

template <typename TSegmentation, typename TIntensityImage>
void
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::VerifyIntensityGrid() const
{
  const SegmentationType *   segmentation = this->GetSegmentation();
  const IntensityImageType * intensity = this->GetIntensityImage();
  if (intensity == nullptr)
  {
    return;
  }
  const double tolerance = 1e-4 * segmentation->GetSpacing()[0];
  bool         same = segmentation->GetLargestPossibleRegion() == intensity->GetLargestPossibleRegion();
  for (unsigned int d = 0; d < 3 && same; ++d)
  {
    same = std::abs(segmentation->GetSpacing()[d] - intensity->GetSpacing()[d]) <= tolerance &&
           std::abs(segmentation->GetOrigin()[d] - intensity->GetOrigin()[d]) <= tolerance;
    for (unsigned int e = 0; e < 3 && same; ++e)
    {
      same = std::abs(segmentation->GetDirection()[d][e] - intensity->GetDirection()[d][e]) <= 1e-6;
    }
  }
  if (!same)
  {
    itkExceptionMacro("The sample intensity image and the segmentation are on different grids (size, spacing, "
                      "origin or direction differ); resample one onto the other first.");
  }
}

template <typename TSegmentation, typename TIntensityImage>
void
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::ChooseDetail(
  const LabelImageType *                      regions,
  const typename LabelImageType::RegionType & objectRegion)
{
  // The object's physical box: the corners of its index region, grown by half a voxel.
  const auto & spacing = regions->GetSpacing();
  const double voxel = std::cbrt(spacing[0] * spacing[1] * spacing[2]);
  for (unsigned int a = 0; a < 3; ++a)
  {
    m_ObjectLower[a] = NumericTraits<double>::max();
    m_ObjectUpper[a] = -NumericTraits<double>::max();
  }
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    typename LabelImageType::IndexType index = objectRegion.GetIndex();
    for (unsigned int a = 0; a < 3; ++a)
    {
      if ((corner >> a) & 1u)
      {
        index[a] += static_cast<IndexValueType>(objectRegion.GetSize(a)) - 1;
      }
    }
    typename LabelImageType::PointType p;
    regions->TransformIndexToPhysicalPoint(index, p);
    for (unsigned int a = 0; a < 3; ++a)
    {
      m_ObjectLower[a] = std::min(m_ObjectLower[a], p[a] - voxel);
      m_ObjectUpper[a] = std::max(m_ObjectUpper[a], p[a] + voxel);
    }
  }
  m_ObjectThickness = SMSMObjectThickness(SMSMExtractImageBlock(regions, m_ObjectLower, m_ObjectUpper, voxel),
                                          RegionMarkingFilter<SegmentationType, LabelImageType>::ObjectLabel);
  const double thickness = m_ObjectThickness > 0.0 ? m_ObjectThickness : 8.0;
  m_EffectiveSensorSpacing = m_SensorSpacing > 0.0 ? m_SensorSpacing : std::clamp(2.0 * thickness, 2.0 * voxel, 8.0);
  // The face budget's edge: the surface's area from the object's volume and thickness (T = 2 V / A).
  m_BudgetSurfaceEdgeLength = 0.0;
  if (m_SurfaceFaceBudget > 0 && m_ObjectThickness > 0.0)
  {
    SizeValueType objectVoxels = 0;
    for (ImageRegionConstIterator<LabelImageType> it(regions, objectRegion); !it.IsAtEnd(); ++it)
    {
      objectVoxels += it.Get() == RegionMarkingFilter<SegmentationType, LabelImageType>::ObjectLabel;
    }
    const double area = 2.0 * static_cast<double>(objectVoxels) * spacing[0] * spacing[1] * spacing[2] / thickness;
    m_BudgetSurfaceEdgeLength =
      std::sqrt(1.15 * area / (std::sqrt(3.0) / 4.0 * static_cast<double>(m_SurfaceFaceBudget)));
  }
  m_EffectiveSurfaceEdgeLength = 0.0;
  if (m_SurfaceTargetNumberOfFaces == 0)
  {
    m_EffectiveSurfaceEdgeLength =
      m_SurfaceEdgeLength > 0.0
        ? m_SurfaceEdgeLength
        : std::max({ 1.2 * voxel, m_BudgetSurfaceEdgeLength, std::min(1.5 * thickness, m_EffectiveSensorSpacing) });
  }
}

template <typename TSegmentation, typename TIntensityImage>
double
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::MeanFaceEdgeLength(const ModelType & model)
{
  const auto & masses = model.GetMasses();
  double       sum = 0.0;
  for (const auto & face : model.GetFaces())
  {
    sum += masses[face.a].position.EuclideanDistanceTo(masses[face.b].position) +
           masses[face.b].position.EuclideanDistanceTo(masses[face.c].position) +
           masses[face.c].position.EuclideanDistanceTo(masses[face.a].position);
  }
  return model.GetNumberOfFaces() > 0 ? sum / (3.0 * static_cast<double>(model.GetNumberOfFaces())) : 0.0;
}

template <typename TSegmentation, typename TIntensityImage>
void
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::EstimateSegmentationCost(const ModelType &      model,
                                                                                         const LabelImageType * regions)
{
  // Reference costs of the segmentation (SMSMRegistrationFilter with the defaults) on a two-core machine: per
  // mass and iteration, at the default cap of 1000 iterations; per mass (sensors, profiles, springs, the deformed
  // model and its voxelisation), and per voxel of an image of the sample's size (the image, its features and the
  // output).
  constexpr double secondsPerMassIteration = 1.2e-6;
  constexpr double iterations = 1000.0;
  constexpr double bytesPerMass = 3.6e3;
  constexpr double bytesPerVoxel = 40.0;
  const double     masses = static_cast<double>(model.GetNumberOfMasses());
  m_EstimatedSegmentationSeconds = secondsPerMassIteration * iterations * masses;
  m_EstimatedSegmentationBytes =
    bytesPerMass * masses +
    bytesPerVoxel * static_cast<double>(regions->GetLargestPossibleRegion().GetNumberOfPixels());
  if (m_EstimatedSegmentationSeconds > 60.0)
  {
    itkWarningMacro("The model has " << model.GetNumberOfMasses() << " masses: segmenting an image with it may take "
                                     << std::lround(m_EstimatedSegmentationSeconds) << " s and "
                                     << std::lround(m_EstimatedSegmentationBytes / 1e6)
                                     << " MB. For a faster model give a longer surface edge (surface_edge), "
                                        "fewer surface_faces or a larger sensor_spacing.");
  }
}

template <typename TSegmentation, typename TIntensityImage>
bool
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::NeedsFinerSurface(const ModelType & surface) const
{
  if (m_Fidelity < 0.95)
  {
    return true;
  }
  // A surface that had to be simplified with an error bound (its plain simplification crossed the object's own
  // wall: walls closer than the edges) is as coarse as the bound lets it be, which the fidelity does not see but
  // the segmentation does: such an automatic edge is too long for the object, and is shortened too, as long as
  // the finer surface (about twice the faces) stays within the face budget.
  const auto & parameters = surface.GetGroup(0).parameters;
  const auto   bound = parameters.find("simplification-error-bound");
  const bool   withinBudget = m_SurfaceFaceBudget == 0 || 2 * surface.GetNumberOfFaces() <= m_SurfaceFaceBudget;
  return bound != parameters.end() && std::stod(bound->second) > 0.0 && withinBudget;
}

template <typename TSegmentation, typename TIntensityImage>
double
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::MeasureFidelity(const ModelType &      model,
                                                                                const LabelImageType * regions) const
{
  const auto  box = model.ComputeBoundingBox();
  SMSMVector3 lower = m_ObjectLower;
  SMSMVector3 upper = m_ObjectUpper;
  for (unsigned int a = 0; a < 3; ++a)
  {
    lower[a] = std::min(lower[a], box.first[a]);
    upper[a] = std::max(upper[a], box.second[a]);
  }
  const auto & spacing = regions->GetSpacing();
  const double margin = 2.0 * std::max({ spacing[0], spacing[1], spacing[2] });
  return SMSMModelFidelity(model,
                           SMSMExtractImageBlock(regions, lower, upper, margin),
                           RegionMarkingFilter<SegmentationType, LabelImageType>::ObjectLabel);
}

template <typename TSegmentation, typename TIntensityImage>
void
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::LearnAppearance(ModelType &                model,
                                                                                const IntensityImageType * intensity,
                                                                                const LabelImageType * regions) const
{
  const auto &      spacing = intensity->GetSpacing();
  const double      voxel = std::cbrt(spacing[0] * spacing[1] * spacing[2]);
  const auto        box = model.ComputeBoundingBox();
  const double      margin = SMSMAppearanceMargin(SMSMAppearanceParameters{}, voxel);
  const SMSMVector3 lower{ box.first[0], box.first[1], box.first[2] };
  const SMSMVector3 upper{ box.second[0], box.second[1], box.second[2] };
  SMSMLearnSensorAppearance(model,
                            SMSMExtractImageBlock(intensity, lower, upper, margin),
                            SMSMExtractImageBlock(regions, lower, upper, margin),
                            SMSMAppearanceParameters{},
                            this->GetMultiThreader());
}

template <typename TSegmentation, typename TIntensityImage>
void
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::RecordParameters(ModelType * model) const
{
  auto text = [](double v) {
    std::ostringstream out;
    out.precision(17);
    out << v;
    return out.str();
  };
  model->SetGenerationParameter("generator.preset", m_Preset);
  model->SetGenerationParameter("generator.input_object_label", text(m_InputObjectLabel));
  model->SetGenerationParameter("generator.inner_region", ToString(m_InnerRegionMethod));
  model->SetGenerationParameter("generator.minimum_component_volume_mm3", text(m_MinimumComponentVolume));
  model->SetGenerationParameter("generator.sensor_spacing_mm", text(m_SensorSpacing));
  model->SetGenerationParameter("generator.inner_sensor_spacing_mm", text(m_InnerSensorSpacing));
  model->SetGenerationParameter("generator.object_intensity", text(m_ObjectIntensity));
  model->SetGenerationParameter("generator.inner_intensity", text(m_InnerIntensity));
  model->SetGenerationParameter("generator.intensity_tolerance", text(m_IntensityTolerance));
  model->SetGenerationParameter("generator.surface", m_GenerateSurface ? "on" : "off");
  model->SetGenerationParameter("generator.surface_target_faces", std::to_string(m_SurfaceTargetNumberOfFaces));
  model->SetGenerationParameter("generator.surface_edge_length_mm", text(m_SurfaceEdgeLength));
  model->SetGenerationParameter("generator.surface_maximum_edge_length_mm", text(m_SurfaceMaximumEdgeLength));
  model->SetGenerationParameter("generator.surface_polarity", std::to_string(m_SurfacePolarity));
  model->SetGenerationParameter("generator.prune_factor", text(m_PruneFactor));
  model->SetGenerationParameter("generator.torsion_frame", ToString(m_TorsionFrame));
  model->SetGenerationParameter("generator.learn_appearance", m_LearnAppearance ? "on" : "off");
  model->SetGenerationParameter("generator.placement_image", m_StorePlacementImage ? "on" : "off");
  model->SetGenerationParameter("generator.object_thickness_mm", text(m_ObjectThickness));
  model->SetGenerationParameter("generator.effective_sensor_spacing_mm", text(m_EffectiveSensorSpacing));
  model->SetGenerationParameter("generator.effective_surface_edge_length_mm", text(m_EffectiveSurfaceEdgeLength));
  model->SetGenerationParameter("generator.surface_face_budget", std::to_string(m_SurfaceFaceBudget));
  model->SetGenerationParameter("generator.surface_mean_edge_length_mm", text(m_SurfaceMeanEdgeLength));
  model->SetGenerationParameter("generator.estimated_segmentation_seconds", text(m_EstimatedSegmentationSeconds));
  model->SetGenerationParameter("generator.estimated_segmentation_mb", text(m_EstimatedSegmentationBytes / 1e6));
  if (m_GenerateSurface)
  {
    model->SetGenerationParameter("generator.fidelity_dice", text(m_Fidelity));
  }
  const SegmentationType * segmentation = this->GetSegmentation();
  std::ostringstream       grid;
  grid << segmentation->GetLargestPossibleRegion().GetSize() << " voxels, spacing " << segmentation->GetSpacing();
  model->SetGenerationParameter("generator.sample_grid", grid.str());
}

template <typename TSegmentation, typename TIntensityImage>
void
StableMassSpringModelGenerator<TSegmentation, TIntensityImage>::PrintSelf(std::ostream & os, Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "Preset: " << m_Preset << std::endl;
  os << indent << "CurrentStep: " << this->GetCurrentStep() << std::endl;
  os << indent << "InputObjectLabel: " << m_InputObjectLabel << std::endl;
  os << indent << "InnerRegionMethod: " << m_InnerRegionMethod << std::endl;
  os << indent << "MinimumComponentVolume: " << m_MinimumComponentVolume << std::endl;
  os << indent << "SensorSpacing: " << m_SensorSpacing << std::endl;
  os << indent << "InnerSensorSpacing: " << m_InnerSensorSpacing << std::endl;
  os << indent << "ObjectIntensity: " << m_ObjectIntensity << std::endl;
  os << indent << "InnerIntensity: " << m_InnerIntensity << std::endl;
  os << indent << "IntensityTolerance: " << m_IntensityTolerance << std::endl;
  os << indent << "GenerateSurface: " << m_GenerateSurface << std::endl;
  os << indent << "SurfaceTargetNumberOfFaces: " << m_SurfaceTargetNumberOfFaces << std::endl;
  os << indent << "SurfaceEdgeLength: " << m_SurfaceEdgeLength << std::endl;
  os << indent << "SurfaceMaximumEdgeLength: " << m_SurfaceMaximumEdgeLength << std::endl;
  os << indent << "SurfacePolarity: " << m_SurfacePolarity << std::endl;
  os << indent << "PruneFactor: " << m_PruneFactor << std::endl;
  os << indent << "TorsionFrame: " << m_TorsionFrame << std::endl;
  os << indent << "LearnAppearance: " << m_LearnAppearance << std::endl;
  os << indent << "StorePlacementImage: " << m_StorePlacementImage << std::endl;
  os << indent << "EffectiveSensorSpacing: " << m_EffectiveSensorSpacing << std::endl;
  os << indent << "EffectiveSurfaceEdgeLength: " << m_EffectiveSurfaceEdgeLength << std::endl;
  os << indent << "ObjectThickness: " << m_ObjectThickness << std::endl;
  os << indent << "Fidelity: " << m_Fidelity << std::endl;
  os << indent << "SurfaceFaceBudget: " << m_SurfaceFaceBudget << std::endl;
  os << indent << "SurfaceMeanEdgeLength: " << m_SurfaceMeanEdgeLength << std::endl;
  os << indent << "EstimatedSegmentationSeconds: " << m_EstimatedSegmentationSeconds << std::endl;
  os << indent << "EstimatedSegmentationBytes: " << m_EstimatedSegmentationBytes << std::endl;
  os << indent << "ObjectGroupName: " << m_ObjectGroupName << std::endl;
  os << indent << "InnerGroupName: " << m_InnerGroupName << std::endl;
  os << indent << "Regions: " << m_Regions.GetPointer() << std::endl;
}

} // end namespace itk

#endif
