/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMPhantom_h
#define itkSMSMPhantom_h

#include "itkImage.h"
#include "itkMatrix.h"
#include "itkPoint.h"
#include "itkVector.h"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace itk
{

/**
 * \file itkSMSMPhantom.h
 * \brief Synthetic phantoms with exact, analytic ground truth: the test and demo data of the module.
 *
 * Canonical shapes (mm, centred near the origin; LPS-like axes: +y posterior, +z superior):
 * - Ventricle: outer ellipsoid with semi-axes (25, 25, 40), inner (16, 16, 32), both centred at the origin,
 *   cut at z = 12 (open base; apex at z = -40). Wall (label 1): inside the outer, outside the inner,
 *   z <= 12; blood pool (label 2): inside the inner, z <= 12. The perfusion defect is the wall sector with
 *   azimuth atan2(y, x) in [0, 2 pi defectFraction): its intensity is the outside one (before the blur),
 *   while the ground truth keeps it as wall.
 * - Cartilage: two plates 2.5 mm thick, 27 mm wide and 22 mm high (z in [-11, 11]) leaving the anterior
 *   midline (0, -18) at 45 degrees each (90 between them, opening posteriorly), with a 4 mm deep V notch at
 *   the top midline; at the posterior border of each plate an upper horn (rod of 3.5 mm diameter reaching
 *   z = 26) and a lower horn (3 mm diameter, reaching z = -19). Gaps are disks of radius 3 to 4 mm across a
 *   plate, away from its edges, that the image shows as soft tissue.
 *
 * A world point p belongs to the label of the canonical point S^-1(p - D(p)) (S: similarity; D: smooth
 * deformation), evaluated at every voxel centre; so the ground truth is exact on any grid (anisotropic
 * spacing, rotated direction cosines) and the same physical shape on every grid. The image is the
 * piecewise-constant intensity of the labels, blurred with a Gaussian of the given FWHM in physical space,
 * plus noise from the seed in a fixed voxel order (the same bytes for the same parameters, whatever the
 * number of threads).
 *
 * \par References
 * "Automatic Generation of Dynamic 3D Models for Medical Segmentation Tasks" (Dornheim et al., Proc. SPIE
 * Medical Imaging 2006), section 6: the two cases these phantoms imitate (left ventricle in myocardial
 * perfusion SPECT with perfusion gaps, thyroid cartilage in CT with holes and inhomogeneities).
 *
 * \ingroup StableMassSpringModels
 */

/** Intensity image of a phantom. */
using SMSMPhantomImageType = Image<float, 3>;
/** Label image of a phantom: segmentation 0/1, regions 0/1/2. */
using SMSMPhantomLabelImageType = Image<unsigned char, 3>;

/** The shapes a phantom can have.
 *
 * - Ventricle: a left-ventricle-like open ellipsoidal shell (myocardium, label 1) around a blood pool
 *   (inner region, label 2) with a SPECT-like image (wall 100, pool 20, outside 10 counts; default blur
 *   8 mm FWHM; Poisson-like noise) and an optional perfusion defect.
 * - Cartilage: a thyroid-cartilage-like shield of two thin plates with four thin horns and a CT-like
 *   image (cartilage 300, soft tissue 40; default blur 1 mm FWHM; additive noise) and optional unossified
 *   holes that the image shows as soft tissue while the ground truth keeps them as cartilage.
 */
enum class SMSMPhantomKind
{
  Ventricle,
  Cartilage
};

/** Name of a kind: "ventricle" or "cartilage". */
std::string
SMSMPhantomKindName(SMSMPhantomKind kind);

/** Identity 3x3 matrix (default grid direction). */
Matrix<double, 3, 3>
SMSMPhantomIdentityDirection();

/** A 3D vector with the given components. */
Vector<double, 3>
SMSMPhantomVector(double x, double y, double z);

/** Everything that defines a phantom. The defaults give a 128^3 grid of 1 mm voxels centred on the world
 * origin, holding the canonical shape with the kind's default blur and noise. */
struct SMSMPhantomParameters
{
  SMSMPhantomKind kind{ SMSMPhantomKind::Ventricle };
  /** Seed of every random draw (deformation, gap positions, noise). */
  std::uint32_t seed{ 1 };
  /** Grid size in voxels, each in [1, 1024]. */
  std::array<unsigned int, 3> size{ { 128, 128, 128 } };
  /** Voxel spacing in mm (> 0, anisotropic allowed). */
  std::array<double, 3> spacing{ { 1.0, 1.0, 1.0 } };
  /** Direction cosines of the grid (columns are the index axes in world coordinates); must be orthonormal.
   * The grid is centred on the world origin: origin = -(direction * ((size-1)*spacing/2)). */
  Matrix<double, 3, 3> gridDirection{ SMSMPhantomIdentityDirection() };
  /** Isotropic scale of the canonical shape (> 0). */
  double scale{ 1.0 };
  /** Rotation of the shape (degrees) about rotationAxis through the world origin. */
  double rotationDegrees{ 0.0 };
  /** Rotation axis; normalised internally; must not be zero. */
  Vector<double, 3> rotationAxis{ SMSMPhantomVector(1.0, 0.0, 0.0) };
  /** Translation in mm, applied after scale and rotation. */
  Vector<double, 3> translation{ SMSMPhantomVector(0.0, 0.0, 0.0) };
  /** Amplitude (mm, >= 0) of a smooth random deformation drawn from the seed: max |D| <= deformation and
   * |grad D| < 0.5 (its wavelengths grow with the amplitude when needed). */
  double deformation{ 0.0 };
  /** Ventricle only: fraction of the wall in the perfusion defect, in [0, 1). */
  double defectFraction{ 0.0 };
  /** Relative noise level (>= 0); negative selects the kind's default (ventricle 0.1, cartilage 0.2).
   * Ventricle: Gaussian noise of std noise*sqrt(100*value), clamped at 0; cartilage: std noise*100. */
  double noise{ -1.0 };
  /** Blur FWHM in mm (0: none); negative selects the kind's default (ventricle 8 mm, cartilage 1 mm). */
  double blurFWHM{ -1.0 };
  /** Cartilage only: number of unossified disk-shaped holes in the plates (image only), at most 32. */
  unsigned int gaps{ 0 };
};

/** \class SMSMPhantomTransform
 * \brief The map from a phantom's canonical shape to world coordinates: p = S(c) + D(p), with S the
 * similarity (scale, rotation about an axis through the origin, translation) and D a smooth displacement
 * field (a sum of low-frequency sinusoids with random directions and phases drawn from the seed).
 *
 * WorldToCanonical is explicit, c = S^-1(p - D(p)); CanonicalToWorld solves p = S(c) + D(p) by fixed-point
 * iteration, which converges because |grad D| < 0.5.
 *
 * \ingroup StableMassSpringModels
 */
class SMSMPhantomTransform
{
public:
  using PointType = Point<double, 3>;
  using VectorType = Vector<double, 3>;

  SMSMPhantomTransform() = default;
  /** Builds the transform of the parameters (throws itk::ExceptionObject on a zero rotation axis, scale <= 0,
   * negative deformation or non-finite values). */
  explicit SMSMPhantomTransform(const SMSMPhantomParameters & parameters);

  bool
  IsInitialized() const
  {
    return m_Initialized;
  }
  PointType
  CanonicalToWorld(const PointType & canonical) const;
  PointType
  WorldToCanonical(const PointType & world) const;
  /** S^-1(world): the canonical point without the deformation; it is within GetMaximumDisplacementBound() /
   * scale of WorldToCanonical(world). */
  PointType
  SimilarityToCanonical(const PointType & world) const;
  double
  GetScale() const
  {
    return m_Scale;
  }
  /** The displacement D at a world point. */
  VectorType
  Displacement(const PointType & world) const;
  /** Upper bounds of |D| (mm) and of the spectral norm of grad D. */
  double
  GetMaximumDisplacementBound() const
  {
    return m_DisplacementBound;
  }
  double
  GetMaximumGradientBound() const
  {
    return m_GradientBound;
  }

private:
  struct Mode
  {
    double amplitude{ 0.0 };               // mm
    double wavenumber[3]{ 0.0, 0.0, 0.0 }; // rad/mm (direction * 2 pi / wavelength)
    double phase{ 0.0 };
  };
  static constexpr unsigned int ModesPerAxis = 4;

  bool                 m_Initialized{ false };
  double               m_Scale{ 1.0 };
  Matrix<double, 3, 3> m_Rotation{ SMSMPhantomIdentityDirection() };
  VectorType           m_Translation{ SMSMPhantomVector(0.0, 0.0, 0.0) };
  std::vector<Mode>    m_Modes; // 3 * ModesPerAxis (axis-major), empty without deformation
  double               m_DisplacementBound{ 0.0 };
  double               m_GradientBound{ 0.0 };
};

/** \class SMSMPhantom
 * \brief A phantom: intensity image, exact ground truth (segmentation and regions on the same grid), the
 * parameters that made it, and the map from its canonical shape to world coordinates.
 *
 * Make one with MakeSMSMPhantom(); SMSMPhantomLandmarks() gives six landmarks for an initial placement,
 * WriteSMSMPhantom() writes it as NIfTI files and a JSON record.
 *
 * \ingroup StableMassSpringModels
 */
struct SMSMPhantom
{
  /** Intensities. */
  SMSMPhantomImageType::Pointer image;
  /** 1 = object (ventricle wall / cartilage), 0 elsewhere. */
  SMSMPhantomLabelImageType::Pointer segmentation;
  /** 0 background, 1 object, 2 inner region (ventricle blood pool); the label values of RegionMarkingFilter. */
  SMSMPhantomLabelImageType::Pointer regions;
  /** Every parameter used (defaults resolved), as text. */
  std::map<std::string, std::string> parameters;

  /** Maps a point of the canonical (untransformed, undeformed) shape to world coordinates of this phantom. */
  Point<double, 3>
  CanonicalToWorld(const Point<double, 3> & canonical) const;
  /** The inverse: world coordinates to the canonical shape. */
  Point<double, 3>
  WorldToCanonical(const Point<double, 3> & world) const;

  /** The parameters, as given. */
  SMSMPhantomParameters configuration;
  /** The transform of the configuration (built from it on demand when not initialised). */
  SMSMPhantomTransform transform;
};

/** Makes a phantom. Throws itk::ExceptionObject on bad parameters (a size of 0 or > 1024, spacing <= 0,
 * a non-orthonormal grid direction, scale <= 0, a zero rotation axis, negative deformation, a defect
 * fraction outside [0, 1), more than 32 gaps, NaN or infinite values). */
SMSMPhantom
MakeSMSMPhantom(const SMSMPhantomParameters & parameters);

/** Label of a canonical point of a shape: 0 outside, 1 object, 2 inner region (ventricle blood pool). */
unsigned char
SMSMPhantomCanonicalLabel(SMSMPhantomKind kind, const Point<double, 3> & canonical);

/** Six anatomical landmarks (canonical positions mapped to world), not all coplanar.
 * Ventricle: outer apex, base centre, and the outer rim of the base at azimuth 0, 90, 180 and 270 degrees.
 * Cartilage: anterior notch, tips of the left and right upper horns, tips of the left and right lower
 * horns, anterior bottom midline point. */
std::vector<Point<double, 3>>
SMSMPhantomLandmarks(const SMSMPhantom & phantom);

/** Names of the landmarks, in the order of SMSMPhantomLandmarks. */
std::vector<std::string>
SMSMPhantomLandmarkNames(SMSMPhantomKind kind);

/** Centres (world coordinates) of the cartilage gaps; empty for a ventricle. */
std::vector<Point<double, 3>>
SMSMPhantomGapCentres(const SMSMPhantom & phantom);

/** Writes DIR/image.nii.gz, DIR/segmentation.nii.gz, DIR/regions.nii.gz and DIR/parameters.json (the
 * parameters, landmarks and gap centres), creating DIR when needed. */
void
WriteSMSMPhantom(const SMSMPhantom & phantom, const std::string & directory);

/** The recipe of "another patient" for a sample phantom, used by the demo, the tests and the benchmarks: the
 * same grid, seed + 6, and for the ventricle scale 1.1, rotated 10 degrees about (1, 1, 0), shifted 4 mm along
 * x, deformed by 2 mm, with a perfusion defect of a quarter of the wall; for the cartilage scale 1.05, rotated
 * 6 degrees about z, shifted (1.5, -1, 1) mm from the sample, deformed by 1 mm, with 4 unossified gaps. */
SMSMPhantomParameters
SMSMAnotherPatient(const SMSMPhantomParameters & sample);

} // end namespace itk

#endif
