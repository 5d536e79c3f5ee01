/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMGenerationSettings.h"

#include <cmath>

namespace itk
{

const std::vector<SMSMSetting> &
SMSMGenerationSettings::Table()
{
  // One row per setting (SMSMSetting::ParseTable): name | kind | default | default text | unit | setter | excludes |
  // documentation.
  static const std::vector<SMSMSetting> table = SMSMSetting::ParseTable(R"(
preset | choice ventricle lv cartilage | | none | | ApplyPreset | | Parameters of a named case (ventricle: hull inner
  region, spacing 9 mm; cartilage: spacing 4 mm, edge 3 mm); explicit settings override them
label | number [-1e9, 1e9] | 0 | binary input | | SetInputObjectLabel | | Label value of the object in a label image;
  with 0 the segmentation must hold one non-zero value
inner | choice none fill hull | none | | | SetInnerRegionMethod | | Inner region: none, fill (background enclosed by
  the object) or hull (convex hull minus the object)
min_component | number [0, 1e12] | 10 | | mm³ | SetMinimumComponentVolume | | Remove region components smaller than
  this
sensor_spacing | number (0, 1000] | | from the object's thickness and the voxel size | mm | SetSensorSpacing | |
  Abstraction level: the centroid neighbourhood radius of the volumetric sensors
inner_spacing | number (0, 1000] | | the sensor spacing | mm | SetInnerSensorSpacing | | Neighbourhood radius of the
  inner group
intensity | number [-1e30, 1e30] | | sampled from the image | image units | SetObjectIntensity | | Given target
  intensity of the object sensors
inner_intensity | number [-1e30, 1e30] | | sampled from the image | image units | SetInnerIntensity | | Given target
  intensity of the inner sensors
tolerance | number [0, 1e30] | 0 | from the image | image units | SetIntensityTolerance | | Intensity sensor tolerance
  (0: a robust spread of the region's intensities)
prune_factor | number [1, 100] | 1.8 | | × local spacing | SetPruneFactor | | Prune Delaunay edges longer than this
  times the local spacing
surface_faces | number [4, 1e6] whole | | from the surface edge | faces | SetSurfaceTargetNumberOfFaces | surface_edge
  | Target face count of the surface (at most the face limit of Documentation/Limits.md)
surface_edge | number (0, 1000] | | from the object's thickness, refined for a fidelity of 0.95 | mm |
  SetSurfaceEdgeLength | surface_faces | Target edge length of the surface
polarity | number [-1, 1] whole | 0 | from the image | | SetSurfacePolarity | | Contour polarity: 1 object brighter,
  -1 darker, 0 from the image
no_surface | flag | off | | | GenerateSurfaceOff | surface_faces surface_edge | Volumetric submodels only (a model
  without a surface cannot segment)
no_appearance | flag | off | | | LearnAppearanceOff | | Do not learn per-sensor appearance from the image (one target
  per group, one contour polarity)
no_placement_image | flag | off | | | StorePlacementImageOff | | Leave out the compact sample copy that lets the model
  place itself in new images (placement = auto)
frame | choice world model mass | model | | | SetTorsionFrame | | Torsion reference frame stored in the model
)");
  return table;
}

void
SMSMGenerationSettings::CheckModelSize(double volume, double area) const
{
  if (this->IsSet("sensor_spacing") || this->IsSet("inner_spacing"))
  {
    const std::string name = this->IsSet("sensor_spacing") ? "sensor_spacing" : "inner_spacing";
    const double      spacing = this->GetNumber(name);
    const double      masses = volume / (spacing * spacing * spacing);
    if (masses > SMSMLimit::MaximumMasses)
    {
      itkGenericExceptionMacro("A sensor spacing of "
                               << SMSMSettingNumber(spacing) << " mm (" << name << ") would give about "
                               << SMSMSettingNumber(masses) << " sensors for this object (" << SMSMSettingNumber(volume)
                               << " mm^3); the limit is " << SMSMSettingNumber(SMSMLimit::MaximumMasses)
                               << " sensors: give sensor_spacing (and inner_spacing) of at least "
                               << SMSMSettingNumber(std::cbrt(volume / SMSMLimit::MaximumMasses)) << " mm");
    }
  }
  if (this->IsSet("surface_edge") && !this->GetFlag("no_surface"))
  {
    const double edge = this->GetNumber("surface_edge");
    const double faces = area / (std::sqrt(3.0) / 4.0 * edge * edge);
    if (faces > SMSMLimit::MaximumSurfaceFaces)
    {
      itkGenericExceptionMacro(
        "A surface edge of "
        << SMSMSettingNumber(edge) << " mm would give about " << SMSMSettingNumber(faces) << " faces for this object ("
        << SMSMSettingNumber(area) << " mm^2 of surface); the limit is "
        << SMSMSettingNumber(SMSMLimit::MaximumSurfaceFaces) << " faces: give surface_edge of at least "
        << SMSMSettingNumber(std::sqrt(area / (SMSMLimit::MaximumSurfaceFaces * std::sqrt(3.0) / 4.0))) << " mm");
    }
  }
}

} // end namespace itk
