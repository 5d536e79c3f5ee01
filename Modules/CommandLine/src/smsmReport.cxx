/*=========================================================================
 *
 *  StableMassSpringModels: the HTML report of a segmentation
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmReport.h"

#include "itkSMSMFileWrite.h"
#include "itkSMSMImageIO.h"
#include "itkSMSMRendering.h"
#include "itkSMSMSegmentationMetrics.h"

#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkNearestNeighborInterpolateImageFunction.h"
#include "itkRegionOfInterestImageFilter.h"
#include "itkResampleImageFilter.h"
#include "itksys/SystemTools.hxx"

#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdlib.h>
#include <unistd.h>

namespace smsm
{
namespace
{
using FloatImageType = itk::Image<float, 3>;
using MaskType = itk::Image<unsigned char, 3>;

std::string
Base64(const std::string & bytes)
{
  static const char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string       out;
  out.reserve(4 * ((bytes.size() + 2) / 3));
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3)
  {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += { table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], table[v & 63] };
  }
  if (i + 1 == bytes.size())
  {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += { table[v >> 18], table[(v >> 12) & 63], '=', '=' };
  }
  else if (i + 2 == bytes.size())
  {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += { table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], '=' };
  }
  return out;
}

std::string
ReadBytes(const std::string & path, const std::string & what)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw CommandError("Cannot read " + what + " '" + path + "'.");
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

/** Text for HTML: &, <, >, " escaped. */
std::string
Html(const std::string & text)
{
  std::string out;
  for (const char c : text)
  {
    switch (c)
    {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/** Text that may sit inside a <script> element: "</script" (any case), which would end it early, becomes
 * "<\/script", the same in JSON strings and JavaScript. */
std::string
ScriptSafe(const std::string & text)
{
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i)
  {
    out += text[i];
    if (text[i] == '<' && i + 7 < text.size() && text[i + 1] == '/' &&
        itksys::SystemTools::LowerCase(text.substr(i + 2, 6)) == "script")
    {
      out += '\\';
    }
  }
  return out;
}

/** A temporary folder, removed with its files when it goes out of scope. */
class ScratchFolder
{
public:
  ScratchFolder()
  {
    const char *      tmp = std::getenv("TMPDIR");
    const std::string base = tmp != nullptr && *tmp != '\0' ? tmp : "/tmp";
    std::string       pattern = base + "/smsm-report-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr)
    {
      throw CommandError("Cannot make a temporary folder for the report in '" + base +
                         "'; set TMPDIR to a writable "
                         "folder.");
    }
    m_Path = pattern;
  }
  ~ScratchFolder() { itksys::SystemTools::RemoveADirectory(m_Path); }
  ScratchFolder(const ScratchFolder &) = delete;
  ScratchFolder &
  operator=(const ScratchFolder &) = delete;
  std::string
  File(const std::string & name) const
  {
    return m_Path + "/" + name;
  }

private:
  std::string m_Path;
};

/** The image region holding the masks' voxels with a margin of `margin` mm (the whole image without masks). */
FloatImageType::RegionType
ViewerRegion(const FloatImageType * image, const std::vector<const MaskType *> & masks, double margin)
{
  const FloatImageType::RegionType whole = image->GetLargestPossibleRegion();
  itk::Index<3>                    lo;
  itk::Index<3>                    hi;
  bool                             any = false;
  for (const MaskType * mask : masks)
  {
    if (mask == nullptr)
    {
      continue;
    }
    for (itk::ImageRegionConstIteratorWithIndex<MaskType> it(mask, mask->GetLargestPossibleRegion()); !it.IsAtEnd();
         ++it)
    {
      if (it.Get() == 0)
      {
        continue;
      }
      MaskType::PointType p;
      mask->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      itk::ContinuousIndex<double, 3> c;
      image->TransformPhysicalPointToContinuousIndex(p, c);
      for (unsigned int d = 0; d < 3; ++d)
      {
        const auto v = static_cast<itk::IndexValueType>(std::lround(c[d]));
        lo[d] = any ? std::min(lo[d], v) : v;
        hi[d] = any ? std::max(hi[d], v) : v;
      }
      any = true;
    }
  }
  if (!any)
  {
    return whole;
  }
  FloatImageType::RegionType region;
  for (unsigned int d = 0; d < 3; ++d)
  {
    const auto pad = static_cast<itk::IndexValueType>(std::ceil(margin / image->GetSpacing()[d]));
    const auto first = std::max(whole.GetIndex()[d], lo[d] - pad);
    const auto last = std::min<itk::IndexValueType>(
      whole.GetIndex()[d] + static_cast<itk::IndexValueType>(whole.GetSize()[d]) - 1, hi[d] + pad);
    if (last < first)
    {
      return whole; // the masks lie outside the image
    }
    region.SetIndex(d, first);
    region.SetSize(d, static_cast<itk::SizeValueType>(last - first + 1));
  }
  return region;
}

/** The mask on the grid of `grid` (nearest neighbour; 0 outside the mask's own grid). */
MaskType::Pointer
OnGrid(const MaskType * mask, const FloatImageType * grid)
{
  using ResampleType = itk::ResampleImageFilter<MaskType, MaskType>;
  auto resample = ResampleType::New();
  resample->SetInput(mask);
  resample->SetInterpolator(itk::NearestNeighborInterpolateImageFunction<MaskType, double>::New());
  resample->SetOutputParametersFromImage(grid);
  resample->SetDefaultPixelValue(0);
  resample->Update();
  return resample->GetOutput();
}

double
VolumeMillilitres(const MaskType * mask)
{
  std::size_t       count = 0;
  const std::size_t n = mask->GetBufferedRegion().GetNumberOfPixels();
  for (std::size_t i = 0; i < n; ++i)
  {
    count += mask->GetBufferPointer()[i] != 0;
  }
  const auto & s = mask->GetSpacing();
  return count * s[0] * s[1] * s[2] / 1000.0;
}

std::string
Number(double value, int digits)
{
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

const char * const Style = R"(
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1240px; color: #222; }
h1 { font-size: 1.4em; margin-bottom: 0.2em; }
h2 { font-size: 1.1em; margin-top: 1.4em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.4em 0; }
td, th { padding: 2px 10px 2px 0; text-align: left; vertical-align: top; }
th { font-weight: normal; color: #555; }
.review { background: #fde2e0; border: 1px solid #e0908a; padding: 0.5em 0.8em; }
.trusted { background: #e3f4e1; border: 1px solid #94c98d; padding: 0.5em 0.8em; }
.warnings li { color: #8a4b00; }
#viewer { width: 100%; height: 560px; background: #000; }
#viewer canvas { width: 100%; height: 100%; display: block; }
img { max-width: 100%; }
.note { color: #666; font-size: 0.9em; }
)";

// Fills the summary tables from the embedded JSON of `smsm segment --json`; everything else on the page is static.
const char * const SummaryScript = R"(
(function () {
  var element = document.getElementById('summary-json');
  if (!element) { return; }
  var s = JSON.parse(element.textContent);
  function row(table, name, value) {
    if (value === undefined || value === null || value === '') { return; }
    var tr = document.createElement('tr');
    var th = document.createElement('th'); th.textContent = name;
    var td = document.createElement('td'); td.textContent = value;
    tr.appendChild(th); tr.appendChild(td); table.appendChild(tr);
  }
  function fixed(v, d) { return typeof v === 'number' ? v.toFixed(d) : v; }
  var q = s.quality || {};
  var verdict = document.getElementById('verdict');
  if (q.score !== undefined) {
    verdict.className = q.review ? 'review' : 'trusted';
    verdict.textContent = (q.review ? 'Review this result: ' : 'Quality ') + 'score ' + fixed(q.score, 2) +
      ' (review below ' + fixed(q.review_threshold, 2) + ')' + (q.reasons && q.reasons.length ? ': ' +
      q.reasons.join('; ') : '') + '.';
  }
  var t = document.getElementById('quality-table');
  row(t, 'status', s.status);
  row(t, 'iterations', s.iterations);
  row(t, 'confident contour share', fixed(q.confident_contour_share, 2));
  row(t, 'strain', fixed(q.strain, 3));
  row(t, 'scale change (|ln|)', fixed(q.scale_change, 3));
  row(t, 'drift (of the RMS radius)', fixed(q.drift, 3));
  row(t, 'anatomy match (nats)', fixed(q.anatomy_match, 3));
  row(t, 'model fidelity (Dice)', fixed(q.model_fidelity, 3));
  var p = s.automatic_placement || {};
  var pt = document.getElementById('placement-table');
  row(pt, 'placement', s.placement);
  row(pt, 'trusted', p.trusted === undefined ? undefined : String(p.trusted));
  row(pt, 'fallback', p.fallback);
  row(pt, 'mutual information', p.mutual_information !== undefined ? fixed(p.mutual_information, 3) :
    (p.metric !== undefined ? fixed(-p.metric, 3) : undefined));
  row(pt, 'scale', fixed(p.scale, 3));
  row(pt, 'rotation (degrees)', fixed(p.rotation_degrees, 1));
  row(pt, 'centre shift (mm)', fixed(p.centre_shift_mm, 1));
  row(pt, 'overlap with the image', fixed(p.overlap, 2));
  row(pt, 'placement time (s)', fixed(p.seconds, 2));
  row(pt, 'segmentation time (s)', fixed(s.seconds, 2));
  var w = s.warnings;
  var list = document.getElementById('warnings');
  var items = Array.isArray(w) ? w : (w ? String(w).split('\n') : []);
  items.filter(function (x) { return x; }).forEach(function (x) {
    var li = document.createElement('li'); li.textContent = x; list.appendChild(li);
  });
  if (!list.children.length) { var li = document.createElement('li'); li.textContent = 'none'; list.appendChild(li); }
})();
)";

// Starts NiiVue on the embedded volumes, then records on <body> what happened, for the browser test:
// data-viewer ("drawn" or "failed"), data-overlay-pixels (pixels of the outline colours in the first frame) and
// data-resources (resources loaded from anywhere but the page itself).
const char * const ViewerScript = R"(
(async function () {
  var body = document.body;
  try {
    var nv = new niivue.Niivue({ backColor: [0, 0, 0, 1], show3Dcrosshair: true, isOrientCube: true,
      isRuler: true, isRadiologicalConvention: true, crosshairColor: [1, 0.85, 0, 1], crosshairWidth: 1, dragAndDropEnabled: false, multiplanarShowRender: niivue.SHOW_RENDER.ALWAYS,
      logLevel: 'error' });
    await nv.attachTo('viewer-canvas');
    var volumes = JSON.parse(document.getElementById('volumes-json').textContent);
    for (var i = 0; i < volumes.length; ++i) {
      var v = volumes[i];
      var image = await niivue.NVImage.loadFromBase64({ base64: document.getElementById(v.element).textContent.trim(),
        name: v.name, colormap: v.colormap, opacity: v.opacity, cal_min: v.cal_min, cal_max: v.cal_max });
      nv.addVolume(image);
    }
    nv.setSliceType(nv.sliceTypeMultiplanar);
    nv.setRenderAzimuthElevation(120, 15);
    nv.drawScene();
    var gl = nv.gl, w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    var pixels = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    var overlay = 0;
    for (var k = 0; k < pixels.length; k += 4) {
      var r = pixels[k], g = pixels[k + 1], b = pixels[k + 2];
      if ((g > r + 50 && g > b + 50) || (r > g + 50 && r > b + 50)) { ++overlay; }
    }
    body.dataset.overlayPixels = overlay;
    body.dataset.viewer = 'drawn';
  } catch (error) {
    body.dataset.viewer = 'failed';
    document.getElementById('viewer-status').textContent = 'The viewer could not start (' + error +
      '); the static pictures below show the result.';
  }
  body.dataset.resources = performance.getEntriesByType('resource').filter(function (e) {
    return !/^(data|blob):/.test(e.name);
  }).length;
})();
)";
} // namespace

std::string
NiiVueBundle(const std::string & requested)
{
  if (!requested.empty())
  {
    if (!itksys::SystemTools::FileExists(requested, true))
    {
      throw CommandError("Cannot read the NiiVue bundle '" + requested +
                         "': " + itk::SMSMUnreadableFileReason(requested) +
                         "; give niivue.umd.js from the npm package @niivue/niivue (dist/), or leave --niivue out "
                         "for a report with static pictures only.");
    }
    return requested;
  }
  std::vector<std::string> candidates;
  if (const char * environment = std::getenv("SMSM_NIIVUE"))
  {
    candidates.emplace_back(environment);
  }
#ifdef SMSM_NIIVUE_BUILD_BUNDLE
  candidates.emplace_back(SMSM_NIIVUE_BUILD_BUNDLE);
#endif
  const std::string program = itksys::SystemTools::GetRealPath("/proc/self/exe");
  if (!program.empty())
  {
    candidates.push_back(itksys::SystemTools::GetFilenamePath(itksys::SystemTools::GetFilenamePath(program)) +
                         "/share/StableMassSpringModels/niivue.umd.js");
  }
  for (const std::string & candidate : candidates)
  {
    if (!candidate.empty() && itksys::SystemTools::FileExists(candidate, true))
    {
      return candidate;
    }
  }
  return {};
}

bool
WriteReport(const ReportInputs & inputs, const std::string & htmlFile, const GlobalOptions & global)
{
  const FloatImageType::Pointer image =
    itk::SMSMReadImage<FloatImageType>(inputs.image, inputs.seriesUID, global.allowIrregularSlices);
  const auto readMask = [&](const std::string & path) -> MaskType::Pointer {
    if (path.empty())
    {
      return nullptr;
    }
    return itk::SMSMNonZeroMask(itk::SMSMReadImage<FloatImageType>(path, "", global.allowIrregularSlices));
  };
  const MaskType::Pointer segmentation = readMask(inputs.segmentation);
  const MaskType::Pointer reference = readMask(inputs.reference);
  const std::string       bundle = NiiVueBundle(inputs.niivue);
  ScratchFolder           scratch;

  // Static pictures: the three views through the centroid, and a mosaic of five slices per view.
  itk::SMSMRenderOptions views;
  views.width = 1200;
  views.height = 450;
  views.background = { { 1.0, 1.0, 1.0 } };
  const itk::SMSMSliceRendering drawn =
    itk::RenderSMSMSlices(image, segmentation, reference, scratch.File("views.png"), views);
  itk::SMSMRenderOptions mosaic = views;
  mosaic.height = 820;
  mosaic.slices = 5;
  itk::RenderSMSMSlices(image, segmentation, reference, scratch.File("mosaic.png"), mosaic);

  // Measures.
  std::ostringstream measures;
  const auto         spacing = image->GetSpacing();
  const auto         size = image->GetLargestPossibleRegion().GetSize();
  measures << "<tr><th>image</th><td>" << Html(inputs.image) << ": " << size[0] << " x " << size[1] << " x " << size[2]
           << " voxels of " << Number(spacing[0], 3) << " x " << Number(spacing[1], 3) << " x " << Number(spacing[2], 3)
           << " mm</td></tr>\n";
  if (segmentation)
  {
    measures << "<tr><th>segmentation</th><td>" << Html(inputs.segmentation) << ": "
             << Number(VolumeMillilitres(segmentation), 3) << " mL</td></tr>\n";
  }
  if (reference)
  {
    measures << "<tr><th>reference</th><td>" << Html(inputs.reference) << ": "
             << Number(VolumeMillilitres(reference), 3) << " mL</td></tr>\n";
  }
  if (segmentation && reference)
  {
    try
    {
      const itk::SMSMSegmentationMetrics m = itk::ComputeSMSMSegmentationMetrics(reference, segmentation);
      measures << "<tr><th>Dice</th><td>" << Number(m.dice, 4) << "</td></tr>\n<tr><th>95% Hausdorff</th><td>"
               << Number(m.hausdorff95, 2) << " mm</td></tr>\n<tr><th>mean surface distance</th><td>"
               << Number(m.meanSurfaceDistance, 2) << " mm</td></tr>\n";
    }
    catch (const itk::ExceptionObject &)
    {
      // Masks on different grids: the Dice of the pictures, on the segmentation's grid.
      measures << "<tr><th>Dice</th><td>" << Number(drawn.dice, 4)
               << " (the reference sampled on the segmentation's grid)</td></tr>\n";
    }
  }

  // The viewer's volumes: the image around the structure (40 mm margin) and the masks on its grid.
  std::ostringstream volumes;
  std::ostringstream volumeData;
  const bool         viewer = !bundle.empty();
  if (viewer)
  {
    const auto region = ViewerRegion(image, { segmentation.GetPointer(), reference.GetPointer() }, 40.0);
    using CropType = itk::RegionOfInterestImageFilter<FloatImageType, FloatImageType>;
    auto crop = CropType::New();
    crop->SetInput(image);
    crop->SetRegionOfInterest(region);
    crop->Update();
    const FloatImageType::Pointer cropped = crop->GetOutput();
    itk::SMSMWriteImage(cropped.GetPointer(), scratch.File("image.nii.gz"));
    volumes << "[{\"element\": \"volume-image\", \"name\": \"image.nii.gz\", \"colormap\": \"gray\", \"opacity\": 1}";
    volumeData << "<script type=\"application/octet-stream\" id=\"volume-image\">"
               << Base64(ReadBytes(scratch.File("image.nii.gz"), "the report's image")) << "</script>\n";
    const std::pair<MaskType *, const char *> masks[2] = { { reference.GetPointer(), "red" },
                                                           { segmentation.GetPointer(), "green" } };
    for (const auto & entry : masks)
    {
      if (entry.first == nullptr)
      {
        continue;
      }
      const std::string name = entry.first == segmentation.GetPointer() ? "segmentation" : "reference";
      itk::SMSMWriteImage(OnGrid(entry.first, cropped).GetPointer(), scratch.File(name + ".nii.gz"));
      volumes << ", {\"element\": \"volume-" << name << "\", \"name\": \"" << name << ".nii.gz\", \"colormap\": \""
              << entry.second << "\", \"opacity\": 0.5, \"cal_min\": 0, \"cal_max\": 1}";
      volumeData << "<script type=\"application/octet-stream\" id=\"volume-" << name << "\">"
                 << Base64(ReadBytes(scratch.File(name + ".nii.gz"), "the report's " + name)) << "</script>\n";
    }
    volumes << "]";
  }

  const std::string  title = inputs.title.empty() ? "Segmentation of " + inputs.image : inputs.title;
  std::ostringstream page;
  page << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << Html(title)
       << "</title>\n<style>" << Style << "</style>\n</head>\n<body>\n<h1>" << Html(title) << "</h1>\n"
       << "<p class=\"note\">Written by smsm " << SMSM_VERSION
       << ". Everything on this page is in this file: it opens offline.</p>\n";
  page << "<div id=\"verdict\">"
       << (inputs.summary.empty() ? "No segmentation summary was given (smsm segment --json): no quality score."
                                  : "The quality score needs JavaScript; the summary is below.")
       << "</div>\n";
  page << "<h2>Viewer</h2>\n";
  if (viewer)
  {
    page << "<p class=\"note\" id=\"viewer-status\">Image around the structure (40 mm margin), segmentation in "
            "green, reference in red; three planes in the radiological convention (as the pictures below) and 3D. Drag "
            "to move the crosshair, right-drag to zoom.</p>\n"
         << "<div id=\"viewer\"><canvas id=\"viewer-canvas\"></canvas></div>\n";
  }
  else
  {
    page << "<p class=\"note\" id=\"viewer-status\">No interactive viewer: this smsm was built without NiiVue "
            "(give --niivue niivue.umd.js from the npm package @niivue/niivue). The pictures below show the "
            "result.</p>\n";
  }
  page << "<h2>Quality</h2>\n<table id=\"quality-table\"></table>\n<h2>Placement and time</h2>\n"
       << "<table id=\"placement-table\"></table>\n<h2>Measures</h2>\n<table>\n"
       << measures.str() << "</table>\n<h2>Warnings</h2>\n<ul class=\"warnings\" id=\"warnings\"></ul>\n";
  page << "<h2>Slices</h2>\n<p class=\"note\">Segmentation green, reference magenta; radiological convention "
          "(the patient's right on the left), positions in LPS mm.</p>\n"
       << "<img alt=\"three views\" src=\"data:image/png;base64,"
       << Base64(ReadBytes(scratch.File("views.png"), "the report's picture")) << "\">\n"
       << "<img alt=\"mosaic\" src=\"data:image/png;base64,"
       << Base64(ReadBytes(scratch.File("mosaic.png"), "the report's picture")) << "\">\n";
  if (!inputs.summary.empty())
  {
    page << "<h2>Summary (smsm segment --json)</h2>\n<pre id=\"summary-text\">" << Html(inputs.summary)
         << "</pre>\n<script type=\"application/json\" id=\"summary-json\">" << ScriptSafe(inputs.summary)
         << "</script>\n";
  }
  page << "<script>" << SummaryScript << "</script>\n";
  if (viewer)
  {
    page << "<script type=\"application/json\" id=\"volumes-json\">" << volumes.str() << "</script>\n"
         << volumeData.str() << "<script>" << ScriptSafe(ReadBytes(bundle, "the NiiVue bundle")) << "</script>\n"
         << "<script>" << ViewerScript << "</script>\n";
  }
  page << "</body>\n</html>\n";
  itk::SMSMWriteFileContents(htmlFile, page.str(), "the report");
  return viewer;
}

} // namespace smsm
