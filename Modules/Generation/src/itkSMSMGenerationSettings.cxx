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
  using K = SMSMSetting::Kind;
  namespace r = SMSMRange;
  const SMSMNumberRange                 none{ 0, 0, false, false };
  static const std::vector<SMSMSetting> table = {
    { "preset",
      K::Choice,
      none,
      { "ventricle", "lv", "cartilage" },
      "",
      "none",
      "",
      "Parameters of a named case (ventricle: hull inner region, spacing 9 mm; cartilage: spacing 4 mm, edge 3 mm); "
      "explicit settings override them",
      "ApplyPreset",
      {} },
    { "label",
      K::Number,
      r::Label,
      {},
      "0",
      "binary input",
      "",
      "Label value of the object in a label image; with 0 the segmentation must hold one non-zero value",
      "SetInputObjectLabel",
      {} },
    { "inner",
      K::Choice,
      none,
      { "none", "fill", "hull" },
      "none",
      "",
      "",
      "Inner region: none, fill (background enclosed by the object) or hull (convex hull minus the object)",
      "SetInnerRegionMethod",
      {} },
    { "min_component",
      K::Number,
      r::MinimumComponent,
      {},
      "10",
      "",
      "mm³",
      "Remove region components smaller than this",
      "SetMinimumComponentVolume",
      {} },
    { "sensor_spacing",
      K::Number,
      r::SensorSpacing,
      {},
      "",
      "from the object's thickness and the voxel size",
      "mm",
      "Abstraction level: the centroid neighbourhood radius of the volumetric sensors",
      "SetSensorSpacing",
      {} },
    { "inner_spacing",
      K::Number,
      r::SensorSpacing,
      {},
      "",
      "the sensor spacing",
      "mm",
      "Neighbourhood radius of the inner group",
      "SetInnerSensorSpacing",
      {} },
    { "intensity",
      K::Number,
      r::Intensity,
      {},
      "",
      "sampled from the image",
      "image units",
      "Given target intensity of the object sensors",
      "SetObjectIntensity",
      {} },
    { "inner_intensity",
      K::Number,
      r::Intensity,
      {},
      "",
      "sampled from the image",
      "image units",
      "Given target intensity of the inner sensors",
      "SetInnerIntensity",
      {} },
    { "tolerance",
      K::Number,
      r::Tolerance,
      {},
      "0",
      "from the image",
      "image units",
      "Intensity sensor tolerance (0: a robust spread of the region's intensities)",
      "SetIntensityTolerance",
      {} },
    { "prune_factor",
      K::Number,
      r::PruneFactor,
      {},
      "1.8",
      "",
      "× local spacing",
      "Prune Delaunay edges longer than this times the local spacing",
      "SetPruneFactor",
      {} },
    { "surface_faces",
      K::Number,
      r::SurfaceFaces,
      {},
      "",
      "from the surface edge",
      "faces",
      "Target face count of the surface (at most the face limit of Documentation/Limits.md)",
      "SetSurfaceTargetNumberOfFaces",
      { "surface_edge" } },
    { "surface_edge",
      K::Number,
      r::SurfaceEdge,
      {},
      "",
      "from the object's thickness, refined for a fidelity of 0.95",
      "mm",
      "Target edge length of the surface",
      "SetSurfaceEdgeLength",
      { "surface_faces" } },
    { "polarity",
      K::Number,
      r::Polarity,
      {},
      "0",
      "from the image",
      "",
      "Contour polarity: 1 object brighter, -1 darker, 0 from the image",
      "SetSurfacePolarity",
      {} },
    { "no_surface",
      K::Flag,
      none,
      {},
      "off",
      "",
      "",
      "Volumetric submodels only (a model without a surface cannot segment)",
      "GenerateSurfaceOff",
      { "surface_faces", "surface_edge" } },
    { "no_appearance",
      K::Flag,
      none,
      {},
      "off",
      "",
      "",
      "Do not learn per-sensor appearance from the image (one target per group, one contour polarity)",
      "LearnAppearanceOff",
      {} },
    { "no_placement_image",
      K::Flag,
      none,
      {},
      "off",
      "",
      "",
      "Leave out the compact sample copy that lets the model place itself in new images (placement = auto)",
      "StorePlacementImageOff",
      {} },
    { "frame",
      K::Choice,
      none,
      { "world", "model", "mass" },
      "model",
      "",
      "",
      "Torsion reference frame stored in the model",
      "SetTorsionFrame",
      {} },
  };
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
