/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMRegistrationFilter_h
#define itkSMSMRegistrationFilter_h

#include "itkImage.h"
#include "itkProcessObject.h"
#include "detail/itkSMSMDynamicsEngine.h"
#include "itkStableMassSpringModel.h"
#include "itkSMSMAutomaticPlacement.h"
#include "itkSMSMSegmentationQuality.h"
#include "itkTransform.h"

#include <map>
#include <string>
#include <vector>

namespace itk
{

/** \class SMSMRegistrationFilter
 * \brief Segments an image by letting a Stable Mass-Spring Model adapt to it: the model is placed in the
 * image, its sensors turn image features into forces, springs and torsion keep its shape, and the
 * deformed model's surface is voxelised into a binary segmentation on the image's grid.
 *
 * Inputs: the model (primary, "Model") and the image ("Image"). Outputs: 0, the deformed model
 * (GetOutputModel(), with the input's springs, rest lengths, rest directions and faces; only the mass
 * positions change), and 1, the binary segmentation (GetSegmentation(): 1 inside the model's surface, 0
 * outside) on the input image's grid.
 *
 * \par Placement
 * The model's mass positions are where it starts, in model coordinates (for an Anchor()ed model they are
 * also its rest shape; otherwise the rest shape is the one its springs describe). The optional
 * initial transform maps MODEL points to IMAGE (world) points: mass i starts at T(X_i). Optional landmark
 * pairs (model points, image points; at least 4 pairs, not collinear) are applied after the transform: a
 * similarity (rotation, isotropic scale, translation; Umeyama, no reflections) is fitted from the
 * (transformed) model landmarks to the image landmarks, and a thin-plate spline interpolating the
 * residuals at the landmarks corrects every mass elastically, so every model landmark lands exactly on
 * its image landmark. Without either, the model is used where it is (identity), or, with AutomaticPlacementOn(),
 * where SMSMFindAutomaticPlacement finds it from the model's placement image.
 *
 * \par Adaptation
 * The forces are those of SMSMDynamicsEngine (springs, torsion in the world, model or mass frame,
 * damping, intensity sensors, active contour sensors), integrated with semi-implicit Euler and a step
 * cap. The image features (Gaussian-smoothed intensity and its gradient, sigma = GradientSigma mm) are
 * computed once, on the part of the image the model can reach: its bounding box after placement plus a
 * margin (FeatureMargin, automatic by default), intersected with the image; a model partly or fully
 * outside the image is fine (sensors see nothing outside). The adaptation stops when, for
 * ConvergenceSteps consecutive steps, no mass moved more than ConvergenceTolerance mm (nor is further than
 * that from the equilibrium of its forces: net force over the stiffness acting on it), or when, over
 * ConvergenceWindow steps, no mass moved by more than a tenth of the smallest voxel spacing in all (the result no
 * longer changes at the voxel scale; on coarse level l both tolerances are 2^l times larger), or after
 * MaximumNumberOfIterations steps (0: place and voxelise only; GetStatus() then says "placed only"). Every result
 * carries a quality score (GetQuality(), SMSMSegmentationQuality) and a per-mass quality in the output model.
 *
 * \par Defaults (physical units: mm, image intensity units)
 * Weights: springs 20, torsion 25, intensity sensors 6, torsion constant 1 (as reported by Dornheim et al.
 * for neck lymph nodes in CT). Departures from the reported values, chosen on synthetic mm-scale images
 * (ventricle and cartilage phantoms, balls) and the reasons:
 * - size-invariant rest lengths (the later SMSM variant) instead of absolute ones: the method segments
 *   other patients than the sample, and they differ in size (a ventricle 10% larger: Dice 0.77 with
 *   absolute lengths, 0.93 size invariant). SizeInvariantOff() restores the original behaviour;
 * - contour (gradient) sensors 30 instead of 9: with 9 the springs hold the surface 0.5-1 mm short of the
 *   edges;
 * - time step 0.05 instead of 0.02 and convergence 0.005 mm instead of 0.01 mm during 5 consecutive
 *   steps (with 0.02 / 0.01 the adaptation stops while still creeping); damping 4 (implicit; iterations
 *   to convergence on the phantoms: 6 -> 416 / 362 / 200, 4 -> 322 / 314 / 154, 2 -> 184 / 806 / 126 for
 *   the demo ventricle, the test ventricle and the cartilage: lighter damping lets occasional jumps of a
 *   contour sensor's edge ring longer); at most 1000 iterations; step cap half the smallest voxel spacing;
 * - gradient sigma one voxel (the geometric mean of the spacings) instead of a fixed value in mm;
 * - intensity sensor radius 2 mm; contour search distance 6 mm with a mild preference for near edges
 *   (penalty 0.25); alignment exponent 8 and an automatic contour threshold of 20% of the 99th percentile
 *   of the gradient magnitude in the feature block, so contour sensors only accept edges within about
 *   35 degrees of their normal (more lenient settings let the sides of a dark gap pull the surface in).
 * These suit structures 2-10 mm thick on 0.5-2 mm grids. Sensor forces are displacements in mm (to the
 * weighted centroid, to the best edge), torsion forces are arc lengths in mm, so the weights are
 * comparable. The deformed surface is voxelised after two rounds of curved subdivision
 * (SurfaceRefinementLevels).
 *
 * \par Events
 * An IterationEvent after every step (GetCurrentIteration(), GetLastMaximumDisplacement() and the
 * energies per force kind are then current), ProgressEvents, and at the end GetNumberOfIterationsRun(),
 * GetConverged() and GetElapsedSeconds(). Warnings (iteration cap hit, step cap limiting many masses,
 * model outside the image, no sensor response) go to itkWarningMacro and GetWarnings(). An observer may
 * call AbortGenerateDataOn() at any IterationEvent or ProgressEvent: the adaptation stops after that step,
 * both outputs are released and Update() throws itk::ProcessAborted. The automatic placement fires ProgressEvents
 * (at most every 10 ms, at its current progress) while it runs, and an abort there stops it within one optimizer
 * iteration or one search position.
 *
 * Results are bit-identical for any number of threads.
 *
 * \par References
 * Dornheim L., Toennies K.D., Dornheim J.: "Stable Dynamic 3D Shape Models", ICIP 2005. Dornheim J.,
 * Seim H., Preim B., Hertel I., Strauss G.: "Automatic Generation of Dynamic 3D Models for Medical
 * Segmentation Tasks", SPIE Medical Imaging 2006. Dornheim J., Dornheim L., Preim B., Hertel I.,
 * Strauss G.: "Generation and Initialization of Stable 3D Mass-Spring Models for the Segmentation of the
 * Thyroid Cartilage", DAGM 2005.
 *
 * \ingroup StableMassSpringModels
 */
template <typename TImage, typename TSegmentation = Image<unsigned char, 3>>
class ITK_TEMPLATE_EXPORT SMSMRegistrationFilter : public ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SMSMRegistrationFilter);

  using Self = SMSMRegistrationFilter;
  using Superclass = ProcessObject;
  using Pointer = SmartPointer<Self>;
  using ConstPointer = SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(SMSMRegistrationFilter, ProcessObject);

  static constexpr unsigned int Dimension = 3;
  static_assert(TImage::ImageDimension == 3, "SMSMRegistrationFilter segments 3D images");
  static_assert(TSegmentation::ImageDimension == 3, "The segmentation must be a 3D image");

  using ImageType = TImage;
  using SegmentationType = TSegmentation;
  using ModelType = StableMassSpringModel;
  using PointType = ModelType::PointType;
  using PointListType = std::vector<PointType>;
  using TransformType = Transform<double, 3, 3>;
  using TorsionFrameType = StableMassSpringModelEnums::TorsionFrame;
  using DataObjectPointerArraySizeType = ProcessObject::DataObjectPointerArraySizeType;

  /** The model (primary input) and the image. */
  itkSetInputMacro(Model, ModelType);
  itkGetInputMacro(Model, ModelType);
  itkSetInputMacro(Image, ImageType);
  itkGetInputMacro(Image, ImageType);

  /** Output 0: the deformed model. */
  ModelType *
  GetOutputModel();
  /** Output 1: the binary segmentation on the image's grid. */
  SegmentationType *
  GetSegmentation();

  /** Maps MODEL points to IMAGE (world) points; null: identity. */
  void
  SetInitialTransform(const TransformType * transform);
  const TransformType *
  GetInitialTransform() const
  {
    return m_InitialTransform.GetPointer();
  }

  /** Automatic placement (off by default): when on, and neither an initial transform nor landmarks are given,
   * the model places itself in the image from its placement image before it adapts (SMSMFindAutomaticPlacement:
   * a similarity, or an affine with the options' flag, found by a global search and ImageRegistrationMethodv4).
   * Update() then throws when the model has no placement image (format versions 1 and 2, or generated without
   * one). The transform found, its metric and warnings are in GetAutomaticPlacementResult(); the warnings also
   * go to GetWarnings(). */
  itkSetMacro(AutomaticPlacement, bool);
  itkGetConstMacro(AutomaticPlacement, bool);
  itkBooleanMacro(AutomaticPlacement);
  void
  SetAutomaticPlacementOptions(const SMSMAutomaticPlacementOptions & options)
  {
    m_AutomaticPlacementOptions = options;
    this->Modified();
  }
  const SMSMAutomaticPlacementOptions &
  GetAutomaticPlacementOptions() const
  {
    return m_AutomaticPlacementOptions;
  }
  /** The automatic placement options with an abort poll: each poll fires a ProgressEvent (at most every 10 ms), so
   * an observer can call AbortGenerateDataOn() during a placement as during the adaptation. */
  SMSMAutomaticPlacementOptions
  GetAbortablePlacementOptions();
  /** The automatic placement of the last Update() (its transform is null when none ran). */
  const SMSMAutomaticPlacementResult &
  GetAutomaticPlacementResult() const
  {
    return m_AutomaticPlacementResult;
  }

  /** Landmark pairs: modelPoints[i] (model coordinates) corresponds to imagePoints[i] (image world
   * coordinates). At least 4 pairs, not collinear (checked when the filter runs). Empty lists: none. */
  void
  SetLandmarks(const PointListType & modelPoints, const PointListType & imagePoints);
  void
  ClearLandmarks();
  const PointListType &
  GetModelLandmarks() const
  {
    return m_ModelLandmarks;
  }
  const PointListType &
  GetImageLandmarks() const
  {
    return m_ImageLandmarks;
  }

  /** \name Force weights */
  ///@{
  itkSetClampMacro(SpringWeight, double, 0.0, 1e6);
  itkGetConstMacro(SpringWeight, double);
  itkSetClampMacro(TorsionWeight, double, 0.0, 1e6);
  itkGetConstMacro(TorsionWeight, double);
  itkSetClampMacro(IntensitySensorWeight, double, 0.0, 1e6);
  itkGetConstMacro(IntensitySensorWeight, double);
  itkSetClampMacro(ContourSensorWeight, double, 0.0, 1e6);
  itkGetConstMacro(ContourSensorWeight, double);
  /** Extra weight of the sensors of one group (default 1; 0 switches the group's sensors off). The
   * group must exist in the model when the filter runs. */
  void
  SetGroupWeight(const std::string & groupName, double weight);
  double
  GetGroupWeight(const std::string & groupName) const;
  void
  ClearGroupWeights();
  ///@}

  /** \name Dynamics */
  ///@{
  itkSetClampMacro(Damping, double, 0.0, 1e6);
  itkGetConstMacro(Damping, double);
  itkSetClampMacro(TimeStep, double, 1e-9, 1e6);
  itkGetConstMacro(TimeStep, double);
  /** Torsion frame; by default the model's own (ModelType::GetTorsionFrame()). */
  void
  SetTorsionFrame(TorsionFrameType frame);
  /** The frame set with SetTorsionFrame(), or the model's when none was set (or after
   * UseModelTorsionFrame()); without a model input: Model. */
  TorsionFrameType
  GetTorsionFrame() const;
  void
  UseModelTorsionFrame();
  /** Rest lengths relative to the current model size (size invariance) instead of absolute. */
  itkSetMacro(SizeInvariant, bool);
  itkGetConstMacro(SizeInvariant, bool);
  itkBooleanMacro(SizeInvariant);
  /** Largest displacement of a mass per iteration (mm); 0: half the smallest voxel spacing. */
  itkSetClampMacro(MaximumStepLength, double, 0.0, 1e6);
  itkGetConstMacro(MaximumStepLength, double);
  itkSetClampMacro(ConvergenceTolerance, double, 0.0, 1e6);
  itkGetConstMacro(ConvergenceTolerance, double);
  itkSetClampMacro(ConvergenceSteps, unsigned int, 1, 1000000);
  itkGetConstMacro(ConvergenceSteps, unsigned int);
  /** The adaptation has also converged when, over this many consecutive steps, no mass moved by more than a tenth
   * of the image's smallest voxel spacing, and no mass is that far from the equilibrium of its forces: the result
   * no longer changes at the voxel scale. Default 50. A ConvergenceTolerance of 0 turns both criteria off (the
   * adaptation runs to the iteration cap). */
  itkSetClampMacro(ConvergenceWindow, unsigned int, 1, 1000000);
  itkGetConstMacro(ConvergenceWindow, unsigned int);
  /** 0: place the model and voxelise it, without adaptation. */
  itkSetClampMacro(MaximumNumberOfIterations, unsigned int, 0, 100000000);
  itkGetConstMacro(MaximumNumberOfIterations, unsigned int);
  ///@}

  /** \name Sensors and image features */
  ///@{
  itkSetClampMacro(IntensitySensorRadius, double, 0.0, 1e4);
  itkGetConstMacro(IntensitySensorRadius, double);
  /** How far (mm) contour sensors search along their normal for their edge; negative (the default): automatic,
   * half the placed model's RMS radius, at least two voxels and at most 6 mm (GetEffectiveContourSearchDistance()).
   * The search follows the object's size because an edge farther than about half the object's radius is another
   * structure's: a thin structure a few millimetres from a look-alike neighbour would otherwise slide onto it. */
  itkSetClampMacro(ContourSearchDistance, double, -1.0, 1e4);
  itkGetConstMacro(ContourSearchDistance, double);
  itkGetConstMacro(EffectiveContourSearchDistance, double);
  /** Sigma (mm) of the Gaussian smoothing before intensities and gradients are sampled; 0: none;
   * negative (the default): one voxel, the geometric mean of the image's spacings (GetEffectiveGradientSigma()). A
   * fixed sigma in mm over-smooths fine grids (thin plates on a 0.7 mm grid lost 2 Dice points at 1 mm)
   * and under-smooths coarse, noisy ones. */
  itkSetClampMacro(GradientSigma, double, -1.0, 1e4);
  itkGetConstMacro(GradientSigma, double);
  /** The sigma (mm) the last Update() used. */
  itkGetConstMacro(EffectiveGradientSigma, double);
  /** Minimum contour score |G| a^p (intensity per mm); 0: automatic (20% of the 99th percentile of |G|). */
  itkSetClampMacro(ContourThreshold, double, 0.0, NumericTraits<double>::max());
  itkGetConstMacro(ContourThreshold, double);
  /** Exponent p of the alignment a between the gradient and the normal in the contour score. */
  itkSetClampMacro(ContourExponent, double, 0.0, 64.0);
  itkGetConstMacro(ContourExponent, double);
  /** Preference for near edges: scores are divided by 1 + penalty |s| / L. */
  itkSetClampMacro(ContourDistancePenalty, double, 0.0, 1e6);
  itkGetConstMacro(ContourDistancePenalty, double);
  /** Margin (mm) around the placed model's bounding box in which features are computed; 0: automatic
   * (contour search distance + sensor radius + 3 sigma + a travel allowance of a tenth of the model's
   * bounding-box diagonal plus 2 mm, or less when the step cap times the iterations is less). */
  itkSetClampMacro(FeatureMargin, double, 0.0, 1e6);
  itkGetConstMacro(FeatureMargin, double);
  /** Contour sensors that carry a boundary profile learned from the sample image (models of format version 2
   * generated with a sample image) search for it, coarse to fine; off: they look for edges of their polarity, as
   * the sensors of a model without profiles do. */
  itkSetMacro(UseProfiles, bool);
  itkGetConstMacro(UseProfiles, bool);
  itkBooleanMacro(UseProfiles);
  /** A profile sensor's candidate edge counts only if its correlation with the learned profile reaches this. */
  itkSetClampMacro(ProfileMinimumCorrelation, double, -1.0, 0.99);
  itkGetConstMacro(ProfileMinimumCorrelation, double);
  /** Size-invariant mode: the bounded change of size b. The model's size (RMS radius about its centroid) stays
   * within [1 / (1 + b), 1 + b] of its rest size: a step that leaves that range is scaled back. */
  itkSetClampMacro(MaximumScaleChange, double, 0.0, 10.0);
  itkGetConstMacro(MaximumScaleChange, double);
  /** Size-invariant mode: the prior on scale lambda in [0, 1]; the rest lengths follow s^(1 - lambda) of the
   * model's measured size factor s, so the springs pull gently back towards the sample's size (0: no prior;
   * 1: absolute size). Default 0.2. */
  itkSetClampMacro(ScalePrior, double, 0.0, 1.0);
  itkGetConstMacro(ScalePrior, double);
  /** Rounds of curved subdivision (SMSMRefineSurface) of the deformed surface before it is voxelised:
   * the masses sample the boundary, and flat faces between them would cut inside convex parts by the
   * sagitta of their edges (a few percent of the volume of a thin wall). 0: voxelise the flat faces. */
  itkSetClampMacro(SurfaceRefinementLevels, unsigned int, 0, 4);
  itkGetConstMacro(SurfaceRefinementLevels, unsigned int);
  ///@}

  /** \name Results and state (current during IterationEvents, final after Update()) */
  ///@{
  itkGetConstMacro(CurrentIteration, unsigned int);
  itkGetConstMacro(LastMaximumDisplacement, double);
  itkGetConstMacro(SpringEnergy, double);
  itkGetConstMacro(TorsionEnergy, double);
  itkGetConstMacro(IntensityEnergy, double);
  itkGetConstMacro(ContourEnergy, double);
  itkGetConstMacro(KineticEnergy, double);
  itkGetConstMacro(ActiveContourSensors, SizeValueType);
  itkGetConstMacro(ActiveIntensitySensors, SizeValueType);
  itkGetConstMacro(NumberOfIterationsRun, unsigned int);
  itkGetConstMacro(Converged, bool);
  /** "converged", "not converged", or "placed only" (no iterations: the model was placed and voxelised). */
  itkGetStringMacro(Status);
  /** How far the result can be trusted (see SMSMSegmentationQuality): the score, its parts, and whether to review
   * it. The per-mass quality is also in the output model (StableMassSpringModel::GetMassQuality). */
  const SMSMSegmentationQuality &
  GetQuality() const
  {
    return m_Quality;
  }
  itkGetConstMacro(ElapsedSeconds, double);
  /** Seconds spent computing the image features. */
  itkGetConstMacro(FeatureSeconds, double);
  /** Number of voxels in the feature block. */
  itkGetConstMacro(FeatureVoxels, SizeValueType);
  /** Sum over iterations of the masses whose step was limited by the step cap. */
  itkGetConstMacro(ClampedMassSteps, SizeValueType);
  /** The step cap used (mm). */
  itkGetConstMacro(EffectiveMaximumStepLength, double);
  /** The contour threshold used. */
  itkGetConstMacro(EffectiveContourThreshold, double);
  /** Mass positions after placement, before adaptation. */
  const PointListType &
  GetInitialPositions() const
  {
    return m_InitialPositions;
  }
  /** The model-frame rotation of the last step (rest shape onto current shape). */
  const SMSMMatrix3 &
  GetModelRotation() const
  {
    return m_ModelRotation;
  }
  /** Warnings of the last run, one per line (empty: none). */
  const std::string &
  GetWarnings() const
  {
    return m_Warnings;
  }
  ///@}

protected:
  SMSMRegistrationFilter();
  ~SMSMRegistrationFilter() override = default;
  void
  PrintSelf(std::ostream & os, Indent indent) const override;

  using Superclass::MakeOutput;
  DataObjectPointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;

  void
  GenerateOutputInformation() override;
  void
  GenerateInputRequestedRegion() override;
  void
  EnlargeOutputRequestedRegion(DataObject * output) override;
  void
  GenerateData() override;

private:
  std::vector<SMSMVector3>
  PlaceModel(const ModelType & model) const;
  /** The part of the image the model can reach from its placed positions, for a schedule of the given levels. */
  void
  ExtractFeatureBlock(const ImageType *                image,
                      const std::vector<SMSMVector3> & positions,
                      unsigned int                     levels,
                      SMSMImageBlock &                 block);
  void
  Warn(const std::string & message);
  /** The steps of GenerateData. */
  void
  ResetResults();
  void
  CheckInputs(const ModelType * input, const ImageType * image);
  std::vector<SMSMVector3>
  PlaceInitially(const ModelType * input, const ImageType * image);
  std::vector<double>
  ComputeSensorWeights(const ModelType & model) const;
  void
  WarnAboutTheAdaptation(const ModelType & model,
                         bool              blockEmpty,
                         double            gradientPercentile99,
                         SizeValueType     everActive);
  SMSMDynamicsEngine::Parameters
  DynamicsParameters(double minimumSpacing, double gain) const;
  /** Runs at most `budget` steps of one level, until converged; the sum of the active sensors over the steps. */
  SizeValueType
  IterateLevel(SMSMDynamicsEngine & engine,
               MultiThreaderBase *  threader,
               unsigned int         budget,
               double               factor,
               double               voxelTolerance);
  /** The deformed model (positions, normals, quality) as the output model. */
  void
  MakeOutputModel(const ModelType & input, const ImageType * image, const SMSMDynamicsEngine & engine, bool adapt);
  void
  WriteSegmentation(const ModelType & model, const ImageType * image);

  typename TransformType::ConstPointer m_InitialTransform;
  PointListType                        m_ModelLandmarks;
  PointListType                        m_ImageLandmarks;
  std::map<std::string, double>        m_GroupWeights;
  bool                                 m_AutomaticPlacement{ false };
  SMSMAutomaticPlacementOptions        m_AutomaticPlacementOptions;
  SMSMAutomaticPlacementResult         m_AutomaticPlacementResult;
  bool                                 m_UsedAutomaticPlacement{ false };

  double           m_SpringWeight{ 20.0 };
  double           m_TorsionWeight{ 25.0 };
  double           m_IntensitySensorWeight{ 6.0 };
  double           m_ContourSensorWeight{ 30.0 };
  double           m_Damping{ 4.0 };
  double           m_TimeStep{ 0.05 };
  TorsionFrameType m_TorsionFrame{ TorsionFrameType::Model };
  bool             m_TorsionFrameSet{ false };
  bool             m_SizeInvariant{ true };
  double           m_MaximumStepLength{ 0.0 };
  double           m_ConvergenceTolerance{ 0.005 };
  unsigned int     m_ConvergenceSteps{ 5 };
  unsigned int     m_ConvergenceWindow{ 50 };
  unsigned int     m_MaximumNumberOfIterations{ 1000 };
  double           m_IntensitySensorRadius{ 2.0 };
  double           m_ContourSearchDistance{ -1.0 };
  double           m_GradientSigma{ -1.0 };
  double           m_ContourThreshold{ 0.0 };
  double           m_ContourExponent{ 8.0 };
  double           m_ContourDistancePenalty{ 0.25 };
  double           m_FeatureMargin{ 0.0 };
  bool             m_UseProfiles{ true };
  double           m_ProfileMinimumCorrelation{ 0.5 };
  double           m_MaximumScaleChange{ 0.25 };
  double           m_ScalePrior{ 0.2 };
  unsigned int     m_SurfaceRefinementLevels{ 2 };

  unsigned int             m_CurrentIteration{ 0 };
  double                   m_LastMaximumDisplacement{ 0.0 };
  double                   m_SpringEnergy{ 0.0 };
  double                   m_TorsionEnergy{ 0.0 };
  double                   m_IntensityEnergy{ 0.0 };
  double                   m_ContourEnergy{ 0.0 };
  double                   m_KineticEnergy{ 0.0 };
  SizeValueType            m_ActiveContourSensors{ 0 };
  SizeValueType            m_ActiveIntensitySensors{ 0 };
  unsigned int             m_NumberOfIterationsRun{ 0 };
  bool                     m_Converged{ false };
  double                   m_ElapsedSeconds{ 0.0 };
  double                   m_FeatureSeconds{ 0.0 };
  SizeValueType            m_FeatureVoxels{ 0 };
  SizeValueType            m_ClampedMassSteps{ 0 };
  double                   m_EffectiveMaximumStepLength{ 0.0 };
  double                   m_EffectiveContourThreshold{ 0.0 };
  double                   m_EffectiveGradientSigma{ 0.0 };
  double                   m_EffectiveContourSearchDistance{ 6.0 };
  PointListType            m_InitialPositions;
  std::vector<SMSMVector3> m_PlacedPositions;
  SMSMSegmentationQuality  m_Quality;
  std::string              m_Status;
  SMSMMatrix3              m_ModelRotation{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  std::string              m_Warnings;
};

} // end namespace itk

#ifndef ITK_MANUAL_INSTANTIATION
#  include "itkSMSMRegistrationFilter.hxx"
#endif

#endif
