/*=========================================================================
 *
 *  StableMassSpringModels: smsm render, smsm render-slices
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmMultiStructure.h"
#include "smsmOptions.h"
#include "smsmOutputs.h"

#include "itkSMSMImageIO.h"
#include "itkSMSMRendering.h"
#include "itkStableMassSpringModelFileReader.h"
#include "itksys/SystemTools.hxx"

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <unistd.h>
#include <vector>

namespace
{
constexpr const char * UnderXvfbVariable = "SMSM_UNDER_XVFB";

struct RenderOptions
{
  std::string            input;
  std::string            colourBy{ "group" };
  CLI::Option *          labelOption{ nullptr };
  CLI::Option *          colourOption{ nullptr };
  CLI::Option *          surfaceOption{ nullptr };
  std::string            output;
  std::string            segmentation;
  std::string            reference;
  std::string            seriesUID;
  double                 label{ 0.0 };
  std::vector<double>    background;
  itk::SMSMRenderOptions render;
};

/** Full path of an executable found in PATH, or empty. */
std::string
FindInPath(const std::string & program)
{
  const char * path = std::getenv("PATH");
  if (path == nullptr)
  {
    return {};
  }
  std::vector<std::string> folders;
  itksys::SystemTools::Split(path, folders, ':');
  for (const std::string & folder : folders)
  {
    const std::string candidate = (folder.empty() ? std::string(".") : folder) + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0 && !itksys::SystemTools::FileIsDirectory(candidate))
    {
      return candidate;
    }
  }
  return {};
}

/** When no X display can be opened, runs this very command again under `xvfb-run -a` (never returns then);
 * throws when that is impossible. */
void
EnsureDisplay(const itk::SMSMRenderOptions & options, const smsm::GlobalOptions & global)
{
  std::string why;
  if (itk::SMSMRenderingDisplayAvailable(&why))
  {
    return;
  }
  if (std::getenv(UnderXvfbVariable) != nullptr)
  {
    itkGenericExceptionMacro("Cannot render: no X display even under xvfb-run (" << why
                                                                                 << "); is Xvfb working (Debian "
                                                                                    "packages xvfb and xauth)?");
  }
  const std::string xvfb = FindInPath("xvfb-run");
  if (xvfb.empty())
  {
    itkGenericExceptionMacro("Cannot render: no X display ("
                             << why
                             << ") and xvfb-run is not in PATH: run under xvfb-run (Debian package xvfb), e.g. "
                                "'xvfb-run -a smsm render ...', or set DISPLAY.");
  }
  // This process's own path and arguments, to run the same command under the virtual display.
  std::vector<char> self(4096, '\0');
  const ssize_t     length = ::readlink("/proc/self/exe", self.data(), self.size() - 1);
  std::ifstream     cmdline("/proc/self/cmdline", std::ios::binary);
  if (length <= 0 || !cmdline)
  {
    itkGenericExceptionMacro("Cannot render: no X display ("
                             << why << "), and this program cannot find its own command line to rerun itself "
                             << "under xvfb-run; run it as 'xvfb-run -a smsm render ...'.");
  }
  const std::string        text((std::istreambuf_iterator<char>(cmdline)), std::istreambuf_iterator<char>());
  std::vector<std::string> arguments;
  std::string              current;
  for (const char c : text)
  {
    if (c == '\0')
    {
      arguments.push_back(current);
      current.clear();
    }
    else
    {
      current += c;
    }
  }
  const std::string screen = "-screen 0 " + std::to_string(std::max(1280u, options.width + 16)) + "x" +
                             std::to_string(std::max(1024u, options.height + 16)) + "x24";
  std::vector<std::string> command{ xvfb, "-a", "-s", screen, std::string(self.data()) };
  command.insert(command.end(), arguments.begin() + (arguments.empty() ? 0 : 1), arguments.end());
  std::vector<char *> argv;
  for (std::string & a : command)
  {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  smsm::Verbose(global) << "no X display (" << why << "): running again under " << xvfb << "\n";
  std::cout.flush();
  std::cerr.flush();
  ::setenv(UnderXvfbVariable, "1", 1);
  ::execv(xvfb.c_str(), argv.data());
  itkGenericExceptionMacro("Cannot render: no X display (" << why << ") and running " << xvfb << " failed.");
}

void
ApplyBackground(RenderOptions & options)
{
  if (options.background.empty())
  {
    return;
  }
  for (std::size_t i = 0; i < 3; ++i)
  {
    const double c = options.background[i];
    options.render.background[i] = c > 1.0 ? c / 255.0 : c;
  }
}

/** The picture written: one line, or with --json its file, size and inputs; render-slices' also its slices per
 * view and the Dice it shows (absent inputs and Dice are null). */
void
PrintWritten(const RenderOptions &       options,
             const char *                inputName,
             const smsm::GlobalOptions & global,
             double                      dice = -1.0)
{
  if (global.json)
  {
    const auto fileOrNull = [](const std::string & file) {
      return file.empty() ? std::string("null") : smsm::JsonString(file);
    };
    std::ostream & out = smsm::Out(global, true);
    out << "{\"picture\": " << smsm::JsonString(options.output) << ", \"" << inputName
        << "\": " << smsm::JsonString(options.input);
    if (std::string(inputName) == "image")
    {
      out << ", \"segmentation\": " << fileOrNull(options.segmentation)
          << ", \"reference\": " << fileOrNull(options.reference) << ", \"slices\": " << options.render.slices
          << ", \"dice\": " << (dice >= 0.0 ? smsm::JsonNumber(dice) : std::string("null"));
    }
    out << ", \"width\": " << options.render.width << ", \"height\": " << options.render.height << "}" << std::endl;
    return;
  }
  smsm::Out(global) << "wrote " << options.output << " (" << options.render.width << " x " << options.render.height
                    << ")\n";
}

/** True when the input of render is a model (.vtp); anything else is read as a segmentation image. */
bool
IsModelFile(const std::string & path)
{
  return itksys::SystemTools::LowerCase(itksys::SystemTools::GetFilenameLastExtension(path)) == ".vtp";
}

/** What render drew: one line, or with --json its file, size, input and what it holds. */
void
PrintSurfaceWritten(const RenderOptions &             options,
                    bool                              model,
                    const itk::SMSMSurfaceRendering & drawn,
                    const std::vector<double> &       labels,
                    const smsm::GlobalOptions &       global)
{
  if (global.json)
  {
    std::ostream & out = smsm::Out(global, true);
    out << "{\"picture\": " << smsm::JsonString(options.output) << ", \"" << (model ? "model" : "segmentation")
        << "\": " << smsm::JsonString(options.input) << ", \"width\": " << options.render.width
        << ", \"height\": " << options.render.height << ", \"triangles\": " << drawn.triangles
        << ", \"drawn_triangles\": " << drawn.drawnTriangles;
    if (model)
    {
      out << ", \"colour_by\": " << smsm::JsonString(options.colourBy)
          << ", \"surface_only\": " << (options.render.surfaceOnly ? "true" : "false")
          << ", \"mass_glyphs\": " << (drawn.massGlyphs ? "true" : "false");
      if (options.render.colouring != itk::SMSMRenderOptions::Colouring::Group)
      {
        out << ", \"colour_range\": [" << smsm::JsonNumber(drawn.minimum) << ", " << smsm::JsonNumber(drawn.maximum)
            << "]";
      }
    }
    else
    {
      out << ", \"labels\": [";
      for (std::size_t i = 0; i < labels.size(); ++i)
      {
        out << (i ? ", " : "") << smsm::JsonNumber(labels[i]);
      }
      out << "]";
    }
    out << "}" << std::endl;
    return;
  }
  smsm::Out(global) << "wrote " << options.output << " (" << options.render.width << " x " << options.render.height
                    << ", " << drawn.triangles << " triangles";
  if (drawn.drawnTriangles != drawn.triangles)
  {
    smsm::Out(global) << ", " << drawn.drawnTriangles << " drawn";
  }
  if (!model)
  {
    smsm::Out(global) << ", " << labels.size() << (labels.size() == 1 ? " label" : " labels");
  }
  else if (options.render.colouring != itk::SMSMRenderOptions::Colouring::Group)
  {
    smsm::Out(global) << ", " << options.colourBy << " " << drawn.minimum << " to " << drawn.maximum;
  }
  smsm::Out(global) << ")\n";
}

void
RenderModel(RenderOptions & options, const smsm::GlobalOptions & global)
{
  ApplyBackground(options);
  const bool        model = IsModelFile(options.input);
  const std::string colourBy = itksys::SystemTools::LowerCase(options.colourBy);
  options.render.colouring = colourBy == "displacement" ? itk::SMSMRenderOptions::Colouring::Displacement
                             : colourBy == "quality"    ? itk::SMSMRenderOptions::Colouring::Quality
                                                        : itk::SMSMRenderOptions::Colouring::Group;
  // A colouring by value is drawn on the surface alone.
  options.render.surfaceOnly =
    options.render.surfaceOnly || options.render.colouring != itk::SMSMRenderOptions::Colouring::Group;
  if (model && options.labelOption->count() > 0)
  {
    throw CLI::ValidationError("--label", "draws one label of a segmentation image, not of a model (.vtp)");
  }
  if (!model && (options.colourOption->count() > 0 || options.surfaceOption->count() > 0))
  {
    throw CLI::ValidationError(options.colourOption->count() > 0 ? "--colour-by" : "--surface-only",
                               "applies to a model (.vtp); a segmentation is always drawn as its surfaces");
  }
  if (options.labelOption->count() > 0)
  {
    options.render.label = options.label;
  }
  // Read the input first: a bad file is reported without starting a virtual display.
  const auto declare = [&options, model](smsm::OutputTransaction & outputs) {
    outputs.AddInput(options.input, model ? "MODEL" : "SEGMENTATION");
    return outputs.AddOutput(options.output, smsm::FileKind::Png, "--output");
  };
  {
    // The output is checked before a virtual display is started (EnsureDisplay may rerun this command under
    // xvfb-run, which replaces this process: no temporary may be open then).
    smsm::OutputTransaction check("render");
    declare(check);
  }
  itk::StableMassSpringModel::Pointer modelData;
  itk::Image<float, 3>::Pointer       segmentation;
  if (model)
  {
    // A model of several structures is coloured by structure.
    modelData = itk::SMSMGroupedByStructure(*itk::ReadStableMassSpringModel(options.input));
  }
  else
  {
    segmentation =
      itk::SMSMReadImage<itk::Image<float, 3>>(options.input, options.seriesUID, global.allowIrregularSlices);
  }
  // Bad input is reported before a virtual display is started.
  if (model)
  {
    itk::SMSMCheckModelForRendering(*modelData, options.render);
  }
  else
  {
    itk::SMSMCheckSegmentationForRendering(segmentation, options.input, options.render);
  }
  EnsureDisplay(options.render, global);
  smsm::OutputTransaction   outputs("render");
  const std::string         pngFile = declare(outputs);
  itk::SMSMSurfaceRendering drawn;
  outputs.Write([&]() {
    drawn = model ? itk::RenderSMSMModel(*modelData, pngFile, options.render)
                  : itk::RenderSMSMSegmentation(segmentation, options.input, pngFile, options.render);
  });
  outputs.Commit();
  PrintSurfaceWritten(options, model, drawn, drawn.labels, global);
}

itk::Image<unsigned char, 3>::Pointer
ReadMask(const std::string & path, const smsm::GlobalOptions & global)
{
  using FloatImageType = itk::Image<float, 3>;
  using MaskType = itk::Image<unsigned char, 3>;
  FloatImageType::Pointer image = itk::SMSMReadImage<FloatImageType>(path, "", global.allowIrregularSlices);
  auto                    mask = MaskType::New();
  mask->CopyInformation(image);
  mask->SetRegions(image->GetLargestPossibleRegion());
  mask->Allocate();
  const std::size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    mask->GetBufferPointer()[i] = image->GetBufferPointer()[i] != 0.0f ? 1 : 0;
  }
  return mask;
}

void
RenderSlices(RenderOptions & options, const smsm::GlobalOptions & global)
{
  ApplyBackground(options);
  using FloatImageType = itk::Image<float, 3>;
  smsm::OutputTransaction outputs("render-slices");
  outputs.AddInput(options.input, "IMAGE");
  outputs.AddInput(options.segmentation, "--segmentation");
  outputs.AddInput(options.reference, "--reference");
  const std::string       pngFile = outputs.AddOutput(options.output, smsm::FileKind::Png, "--output");
  FloatImageType::Pointer image =
    itk::SMSMReadImage<FloatImageType>(options.input, options.seriesUID, global.allowIrregularSlices);
  itk::Image<unsigned char, 3>::Pointer segmentation;
  itk::Image<unsigned char, 3>::Pointer reference;
  if (!options.segmentation.empty())
  {
    segmentation = smsm::ReadSegmentationForSlices(options.segmentation, global, options.render.segmentationLabels);
  }
  if (!options.reference.empty())
  {
    reference = ReadMask(options.reference, global);
  }
  // The slices are composed in memory: no display needed.
  itk::SMSMSliceRendering drawn;
  outputs.Write([&]() { drawn = itk::RenderSMSMSlices(image, segmentation, reference, pngFile, options.render); });
  outputs.Commit();
  if (global.json)
  {
    PrintWritten(options, "image", global, drawn.dice);
    return;
  }
  smsm::Out(global) << "wrote " << options.output << " (" << options.render.width << " x " << options.render.height
                    << ", " << options.render.slices << (options.render.slices == 1 ? " slice" : " slices")
                    << " per view";
  if (drawn.dice >= 0.0)
  {
    smsm::Out(global) << ", Dice " << drawn.dice;
  }
  smsm::Out(global) << ")\n";
}

void
AddCommonOptions(CLI::App * sub, RenderOptions & options)
{
  sub->add_option("-o,--output", options.output, "PNG file to write")->required();
  sub->add_option("--width", options.render.width, "Width in pixels")
    ->capture_default_str()
    ->transform(smsm::InRange(smsm::range::PictureSize));
  sub->add_option("--height", options.render.height, "Height in pixels")
    ->capture_default_str()
    ->transform(smsm::InRange(smsm::range::PictureSize));
  sub->add_option("--title", options.render.title, "Text at the top of the picture");
  sub->add_option("--background", options.background, "Background colour R G B (0-1 or 0-255)")
    ->expected(3)
    ->transform(smsm::InRange(smsm::range::Colour));
}
} // namespace

SMSM_REGISTER_COMMAND(60, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       options = std::make_shared<RenderOptions>();
  CLI::App * sub = app.add_subcommand(
    "render",
    "Render a model or a segmentation to a PNG in 3D: a model's masses coloured by sensor group, springs and "
    "translucent faces, or its surface alone, coloured by displacement or quality; a segmentation's surfaces, "
    "one colour per label (uses an X display, or reruns itself under xvfb-run when there is none)");
  sub->add_option("INPUT", options->input, "Model file (.vtp), or a segmentation (any ITK image or a DICOM folder)")
    ->required();
  AddCommonOptions(sub, *options);
  options->surfaceOption = sub->add_flag(
    "--surface-only", options->render.surfaceOnly, "Models: the surface alone, without masses and springs");
  options->colourOption = sub
                            ->add_option("--colour-by,--color-by",
                                         options->colourBy,
                                         "Models: colour by sensor group, or colour the surface by each mass's "
                                         "displacement from the rest shape (mm) or by its quality (segmented models)")
                            ->capture_default_str()
                            ->check(CLI::IsMember({ "group", "displacement", "quality" }, CLI::ignore_case));
  options->labelOption =
    sub->add_option("--label", options->label, "Segmentations: draw label N only (default: every label)")
      ->transform(smsm::InRange(smsm::range::Label));
  sub->add_option("--series-uid", options->seriesUID, "DICOM series to read from an INPUT folder");
  sub->add_option("--view", options->render.view, "Named view: front, side, top or iso")
    ->capture_default_str()
    ->check(CLI::IsMember({ "front", "side", "top", "iso" }, CLI::ignore_case));
  sub->add_option("--azimuth", options->render.azimuth, "Further camera turn about the model's up axis (degrees)")
    ->transform(smsm::InRange(smsm::range::Angle));
  sub->add_option("--elevation", options->render.elevation, "Further camera tilt (degrees)")
    ->transform(smsm::InRange(smsm::range::Angle));
  sub->callback([options, &global]() { RenderModel(*options, global); });
});

SMSM_REGISTER_COMMAND(60, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto options = std::make_shared<RenderOptions>();
  options->render.width = 1200;
  options->render.height = 450;
  CLI::App * sub = app.add_subcommand("render-slices",
                                      "Write a PNG of three orthogonal slices of an image, with the outlines of a "
                                      "segmentation (green) and a reference (magenta); needs no display");
  sub->add_option("IMAGE", options->input, "Image (any ITK format or a DICOM folder)")->required();
  AddCommonOptions(sub, *options);
  sub->add_option("--segmentation", options->segmentation, "Segmentation whose outline is drawn in green");
  sub->add_option("--reference", options->reference, "Reference segmentation whose outline is drawn in magenta");
  sub->add_option("--series-uid", options->seriesUID, "DICOM series to read from an IMAGE folder");
  sub
    ->add_option("--slices",
                 options->render.slices,
                 "Slices per view: 1 shows the three views through the structure's centroid, more a mosaic with a "
                 "row per view and the slices spread through the structure")
    ->capture_default_str()
    ->check(CLI::Range(1u, itk::SMSMRenderOptions::MaximumSlices));
  sub->add_flag("!--no-zoom", options->render.zoom, "Show the whole image, not the structure with a margin");
  sub->callback([options, &global]() { RenderSlices(*options, global); });
});
