/*=========================================================================
 *
 *  StableMassSpringModels: smsm phantom
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"

#include "itkSMSMPhantom.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <vector>

namespace
{
struct PhantomOptions
{
  std::string   kind;
  std::string   output;
  std::uint32_t seed{ 1 };
  std::string   size;
  std::string   spacing;
  double        scale{ 1.0 };
  double        rotate{ 0.0 };
  std::string   rotateAxis;
  std::string   translate;
  double        deform{ 0.0 };
  double        defect{ 0.0 };
  double        noise{ -1.0 };
  double        blur{ -1.0 };
  unsigned int  gaps{ 0 };
  CLI::Option * defectOption{ nullptr };
  CLI::Option * gapsOption{ nullptr };
};

/** Splits "a,b,c" (or a single "a") into numbers; a usage error when malformed. */
std::vector<double>
ParseList(const std::string & text, const std::string & option)
{
  std::vector<double> values;
  std::size_t         start = 0;
  while (true)
  {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double            value = 0.0;
    if (!itk::SMSMParseDecimal(item, value).empty() || !std::isfinite(value))
    {
      throw CLI::ValidationError(option, "'" + text + "' is not a number or a comma-separated list X,Y,Z");
    }
    values.push_back(value);
    if (comma == std::string::npos)
    {
      break;
    }
    start = comma + 1;
  }
  return values;
}

/** One value (used for all three axes) or exactly three. */
std::array<double, 3>
ParseTriple(const std::string & text, const std::string & option, bool allowSingle, const smsm::NumberRange & range)
{
  const std::vector<double> values = ParseList(text, option);
  for (const double value : values)
  {
    smsm::CheckInRange(value, range, option);
  }
  if (values.size() == 1 && allowSingle)
  {
    return { { values[0], values[0], values[0] } };
  }
  if (values.size() != 3)
  {
    throw CLI::ValidationError(option,
                               "'" + text + "' must be " + (allowSingle ? "one number or " : "") +
                                 "three comma-separated numbers X,Y,Z");
  }
  return { { values[0], values[1], values[2] } };
}

itk::Vector<double, 3>
ToVector(const std::array<double, 3> & a)
{
  return itk::SMSMPhantomVector(a[0], a[1], a[2]);
}

void
RunPhantom(const PhantomOptions & o, const smsm::GlobalOptions & global)
{
  itk::SMSMPhantomParameters p;
  p.kind = o.kind == "cartilage" ? itk::SMSMPhantomKind::Cartilage : itk::SMSMPhantomKind::Ventricle;
  if (p.kind == itk::SMSMPhantomKind::Cartilage && o.defectOption->count() > 0)
  {
    throw CLI::ValidationError("--defect", "a perfusion defect applies to the lv phantom only");
  }
  if (p.kind == itk::SMSMPhantomKind::Ventricle && o.gapsOption->count() > 0)
  {
    throw CLI::ValidationError("--gaps", "gaps apply to the cartilage phantom only");
  }
  p.seed = o.seed;
  if (!o.size.empty())
  {
    const std::array<double, 3> size = ParseTriple(o.size, "--size", true, smsm::range::PhantomSize);
    for (unsigned int d = 0; d < 3; ++d)
    {
      p.size[d] = static_cast<unsigned int>(size[d]);
    }
  }
  if (!o.spacing.empty())
  {
    p.spacing = ParseTriple(o.spacing, "--spacing", true, smsm::range::Spacing);
  }
  smsm::CheckMemory(static_cast<double>(p.size[0]) * p.size[1] * p.size[2] * smsm::limits::PhantomBytesPerVoxel,
                    "A phantom of " + std::to_string(p.size[0]) + "x" + std::to_string(p.size[1]) + "x" +
                      std::to_string(p.size[2]) + " voxels");
  p.scale = o.scale;
  p.rotationDegrees = o.rotate;
  if (!o.rotateAxis.empty())
  {
    p.rotationAxis = ToVector(ParseTriple(o.rotateAxis, "--rotate-axis", false, smsm::range::Translation));
  }
  if (!o.translate.empty())
  {
    p.translation = ToVector(ParseTriple(o.translate, "--translate", false, smsm::range::Translation));
  }
  p.deformation = o.deform;
  p.defectFraction = o.defect;
  p.noise = o.noise;
  p.blurFWHM = o.blur;
  p.gaps = o.gaps;

  // The four files appear together, or none of them (a transaction in the output folder).
  smsm::OutputTransaction outputs("phantom");
  const std::string       folder = outputs.AddOutputFolder(o.output,
                                                     { { "image.nii.gz", smsm::FileKind::Image },
                                                             { "segmentation.nii.gz", smsm::FileKind::Image },
                                                             { "regions.nii.gz", smsm::FileKind::Image },
                                                             { "parameters.json", smsm::FileKind::Json } },
                                                     "--output");
  smsm::Verbose(global) << "making the " << o.kind << " phantom of " << p.size[0] << " x " << p.size[1] << " x "
                        << p.size[2] << " voxels\n";
  const itk::SMSMPhantom phantom = itk::MakeSMSMPhantom(p);
  smsm::Verbose(global) << "phantom made; writing " << o.output << "\n";
  outputs.Write([&]() { itk::WriteSMSMPhantom(phantom, folder); });
  outputs.Commit();

  // One-line summary.
  std::size_t           counts[3] = { 0, 0, 0 };
  const unsigned char * regions = phantom.regions->GetBufferPointer();
  const std::size_t     n = phantom.regions->GetLargestPossibleRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    ++counts[std::min<unsigned char>(regions[i], 2)];
  }
  const double voxel = p.spacing[0] * p.spacing[1] * p.spacing[2];
  if (global.json)
  {
    std::ostream & out = smsm::Out(global, true);
    out << "{\"folder\": " << smsm::JsonString(o.output)
        << ", \"kind\": " << smsm::JsonString(itk::SMSMPhantomKindName(p.kind)) << ", \"size\": [" << p.size[0] << ", "
        << p.size[1] << ", " << p.size[2] << "], \"spacing_mm\": [" << smsm::JsonNumber(p.spacing[0]) << ", "
        << smsm::JsonNumber(p.spacing[1]) << ", " << smsm::JsonNumber(p.spacing[2]) << "], \"seed\": " << p.seed
        << ", \"object_volume_mm3\": " << smsm::JsonNumber(counts[1] * voxel)
        << ", \"inner_volume_mm3\": " << smsm::JsonNumber(counts[2] * voxel)
        << ", \"files\": [\"image.nii.gz\", \"segmentation.nii.gz\", \"regions.nii.gz\", \"parameters.json\"], "
           "\"parameters\": {";
    bool first = true;
    for (const auto & entry : phantom.parameters)
    {
      out << (first ? "" : ", ") << smsm::JsonString(entry.first) << ": " << smsm::JsonString(entry.second);
      first = false;
    }
    out << "}}" << std::endl;
    return;
  }
  {
    std::ostream & out = smsm::Out(global);
    out << std::setprecision(6) << "phantom " << itk::SMSMPhantomKindName(p.kind) << " " << p.size[0] << "x"
        << p.size[1] << "x" << p.size[2] << " voxels of " << p.spacing[0] << "x" << p.spacing[1] << "x" << p.spacing[2]
        << " mm, seed " << p.seed << ": " << (p.kind == itk::SMSMPhantomKind::Ventricle ? "wall " : "cartilage ")
        << counts[1] * voxel << " mm^3";
    if (p.kind == itk::SMSMPhantomKind::Ventricle)
    {
      out << ", blood pool " << counts[2] * voxel << " mm^3, defect " << p.defectFraction;
    }
    else
    {
      out << ", gaps " << p.gaps;
    }
    out << ", noise " << phantom.parameters.at("noise") << ", blur " << phantom.parameters.at("blur_fwhm_mm")
        << " mm FWHM -> " << o.output << "\n";
  }
  for (const auto & entry : phantom.parameters)
  {
    smsm::Verbose(global) << "  parameter " << entry.first << " = " << entry.second << "\n";
  }
}
} // namespace

SMSM_REGISTER_COMMAND(10, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       o = std::make_shared<PhantomOptions>();
  CLI::App * sub = app.add_subcommand(
    "phantom",
    "Make a synthetic phantom with exact ground truth: a left-ventricle-like shell (lv) with a SPECT-like image, or "
    "a thyroid-cartilage-like shield (cartilage) with a CT-like image. Writes DIR/image.nii.gz, "
    "DIR/segmentation.nii.gz, DIR/regions.nii.gz and DIR/parameters.json");
  sub->add_option("KIND", o->kind, "lv (or ventricle) or cartilage")
    ->required()
    ->check(CLI::IsMember({ "lv", "ventricle", "cartilage" }));
  sub->add_option("-o,--output", o->output, "Output folder (created when needed)")->required();
  sub->add_option("--seed", o->seed, "Seed of the deformation, gap positions and noise")
    ->transform(smsm::InRange(smsm::range::Seed))
    ->capture_default_str();
  sub->add_option("--size", o->size, "Grid size in voxels: N or X,Y,Z (default 128)");
  sub->add_option("--spacing", o->spacing, "Voxel spacing in mm: S or X,Y,Z (default 1)");
  sub->add_option("--scale", o->scale, "Isotropic scale of the shape")
    ->transform(smsm::InRange(smsm::range::Scale))
    ->capture_default_str();
  sub->add_option("--rotate", o->rotate, "Rotation of the shape in degrees about --rotate-axis through the origin")
    ->transform(smsm::InRange(smsm::range::Angle))
    ->capture_default_str();
  sub->add_option("--rotate-axis", o->rotateAxis, "Rotation axis X,Y,Z (default 1,0,0)");
  sub->add_option("--translate", o->translate, "Translation X,Y,Z in mm (default 0,0,0)");
  sub->add_option("--deform", o->deform, "Amplitude in mm of a smooth random deformation (0: none)")
    ->transform(smsm::InRange(smsm::range::Deformation))
    ->capture_default_str();
  o->defectOption =
    sub->add_option("--defect", o->defect, "lv: fraction of the wall in the perfusion defect, in [0, 0.99]")
      ->transform(smsm::InRange(smsm::range::DefectFraction));
  sub->add_option("--noise", o->noise, "Relative noise level (default: lv 0.1, cartilage 0.2)")
    ->transform(smsm::InRange(smsm::range::Noise));
  sub->add_option("--blur", o->blur, "Blur FWHM in mm (default: lv 8, cartilage 1; 0: none)")
    ->transform(smsm::InRange(smsm::range::Blur));
  o->gapsOption = sub->add_option("--gaps", o->gaps, "cartilage: number of unossified holes shown in the image only")
                    ->transform(smsm::InRange(smsm::range::Gaps));
  sub->callback([o, &global]() { RunPhantom(*o, global); });
});
