/*=========================================================================
 *
 *  StableMassSpringModels: smsm report
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmCommand.h"
#include "smsmOutputs.h"
#include "smsmReport.h"

#include <fstream>
#include <memory>
#include <sstream>

namespace
{
struct ReportOptions
{
  smsm::ReportInputs inputs;
  std::string        summaryFile;
  std::string        output;
};

void
Report(ReportOptions & options, const smsm::GlobalOptions & global)
{
  smsm::OutputTransaction outputs("report");
  outputs.AddInput(options.inputs.image, "IMAGE");
  outputs.AddInput(options.inputs.segmentation, "--segmentation");
  outputs.AddInput(options.inputs.reference, "--reference");
  outputs.AddInput(options.summaryFile, "--summary");
  const std::string html = outputs.AddOutput(options.output, smsm::FileKind::Html, "--output");
  if (!options.summaryFile.empty())
  {
    std::ifstream      in(options.summaryFile, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    options.inputs.summary = text.str();
    const auto first = options.inputs.summary.find_first_not_of(" \t\r\n");
    if (!in || first == std::string::npos || options.inputs.summary[first] != '{')
    {
      throw smsm::CommandError("The summary '" + options.summaryFile +
                               "' is not the JSON of smsm segment --json "
                               "(it does not start with '{'); write it with: smsm segment ... --json > " +
                               options.summaryFile);
    }
  }
  bool viewer = false;
  outputs.Write([&]() { viewer = smsm::WriteReport(options.inputs, html, global); });
  outputs.Commit();
  smsm::Out(global) << "wrote " << options.output
                    << (viewer ? " (with the NiiVue viewer)" : " (static pictures only: no NiiVue bundle)") << "\n";
}
} // namespace

SMSM_REGISTER_COMMAND(65, [](CLI::App & app, const smsm::GlobalOptions & global) {
  auto       options = std::make_shared<ReportOptions>();
  CLI::App * sub = app.add_subcommand(
    "report",
    "Write one self-contained HTML page about a segmentation: its quality score and placement (from segment's "
    "JSON), volumes, Dice against a reference, warnings, slice mosaics and an interactive viewer (NiiVue)");
  sub->add_option("IMAGE", options->inputs.image, "Image (any ITK format or a DICOM folder)")->required();
  sub->add_option("--segmentation", options->inputs.segmentation, "Segmentation (green)")->required();
  sub->add_option("--reference", options->inputs.reference, "Reference segmentation (magenta, red in the viewer)");
  sub->add_option("--summary", options->summaryFile, "The JSON that smsm segment --json printed for this result");
  sub->add_option("--title", options->inputs.title, "Title of the page");
  sub->add_option("--niivue",
                  options->inputs.niivue,
                  "NiiVue's niivue.umd.js (npm package @niivue/niivue) for the viewer; default: $SMSM_NIIVUE, the "
                  "one the build fetched, or the installed one");
  sub->add_option("--series-uid", options->inputs.seriesUID, "DICOM series to read from an IMAGE folder");
  sub->add_option("-o,--output", options->output, "HTML file to write")->required();
  sub->callback([options, &global]() { Report(*options, global); });
});
