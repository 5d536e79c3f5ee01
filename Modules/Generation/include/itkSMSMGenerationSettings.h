/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMGenerationSettings_h
#define itkSMSMGenerationSettings_h

#include "itkImage.h"
#include "itkRegionMarkingFilter.h"
#include "itkSMSMSettings.h"
#include "itkStableMassSpringModel.h"

#include <utility>

namespace itk
{

/** \class SMSMGenerationSettings
 * \brief The settings of model generation (StableMassSpringModelGenerator) in one table, for C++, the smsm
 * program (`smsm generate --sensor-spacing`) and the Python package (`smsm.generate(sensor_spacing=...)`).
 *
 * Table() lists every setting with its default, range, unit and documentation; the program's options, Python's
 * keywords, their help and Documentation/Parameters.md are made from it. ApplyTo() validates the settings and
 * applies them to a generator: the preset first, then every value given (label, min_component, tolerance, polarity
 * and, without a preset, inner take their defaults when not given). CheckModelSize() refuses, before the work, a
 * sensor spacing or surface edge that would give a model beyond the limits of Documentation/Limits.md
 * (SMSMLimit::MaximumMasses, SMSMLimit::MaximumSurfaceFaces).
 * \ingroup StableMassSpringModels */
class SMSMGenerationSettings : public SMSMSettings
{
public:
  SMSMGenerationSettings()
      : SMSMSettings(Table())
  {}

  static const std::vector<SMSMSetting> &
  Table();

  /** Validates, then sets the generator's parameters. */
  template <typename TGenerator>
  void
  ApplyTo(TGenerator * generator) const;

  /** Throws itk::ExceptionObject when the given sensor_spacing (or inner_spacing) or surface_edge would give more
   * than the limit of sensors or faces for this object; the message gives the smallest value allowed. */
  template <typename TSegmentation>
  void
  CheckModelSize(const TSegmentation * segmentation) const;

  /** The same, from the object's volume (mm^3) and surface area (mm^2). */
  void
  CheckModelSize(double volume, double area) const;

  /** Volume (mm^3) and a surface area estimate (mm^2: the voxel faces between object and background, over 1.5, the
   * staircase excess of a smooth surface) of the object (label, or non-zero when label is 0). */
  template <typename TSegmentation>
  static std::pair<double, double>
  ObjectSize(const TSegmentation * segmentation, double label);
};

template <typename TGenerator>
void
SMSMGenerationSettings::ApplyTo(TGenerator * generator) const
{
  this->Validate();
  const bool preset = this->IsSet("preset");
  if (preset)
  {
    generator->ApplyPreset(this->GetChoice("preset"));
  }
  generator->SetInputObjectLabel(this->GetNumber("label"));
  generator->SetMinimumComponentVolume(this->GetNumber("min_component"));
  if (this->IsSet("inner") || !preset)
  {
    generator->SetInnerRegionMethod(InnerRegionFromString(this->GetChoice("inner")));
  }
  if (this->IsSet("sensor_spacing"))
  {
    generator->SetSensorSpacing(this->GetNumber("sensor_spacing"));
  }
  if (this->IsSet("inner_spacing"))
  {
    generator->SetInnerSensorSpacing(this->GetNumber("inner_spacing"));
  }
  if (this->IsSet("intensity"))
  {
    generator->SetObjectIntensity(this->GetNumber("intensity"));
  }
  if (this->IsSet("inner_intensity"))
  {
    generator->SetInnerIntensity(this->GetNumber("inner_intensity"));
  }
  generator->SetIntensityTolerance(this->GetNumber("tolerance"));
  if (this->IsSet("prune_factor"))
  {
    generator->SetPruneFactor(this->GetNumber("prune_factor"));
  }
  if (this->IsSet("surface_faces"))
  {
    generator->SetSurfaceTargetNumberOfFaces(static_cast<SizeValueType>(this->GetNumber("surface_faces")));
  }
  if (this->IsSet("surface_edge"))
  {
    generator->SetSurfaceEdgeLength(this->GetNumber("surface_edge"));
    generator->SetSurfaceTargetNumberOfFaces(0);
  }
  if (this->IsSet("frame"))
  {
    generator->SetTorsionFrame(TorsionFrameFromString(this->GetChoice("frame")));
  }
  generator->SetSurfacePolarity(static_cast<int>(this->GetNumber("polarity")));
  if (this->GetFlag("no_surface"))
  {
    generator->GenerateSurfaceOff();
  }
  if (this->GetFlag("no_appearance"))
  {
    generator->LearnAppearanceOff();
  }
  if (this->GetFlag("no_placement_image"))
  {
    generator->StorePlacementImageOff();
  }
}

template <typename TSegmentation>
std::pair<double, double>
SMSMGenerationSettings::ObjectSize(const TSegmentation * segmentation, double label)
{
  const auto        size = segmentation->GetLargestPossibleRegion().GetSize();
  const auto &      spacing = segmentation->GetSpacing();
  const auto *      buffer = segmentation->GetBufferPointer();
  const std::size_t nx = size[0];
  const std::size_t ny = size[1];
  const std::size_t nz = size[2];
  const auto        inside = [&](std::size_t i) {
    return label != 0.0 ? static_cast<double>(buffer[i]) == label : buffer[i] != 0;
  };
  double voxels = 0.0;
  double faces[3] = { 0.0, 0.0, 0.0 };
  for (std::size_t z = 0; z < nz; ++z)
  {
    for (std::size_t y = 0; y < ny; ++y)
    {
      for (std::size_t x = 0; x < nx; ++x)
      {
        const std::size_t i = x + nx * (y + ny * z);
        if (!inside(i))
        {
          continue;
        }
        voxels += 1.0;
        faces[0] += (x == 0 || !inside(i - 1)) + (x + 1 == nx || !inside(i + 1));
        faces[1] += (y == 0 || !inside(i - nx)) + (y + 1 == ny || !inside(i + nx));
        faces[2] += (z == 0 || !inside(i - nx * ny)) + (z + 1 == nz || !inside(i + nx * ny));
      }
    }
  }
  const double area =
    (faces[0] * spacing[1] * spacing[2] + faces[1] * spacing[0] * spacing[2] + faces[2] * spacing[0] * spacing[1]) /
    1.5;
  return { voxels * spacing[0] * spacing[1] * spacing[2], area };
}

template <typename TSegmentation>
void
SMSMGenerationSettings::CheckModelSize(const TSegmentation * segmentation) const
{
  this->Validate();
  if (!this->IsSet("sensor_spacing") && !this->IsSet("inner_spacing") && !this->IsSet("surface_edge"))
  {
    return; // the defaults follow the object and stay within the limits
  }
  const auto object = ObjectSize(segmentation, this->GetNumber("label"));
  this->CheckModelSize(object.first, object.second);
}

} // end namespace itk

#endif
