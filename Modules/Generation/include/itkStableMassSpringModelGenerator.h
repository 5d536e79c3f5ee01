/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkStableMassSpringModelGenerator_h
#define itkStableMassSpringModelGenerator_h

#include "itkImage.h"
#include "itkProcessObject.h"
#include "detail/itkSMSMImageBlock.h"
#include "itkRegionMarkingFilter.h"
#include "itkStableMassSpringModel.h"

#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace itk
{

/** \class StableMassSpringModelGenerator
 * \brief Builds a complete Stable Mass-Spring Model from one sample segmentation (and optionally the sample
 * intensity image): the whole generation pipeline of the paper behind a few user-level parameters.
 *
 * Steps (each a filter of this module, usable on its own):
 * -# RegionMarkingFilter: the object region (label 1) and, optionally, an inner region (label 2) by filling
 *    holes or by the convex hull minus the object; small components removed.
 * -# per region, SensorCentroidThinningFilter then DelaunaySpringFilter: a volumetric submodel with
 *    evenly spread intensity sensors and local springs;
 * -# SurfaceSensorMeshFilter on the object's boundary: a surface submodel of contour sensors, faces and
 *    edge springs (unless GenerateSurface is off);
 * -# ModelAssemblyFilter: the submodels linked into one model with its rest shape anchored.
 *
 * The steps run one after the other, each parallel inside itself on the generator's NumberOfWorkUnits; the
 * model is the same for any number of threads, byte for byte. The generator's progress is the weighted sum of
 * the steps' progress (itk::ProgressAccumulator), and GetStepTimes() lists every step's time.
 *
 * The main knob is the abstraction level: SensorSpacing (mm, the centroid neighbourhood radius of the
 * volumetric groups) and SurfaceTargetNumberOfFaces or SurfaceEdgeLength (mm) for the surface. By default both
 * follow the object: with T its thickness (SMSMObjectThickness: about 2 V / A, the thickness of a plate, two
 * thirds of a ball's radius) and v the voxel size (geometric mean spacing), the sensor spacing is 2 T clamped to
 * [2 v, 8 mm] and the surface edge 1.5 T clamped to [E, the sensor spacing], with E the larger of 1.2 v and the
 * edge at which the surface would have SurfaceFaceBudget faces (so a large thin object, a skull or a pelvis, gets a
 * model that segments in seconds). The generator then measures the rest surface's fidelity (SMSMModelFidelity:
 * Dice of the voxelised rest surface against the object); while it is below 0.95, or the surface had to be simplified
 * with an error bound because its plain simplification crossed the object's own wall (walls closer than the edges)
 * and twice its faces stay within SurfaceFaceBudget, and the edge is automatic and above E, the surface is made again
 * with edges 0.7 times as long (not below E), at most 3 times. GetFidelity() gives the final value, which is also
 * stored in the model (generator.fidelity_dice), and a warning says when it stays below 0.95. Explicit values always
 * win. Presets give the paper's two cases: ApplyPreset("ventricle") (wall and blood pool volumetric, wall surface:
 * inner region by convex hull; "white wall, black interior") and ApplyPreset("cartilage") (one volumetric group and its
 * surface). All parameters used are stored in the model (and so in the model file).
 *
 * Target intensities: given per group (SetObjectIntensity / SetInnerIntensity; a NaN means "not given"), or
 * sampled from the intensity image at each sensor. Without an image and without given intensities, the
 * object targets 1 and the inner region 0 (the values of a binary image), and a warning says so.
 *
 * Abort: AbortGenerateDataOn() (e.g. from an observer of the ProgressEvent) is passed on to the step running,
 * which stops at its next check; the generator also checks between steps. Update() then throws
 * itk::ProcessAborted, and neither the model nor GetRegions() is left.
 *
 * \par References
 * Dornheim J., Seim H., Preim B., Hertel I., Strauss G.: "Automatic Generation of Dynamic 3D Models for
 * Medical Segmentation Tasks", Proc. SPIE Medical Imaging 2006.
 *
 * \ingroup StableMassSpringModels
 */
template <typename TSegmentation, typename TIntensityImage = Image<float, 3>>
class ITK_TEMPLATE_EXPORT StableMassSpringModelGenerator : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(StableMassSpringModelGenerator);

  using Self = StableMassSpringModelGenerator;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(StableMassSpringModelGenerator, ProcessObject);

  static constexpr unsigned int ImageDimension = TSegmentation::ImageDimension;
  static_assert(ImageDimension == 3, "StableMassSpringModelGenerator works on 3D images");

  using SegmentationType = TSegmentation;
  using IntensityImageType = TIntensityImage;
  using LabelImageType = Image<unsigned char, 3>;
  using ModelType = StableMassSpringModel;
  using InnerRegionEnum = RegionMarkingFilterEnums::InnerRegion;
  using TorsionFrame = ModelType::TorsionFrame;
  using StepTimes = std::vector<std::pair<std::string, double>>;

  /** The sample segmentation (binary or label image). */
  itkSetInputMacro(Segmentation, SegmentationType);
  itkGetInputMacro(Segmentation, SegmentationType);
  void
  SetInput(const SegmentationType * segmentation)
  {
    this->SetSegmentation(segmentation);
  }

  /** The optional sample intensity image (same grid as the segmentation). */
  itkSetInputMacro(IntensityImage, IntensityImageType);
  itkGetInputMacro(IntensityImage, IntensityImageType);

  ModelType *
  GetOutput();

  /** The region label image made by the first step (available after Update()). */
  itkGetConstObjectMacro(Regions, LabelImageType);

  /** Sets the parameters of a named case: "ventricle" or "cartilage" (see the class description). Throws for
   * another name. */
  void
  ApplyPreset(const std::string & name);

  /** Which input value is the object (0: the segmentation must be binary). */
  itkSetMacro(InputObjectLabel, double);
  itkGetConstMacro(InputObjectLabel, double);

  /** How the inner region is marked: none (default), fill holes, or convex hull minus object. */
  itkSetEnumMacro(InnerRegionMethod, InnerRegionEnum);
  itkGetEnumMacro(InnerRegionMethod, InnerRegionEnum);

  /** Connected components smaller than this (mm^3) are removed from every region (default 10). */
  itkSetClampMacro(MinimumComponentVolume, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(MinimumComponentVolume, double);

  /** Abstraction level of the volumetric groups: the centroid neighbourhood radius (mm; 0, the default: from the
   * object's thickness and the voxel size). */
  itkSetClampMacro(SensorSpacing, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(SensorSpacing, double);

  /** Neighbourhood radius of the inner group (mm; 0 = same as SensorSpacing). */
  itkSetClampMacro(InnerSensorSpacing, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(InnerSensorSpacing, double);

  /** Given target intensities (NaN = sample them from the intensity image). */
  itkSetMacro(ObjectIntensity, double);
  itkGetConstMacro(ObjectIntensity, double);
  itkSetMacro(InnerIntensity, double);
  itkGetConstMacro(InnerIntensity, double);

  /** Tolerance of the intensity sensors (0 = automatic, from the spread of the region's intensities). */
  itkSetClampMacro(IntensityTolerance, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(IntensityTolerance, double);

  /** Build the surface submodel of the object (default on). */
  itkSetMacro(GenerateSurface, bool);
  itkGetConstMacro(GenerateSurface, bool);
  itkBooleanMacro(GenerateSurface);

  /** Surface abstraction: a face count (0 = use SurfaceEdgeLength) or a target edge length (mm; 0 = from the
   * object, refined until the rest surface's fidelity reaches 0.95). */
  itkSetMacro(SurfaceTargetNumberOfFaces, SizeValueType);
  itkGetConstMacro(SurfaceTargetNumberOfFaces, SizeValueType);
  itkSetClampMacro(SurfaceEdgeLength, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(SurfaceEdgeLength, double);

  /** Largest surface edge after splitting (mm; 0 = automatic). */
  itkSetClampMacro(SurfaceMaximumEdgeLength, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(SurfaceMaximumEdgeLength, double);

  /** Contour sensor polarity: +1 object brighter than outside, -1 darker, 0 = from the image (default). */
  itkSetClampMacro(SurfacePolarity, int, -1, 1);
  itkGetConstMacro(SurfacePolarity, int);

  /** Delaunay pruning: an edge longer than PruneFactor times the local sensor spacing is pruned (default 1.8). */
  itkSetClampMacro(PruneFactor, double, 1.0, NumericTraits<double>::max());
  itkGetConstMacro(PruneFactor, double);
  /** With a sample image, each sensor learns what it saw there (SMSMLearnSensorAppearance): contour sensors
   * their boundary profiles, intensity sensors local targets (default on). Off: one target per group and one
   * polarity per surface, as in format-version-1 models. */
  itkSetMacro(LearnAppearance, bool);
  itkGetConstMacro(LearnAppearance, bool);
  itkBooleanMacro(LearnAppearance);

  /** Torsion reference frame stored in the model (default: model). */
  /** Store a compact copy of the sample around the object in the model, for automatic placement in new images
   * (see SMSMMakePlacementImage and SMSMAutomaticPlacement; on by default). Without an intensity image the copy
   * holds the smoothed object mask. */
  itkSetMacro(StorePlacementImage, bool);
  itkGetConstMacro(StorePlacementImage, bool);
  itkBooleanMacro(StorePlacementImage);

  itkSetEnumMacro(TorsionFrame, TorsionFrame);
  itkGetEnumMacro(TorsionFrame, TorsionFrame);

  /** Names of the object and inner groups (the surface group is named ObjectGroupName + "-surface"). */
  itkSetStringMacro(ObjectGroupName);
  itkGetStringMacro(ObjectGroupName);
  itkSetStringMacro(InnerGroupName);
  itkGetStringMacro(InnerGroupName);

  /** Wall-clock seconds of each step of the last Update(). */
  /** After Update(): the sensor spacing and surface edge length used (mm; the edge is 0 when a face count was
   * given), the object's thickness (mm) and the fidelity of the rest surface (Dice against the object; 0 without
   * a surface). */
  itkGetConstMacro(EffectiveSensorSpacing, double);
  itkGetConstMacro(EffectiveSurfaceEdgeLength, double);
  itkGetConstMacro(ObjectThickness, double);
  itkGetConstMacro(Fidelity, double);

  /** After Update(): the mean edge length of the surface made (mm; 0 without a surface), which is what the surface's
   * detail really is (the simplification keeps more detail than the target edge where it must), and the estimated
   * cost of segmenting an image like the sample with the model: seconds on a two-core machine at the default
   * iteration cap, and peak memory in bytes (see SurfaceFaceBudget). */
  itkGetConstMacro(SurfaceMeanEdgeLength, double);
  itkGetConstMacro(EstimatedSegmentationSeconds, double);
  itkGetConstMacro(EstimatedSegmentationBytes, double);

  /** The largest number of surface faces the automatic surface edge may lead to: the automatic edge, and the
   * refinement for fidelity, never go below sqrt(1.15 A / (sqrt(3)/4 B)) for a surface of area A (estimated as
   * 2 V / T from the object's volume and thickness) and this budget B. Default 40000 faces, about 20000 masses: a
   * few seconds of segmentation. 0: no budget. Explicit SurfaceEdgeLength or SurfaceTargetNumberOfFaces win. */
  itkSetMacro(SurfaceFaceBudget, SizeValueType);
  itkGetConstMacro(SurfaceFaceBudget, SizeValueType);

  const StepTimes &
  GetStepTimes() const
  {
    return m_StepTimes;
  }

  /** The step running now, by the names of GetStepTimes() ("region marking", "sensor thinning (object)", ...,
   * "placement image"); empty before and after Update(). For progress observers, which may run on the steps'
   * threads. */
  std::string
  GetCurrentStep() const
  {
    const std::lock_guard<std::mutex> lock(m_CurrentStepMutex);
    return m_CurrentStep;
  }

protected:
  StableMassSpringModelGenerator();
  ~StableMassSpringModelGenerator() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;
  void
  GenerateData() override;
  using Superclass::MakeOutput;
  DataObjectPointer MakeOutput(DataObjectPointerArraySizeType) override;

private:
  /** Throws when the intensity image is not on the segmentation's grid. */
  void
  VerifyIntensityGrid() const;
  void
  RecordParameters(ModelType * model) const;
  void
  LearnAppearance(ModelType & model, const IntensityImageType * intensity, const LabelImageType * regions) const;
  /** Sets the object's box, its thickness and the effective sensor spacing and surface edge length. */
  void
  ChooseDetail(const LabelImageType * regions, const typename LabelImageType::RegionType & objectRegion);
  /** The fidelity of a model's rest surface to the object of regions. */
  double
  MeasureFidelity(const ModelType & model, const LabelImageType * regions) const;

  /** Whether an automatic surface edge should be shortened: the fidelity (m_Fidelity) is below 0.95, or the surface
   * needed an error-bounded simplification and a finer one stays within the face budget. */
  bool
  NeedsFinerSurface(const ModelType & surface) const;
  /** Sets the estimated segmentation time and memory of the model and warns when it will be slow. */
  void
  EstimateSegmentationCost(const ModelType & model, const LabelImageType * regions);
  /** The mean length of the faces' edges (each face's three edges; 0 without faces). */
  static double
  MeanFaceEdgeLength(const ModelType & model);

  double                           m_InputObjectLabel{ 0.0 };
  InnerRegionEnum                  m_InnerRegionMethod{ InnerRegionEnum::None };
  double                           m_MinimumComponentVolume{ 10.0 };
  double                           m_SensorSpacing{ 0.0 };
  double                           m_InnerSensorSpacing{ 0.0 };
  double                           m_ObjectIntensity{ NumericTraits<double>::quiet_NaN() };
  double                           m_InnerIntensity{ NumericTraits<double>::quiet_NaN() };
  double                           m_IntensityTolerance{ 0.0 };
  bool                             m_GenerateSurface{ true };
  SizeValueType                    m_SurfaceTargetNumberOfFaces{ 0 };
  double                           m_SurfaceEdgeLength{ 0.0 };
  double                           m_SurfaceMaximumEdgeLength{ 0.0 };
  int                              m_SurfacePolarity{ 0 };
  double                           m_PruneFactor{ 1.8 };
  TorsionFrame                     m_TorsionFrame{ TorsionFrame::Model };
  bool                             m_LearnAppearance{ true };
  bool                             m_StorePlacementImage{ true };
  double                           m_EffectiveSensorSpacing{ 0.0 };
  double                           m_EffectiveSurfaceEdgeLength{ 0.0 };
  double                           m_ObjectThickness{ 0.0 };
  double                           m_Fidelity{ 0.0 };
  SizeValueType                    m_SurfaceFaceBudget{ 40000 };
  double                           m_BudgetSurfaceEdgeLength{ 0.0 };
  double                           m_SurfaceMeanEdgeLength{ 0.0 };
  double                           m_EstimatedSegmentationSeconds{ 0.0 };
  double                           m_EstimatedSegmentationBytes{ 0.0 };
  SMSMVector3                      m_ObjectLower{ 0, 0, 0 };
  SMSMVector3                      m_ObjectUpper{ 0, 0, 0 };
  std::string                      m_ObjectGroupName{ "object" };
  std::string                      m_InnerGroupName{ "inner" };
  std::string                      m_Preset{ "none" };
  StepTimes                        m_StepTimes;
  typename LabelImageType::Pointer m_Regions;
  mutable std::mutex               m_CurrentStepMutex;
  std::string                      m_CurrentStep;

  void
  SetCurrentStep(const std::string & step)
  {
    const std::lock_guard<std::mutex> lock(m_CurrentStepMutex);
    m_CurrentStep = step;
  }
};

} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkStableMassSpringModelGenerator.hxx"
#endif

#endif
