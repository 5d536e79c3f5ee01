/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMDynamicsEngine_h
#define itkSMSMDynamicsEngine_h

#include "itkMultiThreaderBase.h"
#include "detail/itkSMSMImageFeatures.h"
#include "detail/itkSMSMRigidFit.h"
#include "itkStableMassSpringModel.h"

#include <cstdint>
#include <vector>

namespace itk
{

/** \class SMSMDynamicsEngine
 * \brief The dynamics of a Stable Mass-Spring Model: spring, torsion, damping and sensor forces, and
 * their semi-implicit Euler integration with a step cap (non-template; used by SMSMRegistrationFilter).
 *
 * Positions x_i, velocities v_i, masses m_i; the rest lengths L_ij and rest directions d_ij are the
 * springs' own, and the rest shape X_i is the shape they describe: the model's mass positions when the
 * model is anchored, otherwise the least-squares solution of X_j - X_i = L_ij d_ij.
 * - Spring (i = first, j = second): r = x_j - x_i, l = |r|, u = r / l;
 *   f_i += w_s k_ij (l - s L_ij) u, f_j -= the same, with s = 1 (absolute size) or, in size-invariant
 *   mode, s = current RMS radius / rest RMS radius (mass-weighted, about the centroids).
 * - Torsion: t = R d_ij with R the reference rotation of the spring (world: I; model: Kabsch fit of the
 *   rest shape onto the current shape; mass: Kabsch fit over both ends' 1- and 2-ring neighbourhoods,
 *   regularised towards the model rotation so that flat or collinear neighbourhoods stay determined);
 *   theta = angle(u, t), p = unit component of t orthogonal to u; f_j += w_t theta s L_ij p and
 *   f_i -= the same. The factor s L_ij (the arc length of the rotation, in mm) makes torsion forces
 *   displacement-like, like the spring and sensor forces, so the weights are comparable and independent
 *   of the model's size. Rigid motions produce no torsion in the model and mass frames.
 * - Damping: f_i -= gamma m_i v_i.
 * - Intensity sensor (target g*, tolerance sigma): over sample offsets o_k in a ball of radius rho,
 *   phi_k = exp(-(I(x + o_k) - g*)^2 / 2 sigma^2); f_i += w_I w_g sum phi_k o_k / sum phi_k (the offset
 *   to the phi-weighted centroid, in mm); no force when sum phi_k is negligible.
 * - Active contour sensor (polarity P, outward normal n = R n0 with n0 the mass's normal in the rest
 *   shape and R the Kabsch rotation of the rest shape onto the current one): candidates
 *   s in [-L, L] along n score |G| a^p with a = max(0, -P (G . n) / |G|) (for P = +1 the object is
 *   brighter inside, so its gradient points inward, against n), divided by (1 + c |s| / L); the best
 *   candidate above the threshold T is refined by a parabola, and f_i += w_C w_g r s* n (mm), where
 *   r = min(1, (score - T) / T) ramps the response in over edges between T and 2T, so that an edge
 *   whose score hovers around the threshold does not switch the force on and off. The normal follows
 *   the model's pose but not its local shape: a normal taken from the current faces makes the sensor a
 *   follower force that depends on the neighbours' positions, and that feedback sustained limit cycles
 *   (a thin cartilage model kept fluttering by 0.3 mm and never converged).
 * - Profile contour sensor (a contour sensor with a boundary profile learned from the sample image, the
 *   model's ProfileSettings; level l of a coarse-to-fine schedule, step h, half length m): along the current
 *   normal n the smoothed intensity is sampled at x + (q + 1/2) h n and differenced, giving the derivative
 *   d_q at offsets q h. Each candidate offset j h / 2, |j| <= J, scores r_j - 0.1 |j| / J: r_j is the Pearson
 *   correlation of the derivatives at j h / 2 + q h, q = -m .. m, with the learned profile, and the second term a
 *   mild preference for near matches (an edge's strength does not enter the score: a stronger neighbouring
 *   edge of a similar shape must not win over the sensor's own). The best candidate with r >= r_min that is
 *   not at the end of the range (the edge may lie beyond) is refined by a parabola to s*. Its edge point
 *   y = x + s* n is blended with the previous step's, y = (y + y_prev) / 2, so that a mass between two
 *   candidates settles, and f_i += w_C w_g c (y - x) with the
 *   confidence c = (r - r_min) / (1 - r_min) times clamp((E / (g E0) - 0.25) / 0.25, 0, 1) (E the window's edge
 * strength, sum |d|, E0 the learned one, g the gain of this image relative to the sample; 0 below E = 0.25 g E0, where
 * the image shows no boundary) times min(1, (score - rival) / 0.2) (rival: the best other candidate outside the window;
 * two edges that match about as well give no force). A mass whose own boundary is not found (a defect, an ambiguous
 * neighbour) so gets no force, and the springs and torsion carry it. Polarity and edge strength are each sensor's own:
 * a structure darker than one neighbour and brighter than another is followed on both sides.
 * - Size invariance has a prior on scale and a bound: the springs use s' = s^(1 - lambda), clamped to
 *   [1 / (1 + b), 1 + b], so a model that grows or shrinks feels a gentle pull back to the sample's size; and a
 *   step after which s leaves [1 / (1 + b), 1 + b] is scaled back about the centroid, so image forces cannot
 *   inflate or collapse the model beyond the change b.
 * - Integration: semi-implicit Euler with implicit damping, v = (v + dt f' / M_i) / (1 + gamma dt)
 *   where f' is f without the damping term; dx = dt v, clamped to the step cap (and v = dx / dt when
 *   clamped); fixed masses never move. Non-finite values raise an itk::ExceptionObject.
 * - Stability by mass scaling: M_i = max(m_i, dt^2 K_i), with K_i = sum over the mass's springs of
 *   (w_s k_ij + w_t) plus its sensor weight, a bound on the stiffness acting on it. This keeps
 *   omega dt <= sqrt(2) < 2 for every mode, so no time step, weight or damping (including 0) makes the
 *   integration blow up; only stiff masses are affected, and the equilibrium (the result) does not
 *   depend on the inertia. The damping is implicit, so it is stable for any gamma dt.
 *
 * Every mass's force is accumulated in a fixed order (its springs in ascending order, its faces in
 * ascending order, its sensor samples in a fixed order) and written only by its own work item, so the
 * result is bit-identical for any number of threads.
 *
 * \par References
 * Dornheim L., Toennies K.D., Dornheim J.: "Stable Dynamic 3D Shape Models", ICIP 2005.
 * \ingroup StableMassSpringModels
 */
class SMSMDynamicsEngine
{
public:
  using ModelType = StableMassSpringModel;
  using TorsionFrame = StableMassSpringModelEnums::TorsionFrame;

  struct Parameters
  {
    double       springWeight{ 20.0 };
    double       torsionWeight{ 25.0 };
    double       damping{ 6.0 };
    double       timeStep{ 0.05 };
    TorsionFrame frame{ TorsionFrame::Model };
    bool         sizeInvariant{ false };
    /** mm per iteration, > 0. */
    double maximumStepLength{ 0.5 };
    /** Intensity sensors: radius of the sampled ball (mm) and spacing of its sample lattice (mm). */
    double intensitySensorRadius{ 2.0 };
    double intensitySampleSpacing{ 1.0 };
    /** Contour sensors: search distance L (mm), sample step (mm), threshold, exponent p, penalty c. */
    double contourSearchDistance{ 6.0 };
    double contourSampleStep{ 0.5 };
    double contourThreshold{ 0.0 };
    double contourExponent{ 2.0 };
    double contourDistancePenalty{ 0.25 };
    /** Sigma (mm) of the smoothing the gradient was computed with: the contour sensors correct the
     * inward shift sigma^2 H of a smoothed curved edge (H: mean curvature of the rest surface). */
    double edgeSmoothingSigma{ 0.0 };
    /** Size-invariant mode: the rest lengths follow s^(1 - lambda) of the measured size factor s (lambda: the
     * prior on scale, 0 = free), within [1 / (1 + b), 1 + b] (b: the bounded change of size). */
    double maximumScaleChange{ 0.25 };
    double scalePrior{ 0.0 };
    /** Contour sensors with a learned profile (the model's ProfileSettings): the level searched, that level's
     * sample step (mm), the number J of candidate offsets each side of the mass (half a step apart), the
     * correlation below which a candidate does not count, and the gain of this image's intensities relative to
     * the sample image's (edge strengths are compared after it). */
    unsigned int profileLevel{ 0 };
    double       profileStep{ 0.0 };
    unsigned int profileSearchSteps{ 0 };
    double       profileMinimumCorrelation{ 0.5 };
    double       profileGain{ 1.0 };
  };

  struct StepResult
  {
    /** Largest displacement of a mass in this step (mm). */
    double maximumDisplacement{ 0.0 };
    /** Largest of the displacement and the distance from equilibrium (net force / stiffness bound) of a mass (mm). */
    double      convergenceMeasure{ 0.0 };
    std::size_t clampedMasses{ 0 };
    std::size_t activeContourSensors{ 0 };
    std::size_t activeIntensitySensors{ 0 };
    double      springEnergy{ 0.0 };
    double      torsionEnergy{ 0.0 };
    double      intensityEnergy{ 0.0 };
    double      contourEnergy{ 0.0 };
    double      kineticEnergy{ 0.0 };
  };

  /** Sets up the engine. initialPositions: where the masses start (placement in the image); sensorWeights:
   * per mass, the sensor weight (kind weight times group weight; 0 disables the sensor); features may be
   * null or empty (no sensor forces). Throws for inconsistent sizes or non-finite input. */
  void
  Initialize(const ModelType &                model,
             const std::vector<SMSMVector3> & initialPositions,
             const std::vector<double> &      sensorWeights,
             const Parameters &               parameters,
             const SMSMImageFeatures *        features);

  /** Switches to other features and parameters (the next level of a coarse-to-fine schedule), keeping the
   * positions and velocities. The weights, the time step and the torsion frame must not change. */
  void
  SetLevel(const Parameters & parameters, const SMSMImageFeatures * features);

  /** One integration step; threader may be null (serial). */
  StepResult
  Step(MultiThreaderBase * threader);

  const std::vector<SMSMVector3> &
  GetPositions() const
  {
    return m_Positions;
  }
  /** The model-frame rotation of the last step (identity in the world frame before any step). */
  const SMSMMatrix3 &
  GetModelRotation() const
  {
    return m_ModelRotation;
  }
  /** Per mass, the confidence in [0, 1] of its contour sensor's match in the last step (0 for intensity sensors and
   * for contour sensors that found no edge). */
  std::vector<double>
  GetContourConfidences() const;
  /** The current size factor s (1 unless size invariant). */
  double
  GetSizeFactor() const
  {
    return m_SizeFactor;
  }

private:
  void
  ReconstructRestShape();
  void
  ComputeFrames(MultiThreaderBase * threader);
  void
  ComputeSpring(std::size_t s);
  void
  ComputeMass(std::size_t i);
  void
  ComputeSamplingPatterns();
  void
  BoundSize();
  /** The profile search of contour sensor i along its current normal n: the offset (mm) to move by and its
   * confidence in [0, 1]; false when no candidate matches. */
  bool
  SearchProfile(std::size_t i, const SMSMVector3 & n, double & offset, double & confidence) const;

  Parameters                m_Parameters;
  const SMSMImageFeatures * m_Features{ nullptr };

  // Masses.
  std::vector<SMSMVector3>  m_Rest;
  std::vector<SMSMVector3>  m_Positions;
  std::vector<SMSMVector3>  m_NewPositions;
  std::vector<SMSMVector3>  m_Velocities;
  std::vector<SMSMVector3>  m_NewVelocities;
  std::vector<double>       m_Mass;
  std::vector<std::uint8_t> m_Fixed;
  std::vector<std::uint8_t> m_Kind; // 0 intensity, 1 contour
  std::vector<double>       m_Target;
  std::vector<double>       m_Tolerance;
  std::vector<double>       m_Polarity;
  /** Outward unit normal of each mass in the rest shape (from the rest shape's faces; the model's stored
   * normal for masses on no face). */
  std::vector<SMSMVector3> m_RestNormal;
  /** Per mass, the offset (mm, along the normal) by which smoothing moves an edge inward at that mass:
   * sigma^2 times the mean curvature of the rest surface there (positive where convex). */
  std::vector<double> m_EdgeShift;
  /** Per mass, the mean curvature of the rest surface (1/mm, positive where convex). */
  std::vector<double> m_MeanCurvature;
  /** Learned profiles: per mass, levels x width values (width = 2 halfLength + 2; see
   * StableMassSpringModel::ProfileSettings); m_HasProfile[i] says whether mass i has one. */
  std::vector<float>        m_Profiles;
  std::vector<std::uint8_t> m_HasProfile;
  unsigned int              m_ProfileHalfLength{ 0 };
  unsigned int              m_ProfileLevels{ 0 };
  /** Per mass, the edge point its profile search found last (blended over steps), and whether it has one. */
  std::vector<SMSMVector3>  m_ProfileTarget;
  std::vector<std::uint8_t> m_ProfileTargetValid;
  std::vector<double>       m_SensorWeight;
  /** Inertia used in the integration: max(m_i, dt^2 K_i) with K_i a bound on the stiffness acting on the
   * mass (mass scaling; the rest state does not depend on it). */
  std::vector<double> m_Inertia;
  /** K_i: the stiffness bound itself (residual force / K_i = distance from the mass's equilibrium). */
  std::vector<double> m_Stiffness;

  // Springs.
  struct SpringData
  {
    std::uint32_t a;
    std::uint32_t b;
    double        restLength;
    SMSMVector3   restDirection;
    double        stiffness;
  };
  std::vector<SpringData> m_Springs;
  /** Per spring, the spring and torsion force on its first end (the second end gets the opposite), and
   * its spring and torsion energies: computed once per step. */
  std::vector<SMSMVector3>           m_SpringForce;
  std::vector<std::array<double, 2>> m_SpringEnergy;

  // Per-mass adjacency (compressed rows, ascending).
  std::vector<std::size_t>   m_SpringStart;
  std::vector<std::uint32_t> m_SpringList;
  std::vector<std::size_t>   m_RingStart;
  std::vector<std::uint32_t> m_RingList;
  std::vector<SMSMVector3>   m_RingRestCentroid;
  std::vector<double>        m_RingRegularisation;

  // Frames. m_ModelRotation is the torsion reference of the model frame (identity in the world frame);
  // m_NormalRotation, the Kabsch rotation of the rest shape onto the current one, turns the normals.
  SMSMMatrix3              m_ModelRotation{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  SMSMMatrix3              m_NormalRotation{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  bool                     m_HasContourSensors{ false };
  std::vector<SMSMMatrix3> m_MassCovariance;
  std::vector<SMSMMatrix3> m_SpringRotation;
  SMSMVector3              m_RestCentroid{ 0, 0, 0 };
  double                   m_RestRadius{ 0.0 };
  double                   m_TotalMass{ 0.0 };
  double                   m_SizeFactor{ 1.0 };

  // Sensor sampling patterns.
  std::vector<SMSMVector3> m_IntensityOffsets;
  std::vector<SMSMVector3> m_IntensityIndexOffsets; // the same offsets in the feature block's index space
  std::vector<double>      m_ContourSteps;

  // Per-mass results of a step.
  struct MassResult
  {
    double  displacement;
    double  drift;
    double  energy[4];
    uint8_t clamped;
    uint8_t contourActive;
    uint8_t intensityActive;
    float   confidence;
    uint8_t finite;
  };
  std::vector<MassResult> m_Results;
};

} // end namespace itk

#endif
