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
#include "itkModelAssemblyFilter.h"
#include "itkSMSMAbort.h"
#include "itkSMSMStepRunner.h"
#include "itkSensorCentroidThinningFilter.h"
#include "itkSurfaceSensorMeshFilter.h"

#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>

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
    // The paper's model had 124 faces; a few more keep the thin wall's inner and outer surfaces apart.
    m_SurfaceTargetNumberOfFaces = 300;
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
  m_Regions = nullptr;
  const auto total = Clock::now();
  auto       timed = [this](const std::string & step, auto && run) {
    const auto start = Clock::now();
    run();
    m_StepTimes.emplace_back(step, std::chrono::duration<double>(Clock::now() - start).count());
  };

  const SegmentationType *   segmentation = this->GetSegmentation();
  const IntensityImageType * intensity = this->GetIntensityImage();
  if (intensity != nullptr)
  {
    const auto & a = segmentation->GetLargestPossibleRegion();
    const auto & b = intensity->GetLargestPossibleRegion();
    const double tolerance = 1e-4 * segmentation->GetSpacing()[0];
    bool         same = a == b;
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

  // Progress and abort of the steps (on this thread only, also for steps that run on other threads): an
  // observer of this generator's progress may set its AbortGenerateData; the runner passes the request on to
  // every step running, which stops at its next check (itk::ProcessAborted). Between steps the generator
  // checks its own flag. Either way Update() throws and no output is left.
  SMSMStepRunner runner(this);
  // A step that runs alone uses this generator's number of work units; the steps that run at the same time
  // share its threads (SetNumberOfWorkUnits(1): one thread throughout).
  const unsigned int workUnits = std::max(1u, this->GetNumberOfWorkUnits());
  const auto         addStep = [&runner](ProcessObject * step, float weight, unsigned int stepWorkUnits) {
    step->SetNumberOfWorkUnits(stepWorkUnits);
    runner.Observe(step, weight);
  };
  SMSMUpdateProgressOrAbort(this, 0.0);

  // 1. Region marking.
  using MarkingType = RegionMarkingFilter<SegmentationType, LabelImageType>;
  auto marking = MarkingType::New();
  marking->SetInput(segmentation);
  marking->SetInputObjectLabel(m_InputObjectLabel);
  marking->SetInnerRegionMethod(m_InnerRegionMethod);
  marking->SetMinimumComponentVolume(m_MinimumComponentVolume);
  addStep(marking, 0.15f, workUnits);
  timed("region marking", [&]() { runner.Run({ [&]() { marking->Update(); } }, 1); });
  SMSMThrowIfAborted(this);
  m_Regions = marking->GetOutput();
  m_Regions->DisconnectPipeline();

  const bool innerPresent = marking->GetNumberOfInnerVoxels() > 0;
  if (m_InnerRegionMethod != InnerRegionEnum::None)
  {
    if (!innerPresent)
    {
      itkWarningMacro("No inner region was found by the " << m_InnerRegionMethod
                                                          << " method; the model has no inner group.");
    }
  }

  // 2. Volumetric submodels (per region) and 3. the surface submodel of the object: independent of each other,
  // so they run at the same time when more than one thread is allowed (the models are the same either way).
  // Each step reads its own views of the shared images (no pipeline object is shared between threads).
  const auto regionsView = [this]() {
    auto view = LabelImageType::New();
    view->Graft(m_Regions);
    return view;
  };
  const auto intensityView = [intensity]() {
    typename IntensityImageType::Pointer view;
    if (intensity != nullptr)
    {
      view = IntensityImageType::New();
      view->Graft(intensity);
    }
    return view;
  };
  struct Region
  {
    unsigned char label;
    std::string   name;
    double        spacing;
    double        givenIntensity;
    double        binaryValue;
  };
  std::vector<Region> regions{
    { MarkingType::ObjectLabel, m_ObjectGroupName, m_SensorSpacing, m_ObjectIntensity, 1.0 }
  };
  if (innerPresent)
  {
    regions.push_back({ MarkingType::InnerLabel,
                        m_InnerGroupName,
                        m_InnerSensorSpacing > 0.0 ? m_InnerSensorSpacing : m_SensorSpacing,
                        m_InnerIntensity,
                        0.0 });
  }
  if (intensity == nullptr && (std::isnan(m_ObjectIntensity) || (innerPresent && std::isnan(m_InnerIntensity))))
  {
    itkWarningMacro("No sample intensity image and no given target intensities: the object's sensors target 1 "
                    "and the inner region's 0, the values of a binary image. Give an image or the intensities.");
  }
  // One slot per submodel (regions in order, then the surface) and per step's time, filled by the tasks.
  const std::size_t numberOfSubmodels = regions.size() + (m_GenerateSurface ? 1 : 0);
  // The submodels' steps run on up to as many threads as the generator may use (its work units, at most its
  // threader's threads), and each step gets an equal share of those threads as its own work units: one each
  // on 2 cores. (A step's work units beyond its share would only queue its parallel loops behind the other
  // steps' on ITK's shared thread pool; measured at 256^3, the submodels take 2 to 3 ms less.)
  const unsigned int threads = std::max(1u, std::min(workUnits, this->GetMultiThreader()->GetMaximumNumberOfThreads()));
  const unsigned int concurrentSteps = std::max(1u, std::min(threads, static_cast<unsigned int>(numberOfSubmodels)));
  const unsigned int stepWorkUnits = std::max(1u, std::min(workUnits, threads / concurrentSteps));
  std::vector<typename ModelType::Pointer> submodels(numberOfSubmodels);
  std::vector<StepTimes>                   taskTimes(numberOfSubmodels);
  const auto                               timedInTask = [](StepTimes & times, const std::string & step, auto && run) {
    const auto start = Clock::now();
    run();
    times.emplace_back(step, std::chrono::duration<double>(Clock::now() - start).count());
  };
  // The tasks: every region's thinning, the surface second in line (the object's thinning and the surface
  // usually take the longest), then every region's springs, each after its thinning: a thread that is done
  // with the surface takes the springs of a region whose thinning has ended instead of idling.
  std::vector<std::function<void()>> tasks, springTasks;
  const float                        regionWeight = 0.55f / static_cast<float>(regions.size());
  for (std::size_t r = 0; r < regions.size(); ++r)
  {
    const Region & region = regions[r];
    using ThinningType = SensorCentroidThinningFilter<LabelImageType, IntensityImageType>;
    auto thinning = ThinningType::New();
    thinning->SetRegionImage(regionsView());
    thinning->SetRegionLabel(region.label);
    thinning->SetNeighbourhoodRadius(region.spacing);
    thinning->SetIntensityTolerance(m_IntensityTolerance);
    thinning->SetGroupName(region.name);
    thinning->SetSearchRegion(marking->GetLabelledRegion());
    if (!std::isnan(region.givenIntensity))
    {
      thinning->SetTargetIntensity(region.givenIntensity);
      thinning->UseGivenTargetIntensityOn();
    }
    else if (intensity != nullptr)
    {
      thinning->SetIntensityImage(intensityView());
    }
    else
    {
      thinning->SetTargetIntensity(region.binaryValue);
      thinning->UseGivenTargetIntensityOn();
    }
    addStep(thinning, regionWeight * 0.8f, stepWorkUnits);

    using DelaunayType = DelaunaySpringFilter<LabelImageType>;
    auto delaunay = DelaunayType::New();
    delaunay->SetInput(thinning->GetOutput());
    delaunay->SetRegionImage(regionsView());
    delaunay->SetRegionLabel(region.label);
    delaunay->SetPruneFactor(m_PruneFactor);
    addStep(delaunay, regionWeight * 0.2f, stepWorkUnits);
    tasks.push_back([&, r, thinning]() {
      timedInTask(taskTimes[r], "sensor thinning (" + regions[r].name + ")", [&]() { thinning->Update(); });
    });
    springTasks.push_back([&, r, delaunay]() {
      timedInTask(taskTimes[r], "Delaunay springs (" + regions[r].name + ")", [&]() { delaunay->Update(); });
      submodels[r] = delaunay->GetOutput();
      submodels[r]->DisconnectPipeline();
    });
  }
  if (m_GenerateSurface)
  {
    using SurfaceType = SurfaceSensorMeshFilter<LabelImageType, IntensityImageType>;
    auto surface = SurfaceType::New();
    surface->SetInput(regionsView());
    surface->SetRegionLabel(MarkingType::ObjectLabel);
    surface->SetSearchRegion(marking->GetLabelledRegion());
    if (intensity != nullptr)
    {
      surface->SetIntensityImage(intensityView());
    }
    surface->SetTargetNumberOfFaces(m_SurfaceTargetNumberOfFaces);
    surface->SetTargetEdgeLength(m_SurfaceEdgeLength > 0.0 ? m_SurfaceEdgeLength : m_SensorSpacing);
    surface->SetMaximumEdgeLength(m_SurfaceMaximumEdgeLength);
    surface->SetPolarity(m_SurfacePolarity);
    surface->SetGroupName(m_ObjectGroupName + "-surface");
    addStep(surface, 0.25f, stepWorkUnits);
    const std::size_t slot = regions.size();
    tasks.insert(tasks.begin() + 1, [&, slot, surface]() {
      timedInTask(taskTimes[slot], "surface mesh", [&]() { surface->Update(); });
      submodels[slot] = surface->GetOutput();
      submodels[slot]->DisconnectPipeline();
    });
  }
  std::vector<std::size_t> prerequisites(tasks.size(), SMSMStepRunner::NoPrerequisite);
  for (std::size_t r = 0; r < regions.size(); ++r)
  {
    prerequisites.push_back(r == 0 || !m_GenerateSurface ? r : r + 1); // the thinning's place in the tasks
    tasks.push_back(springTasks[r]);
  }
  const auto concurrentStart = Clock::now();
  runner.Run(tasks, concurrentSteps, prerequisites);
  SMSMThrowIfAborted(this);
  for (const StepTimes & times : taskTimes)
  {
    m_StepTimes.insert(m_StepTimes.end(), times.begin(), times.end());
  }
  m_StepTimes.emplace_back("submodels (wall clock; the steps above overlap)",
                           std::chrono::duration<double>(Clock::now() - concurrentStart).count());

  // 4. Assembly.
  auto assembly = ModelAssemblyFilter::New();
  for (const auto & submodel : submodels)
  {
    assembly->AddInput(submodel);
  }
  assembly->SetTorsionFrame(m_TorsionFrame);
  addStep(assembly, 0.05f, workUnits);
  timed("assembly", [&]() { runner.Run({ [&]() { assembly->Update(); } }, 1); });
  SMSMThrowIfAborted(this);

  ModelType * output = this->GetOutput();
  output->Graft(assembly->GetOutput());
  this->RecordParameters(output);
  m_StepTimes.emplace_back("total", std::chrono::duration<double>(Clock::now() - total).count());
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
  os << indent << "ObjectGroupName: " << m_ObjectGroupName << std::endl;
  os << indent << "InnerGroupName: " << m_InnerGroupName << std::endl;
  os << indent << "Regions: " << m_Regions.GetPointer() << std::endl;
}

} // end namespace itk

#endif
