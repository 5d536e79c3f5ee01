/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMRendering.h"

#include "itkSMSMFileWrite.h"
#include "itkSMSMSegmentationMetrics.h"

#include "itkContinuousIndex.h"
#include "itkImageRegionConstIteratorWithIndex.h"
#include "itkLinearInterpolateImageFunction.h"
#include "itkMacro.h"
#include "itksys/SystemTools.hxx"
#include "vnl/algo/vnl_determinant.h"
#include "vnl/algo/vnl_svd.h"

#include <vtkActor.h>
#include <vtkBinnedDecimation.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCoordinate.h>
#include <vtkDiscreteFlyingEdges3D.h>
#include <vtkDoubleArray.h>
#include <vtkFreeTypeTools.h>
#include <vtkGlyph3D.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkOutputWindow.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <dlfcn.h>
#include <iomanip>
#include <limits>
#include <sstream>
#include <vector>

namespace itk
{
namespace
{
using ModelType = StableMassSpringModel;
using Colour = std::array<unsigned char, 3>;

const Colour LinkColour{ { 128, 128, 128 } };
const Colour SegmentationColour{ { 0, 220, 0 } };
const Colour ReferenceColour{ { 230, 0, 230 } };

void
CheckSize(const SMSMRenderOptions & options)
{
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192)
  {
    itkGenericExceptionMacro("Cannot render a picture of " << options.width << " x " << options.height
                                                           << " pixels: width and height must be 16 to 8192.");
  }
}

void
CheckWritable(const std::string & pngFile)
{
  if (pngFile.empty())
  {
    itkGenericExceptionMacro("No PNG file name given to render into.");
  }
  const std::string directory = itksys::SystemTools::GetFilenamePath(pngFile);
  if (!directory.empty() && !itksys::SystemTools::FileIsDirectory(directory))
  {
    itkGenericExceptionMacro("Cannot write '" << pngFile << "': the folder '" << directory << "' does not exist.");
  }
}

/** Writes a VTK picture as a PNG file. VTK's PNG writer does not check its writes, so it encodes into memory and
 * SMSMWriteFileContents writes the file (complete or not at all, with the cause of a failure). */
void
WritePNGImage(vtkImageData * image, const std::string & file)
{
  vtkNew<vtkPNGWriter> writer;
  writer->WriteToMemoryOn();
  writer->SetInputData(image);
  writer->Write();
  vtkUnsignedCharArray * bytes = writer->GetResult();
  if (writer->GetErrorCode() != 0 || bytes == nullptr || bytes->GetNumberOfValues() == 0)
  {
    itkGenericExceptionMacro("Cannot write the PNG file '" << file << "': VTK could not encode the picture.");
  }
  SMSMWriteFileContents(
    file, bytes->GetPointer(0), static_cast<std::size_t>(bytes->GetNumberOfValues()), "the PNG file");
}

/** Writes RGB bytes (rows top to bottom) as PNG. */
void
WritePNG(const std::vector<unsigned char> & rgb, unsigned int width, unsigned int height, const std::string & file)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(static_cast<int>(width), static_cast<int>(height), 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto * out = static_cast<unsigned char *>(image->GetScalarPointer());
  // VTK images start at the bottom row.
  for (unsigned int y = 0; y < height; ++y)
  {
    std::copy_n(&rgb[3 * static_cast<std::size_t>(width) * (height - 1 - y)],
                3 * width,
                out + 3 * static_cast<std::size_t>(width) * y);
  }
  WritePNGImage(image, file);
}

/** Draws text with FreeType (no OpenGL) into an RGB canvas, top-left corner at (x, y). Returns the width. */
int
DrawText(std::vector<unsigned char> & canvas,
         unsigned int                 width,
         unsigned int                 height,
         int                          x,
         int                          y,
         const std::string &          text,
         int                          fontSize,
         const Colour &               colour)
{
  if (text.empty())
  {
    return 0;
  }
  vtkNew<vtkTextProperty> property;
  property->SetFontSize(fontSize);
  property->SetFontFamilyToArial();
  property->SetColor(colour[0] / 255.0, colour[1] / 255.0, colour[2] / 255.0);
  property->SetJustificationToLeft();
  property->SetVerticalJustificationToBottom();
  vtkNew<vtkImageData> glyphs;
  int                  dims[2] = { 0, 0 };
  vtkFreeTypeTools *   tools = vtkFreeTypeTools::GetInstance();
  tools->ScaleToPowerTwoOff();
  if (!tools->RenderString(property, text, 72, glyphs, dims))
  {
    return 0;
  }
  int extent[6];
  glyphs->GetExtent(extent);
  for (int gy = 0; gy < dims[1]; ++gy)
  {
    for (int gx = 0; gx < dims[0]; ++gx)
    {
      const int cx = x + gx;
      const int cy = y + (dims[1] - 1 - gy);
      if (cx < 0 || cy < 0 || cx >= static_cast<int>(width) || cy >= static_cast<int>(height))
      {
        continue;
      }
      const int ix = extent[0] + gx;
      const int iy = extent[2] + gy;
      if (ix > extent[1] || iy > extent[3])
      {
        continue;
      }
      const auto *    texel = static_cast<const unsigned char *>(glyphs->GetScalarPointer(ix, iy, 0));
      const double    alpha = texel[3] / 255.0;
      unsigned char * pixel = &canvas[3 * (static_cast<std::size_t>(cy) * width + cx)];
      for (int c = 0; c < 3; ++c)
      {
        pixel[c] = static_cast<unsigned char>(std::lround((1.0 - alpha) * pixel[c] + alpha * texel[c]));
      }
    }
  }
  return dims[0];
}

Colour
TextColourOn(const std::array<double, 3> & background)
{
  const double luminance = 0.299 * background[0] + 0.587 * background[1] + 0.114 * background[2];
  return luminance > 0.5 ? Colour{ { 0, 0, 0 } } : Colour{ { 255, 255, 255 } };
}

Colour
BackgroundBytes(const std::array<double, 3> & background)
{
  Colour c;
  for (int i = 0; i < 3; ++i)
  {
    c[i] = static_cast<unsigned char>(std::lround(255.0 * std::min(1.0, std::max(0.0, background[i]))));
  }
  return c;
}

using OpenDisplayFunction = void * (*)(const char *);
using CloseDisplayFunction = int (*)(void *);
} // namespace

std::array<unsigned char, 3>
SMSMGroupColour(unsigned int group)
{
  static const Colour    palette[] = { { { 31, 119, 180 } }, { { 255, 127, 14 } },  { { 44, 160, 44 } },
                                       { { 214, 39, 40 } },  { { 148, 103, 189 } }, { { 23, 190, 207 } },
                                       { { 188, 189, 34 } }, { { 227, 119, 194 } }, { { 140, 86, 75 } } };
  constexpr unsigned int paletteSize = sizeof(palette) / sizeof(palette[0]);
  if (group < paletteSize)
  {
    return palette[group];
  }
  // Further groups: hues spread by the golden angle, full saturation.
  const double hue = std::fmod(group * 137.50776405, 360.0) / 60.0;
  const double x = 1.0 - std::abs(std::fmod(hue, 2.0) - 1.0);
  double       r = 0, g = 0, b = 0;
  switch (static_cast<int>(hue))
  {
    case 0:
      r = 1, g = x;
      break;
    case 1:
      r = x, g = 1;
      break;
    case 2:
      g = 1, b = x;
      break;
    case 3:
      g = x, b = 1;
      break;
    case 4:
      r = x, b = 1;
      break;
    default:
      r = 1, b = x;
  }
  return Colour{ { static_cast<unsigned char>(40 + 200 * r),
                   static_cast<unsigned char>(40 + 200 * g),
                   static_cast<unsigned char>(40 + 200 * b) } };
}

namespace
{
/** A connection to the X server, opened through libX11 looked up at run time (VTK loads it already; this keeps
 * X11 out of the module's link line). Xvfb resets itself whenever its last client disconnects and refuses
 * connections for a moment, so opening is retried for up to two seconds. */
class XDisplayConnection
{
public:
  XDisplayConnection()
  {
    const char * display = std::getenv("DISPLAY");
    if (display == nullptr || display[0] == '\0')
    {
      m_Reason = "the DISPLAY environment variable is not set";
      return;
    }
    m_Library = ::dlopen("libX11.so.6", RTLD_LAZY | RTLD_LOCAL);
    if (m_Library == nullptr)
    {
      m_Reason = "libX11.so.6 cannot be loaded";
      return;
    }
    auto openDisplay = reinterpret_cast<OpenDisplayFunction>(::dlsym(m_Library, "XOpenDisplay"));
    m_Close = reinterpret_cast<CloseDisplayFunction>(::dlsym(m_Library, "XCloseDisplay"));
    if (openDisplay == nullptr || m_Close == nullptr)
    {
      m_Reason = "libX11.so.6 lacks XOpenDisplay";
      return;
    }
    for (int attempt = 0; attempt < 20 && m_Display == nullptr; ++attempt)
    {
      if (attempt > 0)
      {
        itksys::SystemTools::Delay(100);
      }
      m_Display = openDisplay(nullptr);
    }
    if (m_Display == nullptr)
    {
      m_Reason = std::string("the X display '") + display + "' cannot be opened";
    }
  }
  ~XDisplayConnection()
  {
    if (m_Display != nullptr)
    {
      m_Close(m_Display);
    }
    if (m_Library != nullptr)
    {
      ::dlclose(m_Library);
    }
  }
  XDisplayConnection(const XDisplayConnection &) = delete;
  XDisplayConnection &
  operator=(const XDisplayConnection &) = delete;
  void *
  Get() const
  {
    return m_Display;
  }
  const std::string &
  Reason() const
  {
    return m_Reason;
  }

private:
  void *               m_Library{ nullptr };
  void *               m_Display{ nullptr };
  CloseDisplayFunction m_Close{ nullptr };
  std::string          m_Reason;
};
} // namespace

bool
SMSMRenderingDisplayAvailable(std::string * reason)
{
  const XDisplayConnection connection;
  if (connection.Get() == nullptr && reason != nullptr)
  {
    *reason = connection.Reason();
  }
  return connection.Get() != nullptr;
}

namespace
{
using Vector3 = std::array<double, 3>;

/** Each mass's distance (mm) from its place in the rest shape, after the best rigid fit of the rest shape onto the
 * masses. The rest shape is what the springs' rest vectors L_ij d_ij describe: the least-squares solution of
 * X_j - X_i = L_ij d_ij, found by Jacobi-preconditioned conjugate gradients on the springs' graph Laplacian from the
 * current positions (which keeps each connected component's centroid); the rigid fit is Kabsch's (vnl_svd). */
std::vector<double>
DisplacementFromRest(const ModelType & model)
{
  const std::size_t    n = model.GetNumberOfMasses();
  const auto &         masses = model.GetMasses();
  std::vector<Vector3> x(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    x[i] = { masses[i].position[0], masses[i].position[1], masses[i].position[2] };
  }
  std::vector<double>  degree(n, 0.0);
  std::vector<Vector3> b(n, Vector3{ 0, 0, 0 });
  for (const ModelType::Spring & s : model.GetSprings())
  {
    degree[s.first] += 1.0;
    degree[s.second] += 1.0;
    for (unsigned int a = 0; a < 3; ++a)
    {
      b[s.second][a] += s.restLength * s.restDirection[a];
      b[s.first][a] -= s.restLength * s.restDirection[a];
    }
  }
  const auto apply = [&](const std::vector<Vector3> & v, std::vector<Vector3> & out) {
    for (std::size_t i = 0; i < n; ++i)
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        out[i][a] = degree[i] * v[i][a];
      }
    }
    for (const ModelType::Spring & s : model.GetSprings())
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        out[s.first][a] -= v[s.second][a];
        out[s.second][a] -= v[s.first][a];
      }
    }
  };
  const auto dot = [n](const std::vector<Vector3> & u, const std::vector<Vector3> & v) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
      sum += u[i][0] * v[i][0] + u[i][1] * v[i][1] + u[i][2] * v[i][2];
    }
    return sum;
  };
  std::vector<Vector3> rest = x;
  std::vector<Vector3> r(n), z(n), p(n), q(n);
  apply(rest, q);
  for (std::size_t i = 0; i < n; ++i)
  {
    for (unsigned int a = 0; a < 3; ++a)
    {
      r[i][a] = b[i][a] - q[i][a];
      z[i][a] = degree[i] > 0.0 ? r[i][a] / degree[i] : 0.0;
    }
  }
  p = z;
  double       rz = dot(r, z);
  const double bb = std::max(dot(b, b), 1e-30);
  for (std::size_t iteration = 0; iteration < 2000 && dot(r, r) > 1e-20 * bb; ++iteration)
  {
    apply(p, q);
    const double pq = dot(p, q);
    if (!(pq > 0.0))
    {
      break;
    }
    const double alpha = rz / pq;
    for (std::size_t i = 0; i < n; ++i)
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        rest[i][a] += alpha * p[i][a];
        r[i][a] -= alpha * q[i][a];
        z[i][a] = degree[i] > 0.0 ? r[i][a] / degree[i] : 0.0;
      }
    }
    const double next = dot(r, z);
    const double beta = next / rz;
    rz = next;
    for (std::size_t i = 0; i < n; ++i)
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        p[i][a] = z[i][a] + beta * p[i][a];
      }
    }
  }
  // Kabsch: the rotation R maximising trace(R^T H), H = sum (x_i - c_x)(X_i - c_X)^T.
  Vector3 cx{ 0, 0, 0 };
  Vector3 cr{ 0, 0, 0 };
  for (std::size_t i = 0; i < n; ++i)
  {
    for (unsigned int a = 0; a < 3; ++a)
    {
      cx[a] += x[i][a] / static_cast<double>(n);
      cr[a] += rest[i][a] / static_cast<double>(n);
    }
  }
  vnl_matrix<double> H(3, 3, 0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    for (unsigned int a = 0; a < 3; ++a)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        H(a, c) += (x[i][a] - cx[a]) * (rest[i][c] - cr[c]);
      }
    }
  }
  const vnl_svd<double> svd(H);
  vnl_matrix<double>    D(3, 3);
  D.set_identity();
  if (vnl_determinant(svd.U() * svd.V().transpose()) < 0.0)
  {
    D(2, 2) = -1.0;
  }
  const vnl_matrix<double> R = svd.U() * D * svd.V().transpose();
  std::vector<double>      displacement(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    double sum = 0.0;
    for (unsigned int a = 0; a < 3; ++a)
    {
      double fitted = cx[a];
      for (unsigned int c = 0; c < 3; ++c)
      {
        fitted += R(a, c) * (rest[i][c] - cr[c]);
      }
      sum += (x[i][a] - fitted) * (x[i][a] - fitted);
    }
    displacement[i] = std::sqrt(sum);
  }
  return displacement;
}

/** A surface of more than SMSMDisplayTriangleLimit triangles merged for display by point binning, with bins of
 * about two pixels of the picture (a point of the input kept per bin, with its point and cell data). */
vtkSmartPointer<vtkPolyData>
ForDisplay(vtkPolyData * surface, const SMSMRenderOptions & options)
{
  vtkSmartPointer<vtkPolyData> result = surface;
  if (static_cast<std::size_t>(surface->GetNumberOfPolys()) <= SMSMDisplayTriangleLimit)
  {
    return result;
  }
  double bounds[6];
  surface->GetBounds(bounds);
  const double diagonal = std::hypot(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4]) + 1e-9;
  const double bin = diagonal / (0.5 * std::max(options.width, options.height));
  int          divisions[3];
  for (unsigned int a = 0; a < 3; ++a)
  {
    divisions[a] = std::max(1, static_cast<int>(std::ceil((bounds[2 * a + 1] - bounds[2 * a]) / bin)));
  }
  vtkNew<vtkBinnedDecimation> decimation;
  decimation->SetInputData(surface);
  decimation->AutoAdjustNumberOfDivisionsOff();
  decimation->SetNumberOfDivisions(divisions);
  decimation->SetPointGenerationModeToUseInputPoints();
  decimation->ProducePointDataOn();
  decimation->ProduceCellDataOn();
  decimation->Update();
  result = decimation->GetOutput();
  return result;
}

/** Shaded surfaces: normals averaged at the points. */
vtkSmartPointer<vtkPolyData>
WithNormals(vtkPolyData * surface)
{
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(surface);
  normals->SplittingOff();
  normals->ConsistencyOff();
  normals->ComputeCellNormalsOff();
  normals->Update();
  vtkSmartPointer<vtkPolyData> result = normals->GetOutput();
  return result;
}

/** The left edge of the colour bar, as a share of the picture's width. */
constexpr double ColourBarLeft = 0.83;

/** A line of the legend: its text and colour. */
struct LegendEntry
{
  std::string text;
  Colour      colour;
};

/** The title at the top and the legend at the bottom left. */
void
AddTitleAndLegend(vtkRenderer * renderer, const SMSMRenderOptions & options, const std::vector<LegendEntry> & legend)
{
  const Colour textColour = TextColourOn(options.background);
  const int    fontSize = std::max(10, static_cast<int>(std::min(options.width, options.height) / 32));
  if (!options.title.empty())
  {
    vtkNew<vtkTextActor> title;
    title->SetInput(options.title.c_str());
    title->GetTextProperty()->SetFontSize(fontSize + 4);
    title->GetTextProperty()->SetColor(textColour[0] / 255.0, textColour[1] / 255.0, textColour[2] / 255.0);
    title->GetTextProperty()->SetJustificationToCentered();
    title->GetTextProperty()->SetVerticalJustificationToTop();
    title->SetPosition(options.width / 2.0, options.height - 8.0);
    renderer->AddActor2D(title);
  }
  for (std::size_t g = 0; g < legend.size(); ++g)
  {
    vtkNew<vtkTextActor> label;
    const Colour &       c = legend[g].colour;
    label->SetInput(legend[g].text.c_str());
    label->GetTextProperty()->SetFontSize(fontSize);
    label->GetTextProperty()->SetColor(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
    label->GetTextProperty()->BoldOn();
    label->SetPosition(8.0, 8.0 + static_cast<double>(legend.size() - 1 - g) * (fontSize + 4.0));
    renderer->AddActor2D(label);
  }
}

/** A colour scale over [minimum, maximum] through the hues from lowHue to highHue (0 red, 1/3 green, 2/3 blue), and
 * its colour bar at the right. */
vtkSmartPointer<vtkLookupTable>
AddColourBar(vtkRenderer *             renderer,
             const SMSMRenderOptions & options,
             double                    minimum,
             double                    maximum,
             double                    lowHue,
             double                    highHue,
             const std::string &       title)
{
  auto table = vtkSmartPointer<vtkLookupTable>::New();
  table->SetHueRange(lowHue, highHue);
  table->SetSaturationRange(1.0, 1.0);
  table->SetValueRange(1.0, 1.0);
  table->SetNumberOfTableValues(256);
  table->SetTableRange(minimum, maximum);
  table->Build();
  const Colour              textColour = TextColourOn(options.background);
  const int                 fontSize = std::max(10, static_cast<int>(std::min(options.width, options.height) / 36));
  vtkNew<vtkScalarBarActor> bar;
  bar->SetLookupTable(table);
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%.3g");
  bar->SetUnconstrainedFontSize(true);
  for (vtkTextProperty * text : { bar->GetTitleTextProperty(), bar->GetLabelTextProperty() })
  {
    text->SetColor(textColour[0] / 255.0, textColour[1] / 255.0, textColour[2] / 255.0);
    text->SetFontSize(fontSize);
    text->ShadowOff();
    text->ItalicOff();
  }
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(ColourBarLeft, 0.15);
  bar->SetWidth(0.1);
  bar->SetHeight(0.7);
  renderer->AddActor2D(bar);
  return table;
}

/** The camera of a named view (front, side, top, iso), turned further by the azimuth and elevation, looking at the
 * centre of `bounds`. */
void
PlaceCamera(vtkRenderer * renderer, const double bounds[6], const std::string & view, const SMSMRenderOptions & options)
{
  vtkCamera *  camera = renderer->GetActiveCamera();
  const double centre[3] = { 0.5 * (bounds[0] + bounds[1]),
                             0.5 * (bounds[2] + bounds[3]),
                             0.5 * (bounds[4] + bounds[5]) };
  const double diagonal = std::hypot(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4]);
  const double distance = std::max(diagonal, 1.0) * 3.0;
  camera->SetFocalPoint(centre);
  if (view == "side")
  {
    camera->SetPosition(centre[0] + distance, centre[1], centre[2]);
    camera->SetViewUp(0.0, 0.0, 1.0);
  }
  else if (view == "top")
  {
    camera->SetPosition(centre[0], centre[1], centre[2] + distance);
    camera->SetViewUp(0.0, -1.0, 0.0);
  }
  else
  {
    camera->SetPosition(centre[0], centre[1] - distance, centre[2]);
    camera->SetViewUp(0.0, 0.0, 1.0);
  }
  if (view == "iso")
  {
    camera->Azimuth(45.0);
    camera->Elevation(30.0);
    camera->OrthogonalizeViewUp();
  }
  camera->Azimuth(options.azimuth);
  camera->Elevation(options.elevation);
  camera->OrthogonalizeViewUp();
  renderer->ResetCamera(const_cast<double *>(bounds));
  renderer->ResetCameraClippingRange();
}

/** Letters at the middle of the picture's edges naming the patient direction (LPS: +x L, -x R, +y P, -y A, +z S,
 * -z I) that points towards that edge, where it lies within about 25 degrees of the screen's axis. */
void
AddOrientationLetters(vtkRenderer * renderer, const SMSMRenderOptions & options, bool colourBar)
{
  vtkCamera * camera = renderer->GetActiveCamera();
  double      up[3];
  double      forward[3];
  camera->GetViewUp(up);
  camera->GetDirectionOfProjection(forward);
  const double right[3] = { forward[1] * up[2] - forward[2] * up[1],
                            forward[2] * up[0] - forward[0] * up[2],
                            forward[0] * up[1] - forward[1] * up[0] };
  const auto   letter = [](const double v[3], double sign) -> std::string {
    unsigned int axis = 0;
    for (unsigned int a = 1; a < 3; ++a)
    {
      axis = std::abs(v[a]) > std::abs(v[axis]) ? a : axis;
    }
    const double c = sign * v[axis] / std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (std::abs(c) < 0.9)
    {
      return {};
    }
    static const char * positive[3] = { "L", "P", "S" };
    static const char * negative[3] = { "R", "A", "I" };
    return c > 0.0 ? positive[axis] : negative[axis];
  };
  const Colour textColour = TextColourOn(options.background);
  const int    fontSize = std::max(10, static_cast<int>(std::min(options.width, options.height) / 28));
  const double w = options.width;
  const double h = options.height;
  const double titleSpace = options.title.empty() ? 0.0 : fontSize + 12.0;
  struct Edge
  {
    const double * direction;
    double         sign;
    double         x;
    double         y;
    int            horizontal; // 0 left, 1 centre, 2 right
    int            vertical;   // 0 bottom, 1 centre, 2 top
  };
  const double rightEdge = colourBar ? ColourBarLeft * w - 8.0 : w - 8.0;
  const Edge   edges[4] = { { right, 1.0, rightEdge, h / 2.0, 2, 1 },
                            { right, -1.0, 8.0, h / 2.0, 0, 1 },
                            { up, 1.0, w / 2.0, h - 8.0 - titleSpace, 1, 2 },
                            { up, -1.0, w / 2.0, 8.0, 1, 0 } };
  for (const Edge & edge : edges)
  {
    const std::string text = letter(edge.direction, edge.sign);
    if (text.empty())
    {
      continue;
    }
    vtkNew<vtkTextActor> actor;
    actor->SetInput(text.c_str());
    vtkTextProperty * property = actor->GetTextProperty();
    property->SetFontSize(fontSize);
    property->BoldOn();
    property->SetColor(textColour[0] / 255.0, textColour[1] / 255.0, textColour[2] / 255.0);
    property->SetJustification(edge.horizontal);
    property->SetVerticalJustification(edge.vertical);
    actor->SetPosition(edge.x, edge.y);
    renderer->AddActor2D(actor);
  }
}

/** Renders the scene off-screen on the display of `connection` and writes the picture as a PNG. */
void
RenderToPNG(vtkRenderer *             renderer,
            void *                    display,
            const SMSMRenderOptions & options,
            bool                      depthPeeling,
            const std::string &       pngFile)
{
  vtkSmartPointer<vtkRenderWindow> window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetDisplayId(display);
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(static_cast<int>(options.width), static_cast<int>(options.height));
  window->AddRenderer(renderer);
  renderer->SetUseDepthPeeling(depthPeeling);
  window->SetAlphaBitPlanes(1);
  window->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData * picture = grab->GetOutput();
  int            dims[3];
  picture->GetDimensions(dims);
  if (dims[0] != static_cast<int>(options.width) || dims[1] != static_cast<int>(options.height))
  {
    itkGenericExceptionMacro("Rendering gave a picture of " << dims[0] << " x " << dims[1] << " pixels instead of "
                                                            << options.width << " x " << options.height
                                                            << "; the display may be too small.");
  }
  vtkNew<vtkImageData> copy;
  copy->DeepCopy(picture);
  // Release the OpenGL resources while the X connection is still open.
  grab->SetInput(nullptr);
  window->Finalize();
  WritePNGImage(copy, pngFile);
}

/** The checks every 3D picture makes first: its size, the file, the view and the angles. Returns the view in
 * lower case. */
std::string
CheckSceneOptions(const std::string & pngFile, const SMSMRenderOptions & options)
{
  CheckSize(options);
  CheckWritable(pngFile);
  const std::string view = itksys::SystemTools::LowerCase(options.view);
  if (!view.empty() && view != "front" && view != "side" && view != "top" && view != "iso")
  {
    itkGenericExceptionMacro("Unknown view '" << options.view << "': use front, side, top or iso.");
  }
  if (!std::isfinite(options.azimuth) || !std::isfinite(options.elevation))
  {
    itkGenericExceptionMacro("The view angles must be finite (azimuth " << options.azimuth << ", elevation "
                                                                        << options.elevation << ").");
  }
  return view;
}

/** Throws when no X display can be opened: VTK's X render window would abort the program. */
void
CheckConnection(const XDisplayConnection & connection)
{
  if (connection.Get() == nullptr)
  {
    itkGenericExceptionMacro("Cannot render: no X display (" << connection.Reason()
                                                             << "): run under xvfb-run (Debian package xvfb), e.g. "
                                                                "xvfb-run -a smsm render ...");
  }
}

/** A thousands-separated count: 12,345. */
std::string
Count(std::size_t value)
{
  std::string digits = std::to_string(value);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3)
  {
    digits.insert(static_cast<std::size_t>(i), ",");
  }
  return digits;
}
} // namespace

void
SMSMCheckModelForRendering(const StableMassSpringModel & model, const SMSMRenderOptions & options)
{
  if (model.GetNumberOfMasses() == 0)
  {
    itkGenericExceptionMacro("Cannot render the model: it has no masses.");
  }
  const bool colourByValue = options.colouring != SMSMRenderOptions::Colouring::Group;
  const bool surfaceOnly = options.surfaceOnly || colourByValue;
  if (surfaceOnly && model.GetNumberOfFaces() == 0)
  {
    itkGenericExceptionMacro("Cannot draw the surface of the model: it has no faces (a model generated without a "
                             "surface); draw its masses and springs instead.");
  }
  if (options.colouring == SMSMRenderOptions::Colouring::Quality &&
      model.GetMassQuality().size() != model.GetNumberOfMasses())
  {
    itkGenericExceptionMacro("Cannot colour the model by its quality: it stores no per-mass quality. Only a "
                             "segmented model has one: render the output model of a segmentation.");
  }
}

SMSMSurfaceRendering
RenderSMSMModel(const StableMassSpringModel & model, const std::string & pngFile, const SMSMRenderOptions & options)
{
  const std::string view = CheckSceneOptions(pngFile, options);
  SMSMCheckModelForRendering(model, options);
  const bool colourByValue = options.colouring != SMSMRenderOptions::Colouring::Group;
  const bool surfaceOnly = options.surfaceOnly || colourByValue;
  // The connection outlives every VTK object below (declared first, destroyed last). VTK uses it instead of
  // opening its own, because VTK's X render window aborts the program when XOpenDisplay fails.
  const XDisplayConnection connection;
  CheckConnection(connection);
  const std::size_t nm = model.GetNumberOfMasses();
  const auto &      masses = model.GetMasses();
  for (std::size_t i = 0; i < nm; ++i)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      if (!std::isfinite(masses[i].position[d]))
      {
        itkGenericExceptionMacro("Cannot render the model: mass " << i << " has a non-finite position.");
      }
    }
  }
  SMSMSurfaceRendering drawn;

  // Masses: points coloured by group.
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(nm));
  vtkNew<vtkUnsignedCharArray> massColours;
  massColours->SetName("Colours");
  massColours->SetNumberOfComponents(3);
  massColours->SetNumberOfTuples(static_cast<vtkIdType>(nm));
  for (std::size_t i = 0; i < nm; ++i)
  {
    points->SetPoint(static_cast<vtkIdType>(i), masses[i].position[0], masses[i].position[1], masses[i].position[2]);
    const Colour c = SMSMGroupColour(masses[i].group);
    massColours->SetTypedTuple(static_cast<vtkIdType>(i), c.data());
  }
  const auto   box = model.ComputeBoundingBox();
  const double bounds[6] = { box.first[0], box.second[0], box.first[1], box.second[1], box.first[2], box.second[2] };
  const double diagonal = box.first.EuclideanDistanceTo(box.second);

  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(options.background[0], options.background[1], options.background[2]);

  // Faces: one colour per group, or a value per mass interpolated over the faces.
  vtkNew<vtkCellArray>         polys;
  vtkNew<vtkUnsignedCharArray> faceColours;
  faceColours->SetName("Colours");
  faceColours->SetNumberOfComponents(3);
  for (const ModelType::Face & f : model.GetFaces())
  {
    if (f.a >= nm || f.b >= nm || f.c >= nm)
    {
      continue;
    }
    const vtkIdType ids[3] = { f.a, f.b, f.c };
    polys->InsertNextCell(3, ids);
    const Colour c = SMSMGroupColour(masses[f.a].group);
    faceColours->InsertNextTypedTuple(c.data());
  }
  drawn.triangles = static_cast<std::size_t>(polys->GetNumberOfCells());
  vtkNew<vtkPolyData> faceData;
  faceData->SetPoints(points);
  faceData->SetPolys(polys);
  faceData->GetCellData()->SetScalars(faceColours);
  vtkSmartPointer<vtkLookupTable> table;
  if (colourByValue)
  {
    std::vector<double> values;
    std::string         title;
    if (options.colouring == SMSMRenderOptions::Colouring::Quality)
    {
      values.assign(model.GetMassQuality().begin(), model.GetMassQuality().end());
      drawn.minimum = 0.0;
      drawn.maximum = 1.0;
      title = "quality";
    }
    else
    {
      values = DisplacementFromRest(model);
      drawn.minimum = 0.0;
      drawn.maximum = std::max(1e-3, *std::max_element(values.begin(), values.end()));
      title = "displacement\n(mm)";
    }
    vtkNew<vtkDoubleArray> scalars;
    scalars->SetName("Values");
    scalars->SetNumberOfTuples(static_cast<vtkIdType>(nm));
    for (std::size_t i = 0; i < nm; ++i)
    {
      scalars->SetValue(static_cast<vtkIdType>(i), values[i]);
    }
    faceData->GetPointData()->SetScalars(scalars);
    // Displacement from blue (none) to red (the largest); quality from red (poor) to green (good).
    const bool quality = options.colouring == SMSMRenderOptions::Colouring::Quality;
    table = AddColourBar(
      renderer, options, drawn.minimum, drawn.maximum, quality ? 0.0 : 0.667, quality ? 0.333 : 0.0, title);
  }
  vtkSmartPointer<vtkPolyData> shown = ForDisplay(faceData, options);
  if (surfaceOnly)
  {
    shown = WithNormals(shown);
  }
  drawn.drawnTriangles = static_cast<std::size_t>(shown->GetNumberOfPolys());
  vtkNew<vtkPolyDataMapper> faceMapper;
  faceMapper->SetInputData(shown);
  if (colourByValue)
  {
    faceMapper->SetLookupTable(table);
    // Interpolated as values, not as colours, so that the colours between two masses are those of the scale.
    faceMapper->InterpolateScalarsBeforeMappingOn();
    faceMapper->SetScalarModeToUsePointData();
    faceMapper->UseLookupTableScalarRangeOn();
    faceMapper->SetColorModeToMapScalars();
  }
  else
  {
    faceMapper->SetScalarModeToUseCellData();
    faceMapper->SetColorModeToDirectScalars();
  }
  vtkNew<vtkActor> faceActor;
  faceActor->SetMapper(faceMapper);
  faceActor->GetProperty()->SetOpacity(surfaceOnly ? 1.0 : std::min(1.0, std::max(0.0, options.faceOpacity)));
  faceActor->GetProperty()->BackfaceCullingOff();
  if (drawn.triangles > 0 && (surfaceOnly || options.faceOpacity > 0.0))
  {
    renderer->AddActor(faceActor);
  }

  // Masses (spheres, or points for a large model) and springs, unless the surface is drawn alone.
  vtkNew<vtkPolyData>       massData;
  vtkNew<vtkSphereSource>   sphere;
  vtkNew<vtkGlyph3D>        glyphs;
  vtkNew<vtkPolyDataMapper> massMapper;
  vtkNew<vtkActor>          massActor;
  vtkNew<vtkPolyData>       springData;
  vtkNew<vtkPolyDataMapper> springMapper;
  vtkNew<vtkActor>          springActor;
  vtkNew<vtkCellArray>      vertices;
  if (!surfaceOnly)
  {
    double                       meanLength = 0.0;
    std::size_t                  validSprings = 0;
    vtkNew<vtkCellArray>         lines;
    vtkNew<vtkUnsignedCharArray> lineColours;
    lineColours->SetName("Colours");
    lineColours->SetNumberOfComponents(3);
    for (const ModelType::Spring & s : model.GetSprings())
    {
      if (s.first >= nm || s.second >= nm)
      {
        continue;
      }
      const vtkIdType ids[2] = { s.first, s.second };
      lines->InsertNextCell(2, ids);
      const bool   sameGroup = masses[s.first].group == masses[s.second].group;
      const Colour c = sameGroup ? SMSMGroupColour(masses[s.first].group) : LinkColour;
      lineColours->InsertNextTypedTuple(c.data());
      meanLength += masses[s.first].position.EuclideanDistanceTo(masses[s.second].position);
      ++validSprings;
    }
    double radius = options.massRadius;
    if (!(radius > 0.0))
    {
      radius = validSprings > 0 ? 0.12 * meanLength / validSprings : 0.01 * diagonal;
      if (!(radius > 0.0))
      {
        radius = 1.0;
      }
    }
    massData->SetPoints(points);
    massData->GetPointData()->SetScalars(massColours);
    drawn.massGlyphs = nm <= SMSMMassGlyphLimit;
    if (drawn.massGlyphs)
    {
      sphere->SetRadius(radius);
      sphere->SetThetaResolution(16);
      sphere->SetPhiResolution(12);
      glyphs->SetInputData(massData);
      glyphs->SetSourceConnection(sphere->GetOutputPort());
      glyphs->SetScaleModeToDataScalingOff();
      glyphs->SetColorModeToColorByScalar();
      massMapper->SetInputConnection(glyphs->GetOutputPort());
    }
    else
    {
      for (vtkIdType i = 0; i < static_cast<vtkIdType>(nm); ++i)
      {
        vertices->InsertNextCell(1, &i);
      }
      massData->SetVerts(vertices);
      massMapper->SetInputData(massData);
      massActor->GetProperty()->SetPointSize(2.0f);
    }
    massMapper->SetScalarModeToUsePointData();
    massMapper->SetColorModeToDirectScalars();
    massActor->SetMapper(massMapper);
    springData->SetPoints(points);
    springData->SetLines(lines);
    springData->GetCellData()->SetScalars(lineColours);
    springMapper->SetInputData(springData);
    springMapper->SetScalarModeToUseCellData();
    springMapper->SetColorModeToDirectScalars();
    springActor->SetMapper(springMapper);
    springActor->GetProperty()->SetLineWidth(drawn.massGlyphs ? 1.5f : 1.0f);
    springActor->GetProperty()->LightingOff();
    renderer->AddActor(massActor);
    renderer->AddActor(springActor);
  }

  std::vector<LegendEntry>    legend;
  const ModelType::Statistics stats = model.ComputeStatistics();
  for (std::size_t g = 0; g < model.GetNumberOfGroups(); ++g)
  {
    if (surfaceOnly && stats.perGroup[g].faces == 0)
    {
      continue; // a group without faces is not drawn
    }
    std::ostringstream text;
    text << model.GetGroup(static_cast<ModelType::GroupIndexType>(g)).name << " (" << stats.perGroup[g].sensors
         << " masses)";
    legend.push_back({ text.str(), SMSMGroupColour(static_cast<unsigned int>(g)) });
  }
  AddTitleAndLegend(renderer, options, colourByValue ? std::vector<LegendEntry>{} : legend);
  PlaceCamera(renderer, bounds, view, options);
  AddOrientationLetters(renderer, options, colourByValue);
  RenderToPNG(renderer, connection.Get(), options, !surfaceOnly && drawn.triangles > 0, pngFile);
  return drawn;
}

std::vector<double>
SMSMCheckSegmentationForRendering(const Image<float, 3> *   segmentation,
                                  const std::string &       name,
                                  const SMSMRenderOptions & options)
{
  if (segmentation == nullptr || segmentation->GetBufferedRegion().GetNumberOfPixels() == 0)
  {
    itkGenericExceptionMacro("Cannot render the segmentation '" << name << "': it has no voxels.");
  }
  const SMSMLabelContent content = SMSMLabelsOf(segmentation);
  if (content.labels.empty())
  {
    itkGenericExceptionMacro("Cannot render the segmentation '" << name
                                                                << "': it is empty (no non-zero voxel), so it has no "
                                                                   "surface to draw.");
  }
  if (!content.integer || content.more)
  {
    itkGenericExceptionMacro("Cannot render '" << name << "' as a segmentation: it has " << content.Describe()
                                               << ", so it looks like an intensity image; give a mask or a label "
                                                  "map.");
  }
  if (std::isfinite(options.label) && !std::binary_search(content.labels.begin(), content.labels.end(), options.label))
  {
    itkGenericExceptionMacro("Label " << options.label << " is not in the segmentation '" << name << "', which has "
                                      << content.Describe() << ".");
  }
  return content.labels;
}

SMSMSurfaceRendering
RenderSMSMSegmentation(const Image<float, 3> *   segmentation,
                       const std::string &       name,
                       const std::string &       pngFile,
                       const SMSMRenderOptions & options)
{
  const std::string view = CheckSceneOptions(pngFile, options);
  SMSMLabelContent  content;
  content.labels = SMSMCheckSegmentationForRendering(segmentation, name, options);
  content.lowest = content.labels.front();
  content.highest = content.labels.back();
  SMSMSurfaceRendering drawn;
  const bool           oneLabel = std::isfinite(options.label);
  if (oneLabel)
  {
    drawn.labels = { options.label };
  }
  else if (content.labels.size() <= SMSMRenderOptions::MaximumDrawnLabels)
  {
    drawn.labels = content.labels;
  }
  else
  {
    drawn.labels = { 1.0 };
  }
  const XDisplayConnection connection;
  CheckConnection(connection);

  // The voxels of the labels drawn as values 1..K on the bounding box of those voxels, padded by a voxel so that the
  // surfaces close at the image's border.
  using ImageType = Image<float, 3>;
  const ImageType::RegionType region = segmentation->GetBufferedRegion();
  const ImageType::SizeType   size = region.GetSize();
  const float *               voxels = segmentation->GetBufferPointer();
  const auto                  labelIndex = [&](float v) -> unsigned int {
    if (v == 0.0f)
    {
      return 0;
    }
    if (!oneLabel && content.labels.size() > SMSMRenderOptions::MaximumDrawnLabels)
    {
      return 1;
    }
    const auto it = std::lower_bound(drawn.labels.begin(), drawn.labels.end(), static_cast<double>(v));
    return it != drawn.labels.end() && *it == v ? static_cast<unsigned int>(it - drawn.labels.begin()) + 1 : 0;
  };
  std::array<std::size_t, 3> lower{ { size[0], size[1], size[2] } };
  std::array<std::size_t, 3> upper{ { 0, 0, 0 } };
  std::vector<std::size_t>   counts(drawn.labels.size() + 1, 0);
  float                      last = 0.0f;
  unsigned int               lastIndex = 0;
  for (std::size_t z = 0, i = 0; z < size[2]; ++z)
  {
    for (std::size_t y = 0; y < size[1]; ++y)
    {
      for (std::size_t x = 0; x < size[0]; ++x, ++i)
      {
        if (voxels[i] != last)
        {
          last = voxels[i];
          lastIndex = labelIndex(last);
        }
        if (lastIndex != 0)
        {
          ++counts[lastIndex];
          lower = { { std::min(lower[0], x), std::min(lower[1], y), std::min(lower[2], z) } };
          upper = { { std::max(upper[0], x), std::max(upper[1], y), std::max(upper[2], z) } };
        }
      }
    }
  }
  int dims[3];
  for (unsigned int a = 0; a < 3; ++a)
  {
    dims[a] = static_cast<int>(upper[a] - lower[a] + 3);
  }
  vtkNew<vtkImageData> labels;
  labels->SetDimensions(dims);
  labels->SetOrigin(
    static_cast<double>(lower[0]) - 1.0, static_cast<double>(lower[1]) - 1.0, static_cast<double>(lower[2]) - 1.0);
  labels->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  auto * out = static_cast<unsigned char *>(labels->GetScalarPointer());
  std::fill_n(out, static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], static_cast<unsigned char>(0));
  for (std::size_t z = lower[2]; z <= upper[2]; ++z)
  {
    for (std::size_t y = lower[1]; y <= upper[1]; ++y)
    {
      const float *   row = voxels + (z * size[1] + y) * size[0];
      unsigned char * target =
        out + ((z - lower[2] + 1) * static_cast<std::size_t>(dims[1]) + (y - lower[1] + 1)) * dims[0] + 1;
      for (std::size_t x = lower[0]; x <= upper[0]; ++x)
      {
        target[x - lower[0]] = static_cast<unsigned char>(labelIndex(row[x]));
      }
    }
  }
  vtkNew<vtkDiscreteFlyingEdges3D> contour;
  contour->SetInputData(labels);
  contour->GenerateValues(static_cast<int>(drawn.labels.size()), 1.0, static_cast<double>(drawn.labels.size()));
  contour->ComputeScalarsOn();
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->Update();
  vtkPolyData * surface = contour->GetOutput();
  // From continuous indices to the patient frame (LPS mm): origin + direction (spacing index).
  vtkPoints *                surfacePoints = surface->GetPoints();
  const ImageType::PointType origin = segmentation->GetOrigin();
  const auto &               spacing = segmentation->GetSpacing();
  const auto &               direction = segmentation->GetDirection();
  const ImageType::IndexType start = region.GetIndex();
  vtkNew<vtkPoints>          world;
  world->SetDataTypeToDouble();
  const vtkIdType np = surfacePoints != nullptr ? surfacePoints->GetNumberOfPoints() : 0;
  world->SetNumberOfPoints(np);
  for (vtkIdType i = 0; i < np; ++i)
  {
    double q[3];
    surfacePoints->GetPoint(i, q);
    double p[3];
    for (unsigned int r = 0; r < 3; ++r)
    {
      p[r] = origin[r];
      for (unsigned int c = 0; c < 3; ++c)
      {
        p[r] += direction(r, c) * spacing[c] * (q[c] + static_cast<double>(start[c]));
      }
    }
    world->SetPoint(i, p);
  }
  vtkNew<vtkPolyData> placed;
  placed->SetPoints(world);
  placed->SetPolys(surface->GetPolys());
  // Each label's colour, from the label number the contour carries at its points.
  vtkDataArray *               values = surface->GetPointData()->GetScalars();
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetName("Colours");
  colours->SetNumberOfComponents(3);
  colours->SetNumberOfTuples(np);
  for (vtkIdType i = 0; i < np; ++i)
  {
    const long   k = values != nullptr ? std::lround(values->GetTuple1(i)) : 1;
    const Colour c = SMSMGroupColour(static_cast<unsigned int>(std::max(0L, k - 1)));
    colours->SetTypedTuple(i, c.data());
  }
  placed->GetPointData()->SetScalars(colours);
  drawn.triangles = static_cast<std::size_t>(placed->GetNumberOfPolys());
  if (drawn.triangles == 0)
  {
    itkGenericExceptionMacro("Cannot render the segmentation '" << name << "': its voxels give no surface.");
  }
  vtkSmartPointer<vtkPolyData> shown = WithNormals(ForDisplay(placed, options));
  drawn.drawnTriangles = static_cast<std::size_t>(shown->GetNumberOfPolys());
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(shown);
  mapper->SetScalarModeToUsePointData();
  mapper->SetColorModeToDirectScalars();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(options.background[0], options.background[1], options.background[2]);
  renderer->AddActor(actor);

  std::vector<LegendEntry> legend;
  for (std::size_t k = 0; k < drawn.labels.size(); ++k)
  {
    std::ostringstream text;
    if (!oneLabel && content.labels.size() > SMSMRenderOptions::MaximumDrawnLabels)
    {
      text << content.Describe() << ", drawn as one (" << Count(counts[k + 1]) << " voxels)";
    }
    else
    {
      text << "label " << drawn.labels[k] << " (" << Count(counts[k + 1]) << " voxels)";
    }
    legend.push_back({ text.str(), SMSMGroupColour(static_cast<unsigned int>(k)) });
  }
  if (legend.size() > 12)
  {
    legend.resize(12);
    legend.push_back(
      { "... and " + std::to_string(drawn.labels.size() - 12) + " more labels", TextColourOn(options.background) });
  }
  AddTitleAndLegend(renderer, options, legend);
  double bounds[6];
  shown->GetBounds(bounds);
  PlaceCamera(renderer, bounds, view, options);
  AddOrientationLetters(renderer, options, false);
  RenderToPNG(renderer, connection.Get(), options, false, pngFile);
  if (drawn.labels.size() == 1 && !oneLabel && content.labels.size() > SMSMRenderOptions::MaximumDrawnLabels)
  {
    drawn.labels = content.labels;
  }
  return drawn;
}

// ---------------------------------------------------------------------------------------------------
namespace
{
using FloatImageType = Image<float, 3>;
using MaskImageType = Image<unsigned char, 3>;
using PointType = FloatImageType::PointType;

/** Physical (LPS) bounding box of the continuous-index box [lo, hi] of an image (its eight corners mapped). */
void
PhysicalBox(const ImageBase<3> * image, const double lo[3], const double hi[3], PointType & lower, PointType & upper)
{
  for (unsigned int d = 0; d < 3; ++d)
  {
    lower[d] = std::numeric_limits<double>::max();
    upper[d] = std::numeric_limits<double>::lowest();
  }
  for (unsigned int corner = 0; corner < 8; ++corner)
  {
    ContinuousIndex<double, 3> index;
    for (unsigned int d = 0; d < 3; ++d)
    {
      index[d] = (corner >> d) & 1u ? hi[d] : lo[d];
    }
    PointType p;
    image->TransformContinuousIndexToPhysicalPoint(index, p);
    for (unsigned int d = 0; d < 3; ++d)
    {
      lower[d] = std::min(lower[d], p[d]);
      upper[d] = std::max(upper[d], p[d]);
    }
  }
}

/** Physical (LPS) bounding box of the non-zero voxels' centres, widened by half a voxel; false for an empty mask. */
bool
Bounds(const MaskImageType * mask, PointType & lower, PointType & upper)
{
  const auto            region = mask->GetBufferedRegion();
  const auto            size = region.GetSize();
  const unsigned char * buffer = mask->GetBufferPointer();
  std::size_t           lo[3] = { size[0], size[1], size[2] };
  std::size_t           hi[3] = { 0, 0, 0 };
  bool                  any = false;
  std::size_t           i = 0;
  for (std::size_t z = 0; z < size[2]; ++z)
  {
    for (std::size_t y = 0; y < size[1]; ++y)
    {
      for (std::size_t x = 0; x < size[0]; ++x, ++i)
      {
        if (buffer[i] != 0)
        {
          const std::size_t at[3] = { x, y, z };
          for (unsigned int d = 0; d < 3; ++d)
          {
            lo[d] = std::min(lo[d], at[d]);
            hi[d] = std::max(hi[d], at[d]);
          }
          any = true;
        }
      }
    }
  }
  if (!any)
  {
    return false;
  }
  // The index box, half a voxel out.
  double first[3];
  double last[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    first[d] = region.GetIndex()[d] + static_cast<double>(lo[d]) - 0.5;
    last[d] = region.GetIndex()[d] + static_cast<double>(hi[d]) + 0.5;
  }
  PhysicalBox(mask, first, last, lower, upper);
  return true;
}

/** Physical (LPS) bounding box of the whole image (voxel edges). */
void
ImageBounds(const FloatImageType * image, PointType & lower, PointType & upper)
{
  const auto region = image->GetBufferedRegion();
  double     first[3];
  double     last[3];
  for (unsigned int d = 0; d < 3; ++d)
  {
    first[d] = region.GetIndex()[d] - 0.5;
    last[d] = region.GetIndex()[d] - 0.5 + static_cast<double>(region.GetSize()[d]);
  }
  PhysicalBox(image, first, last, lower, upper);
}

/** Centroid (physical) of the non-zero voxels; false for an empty mask. */
bool
Centroid(const MaskImageType * mask, PointType & centroid)
{
  const auto            region = mask->GetBufferedRegion();
  const auto            size = region.GetSize();
  const unsigned char * buffer = mask->GetBufferPointer();
  double                sum[3] = { 0, 0, 0 };
  std::size_t           count = 0;
  std::size_t           i = 0;
  for (std::size_t z = 0; z < size[2]; ++z)
  {
    for (std::size_t y = 0; y < size[1]; ++y)
    {
      for (std::size_t x = 0; x < size[0]; ++x, ++i)
      {
        if (buffer[i] != 0)
        {
          sum[0] += x;
          sum[1] += y;
          sum[2] += z;
          ++count;
        }
      }
    }
  }
  if (count == 0)
  {
    return false;
  }
  ContinuousIndex<double, 3> index;
  for (unsigned int d = 0; d < 3; ++d)
  {
    index[d] = sum[d] / count + region.GetIndex()[d];
  }
  mask->TransformContinuousIndexToPhysicalPoint(index, centroid);
  return true;
}

/** 1st and 99th percentile of the voxel values (a deterministic subsample of at most ~4 million voxels). */
std::pair<double, double>
Window(const FloatImageType * image)
{
  const std::size_t  n = image->GetBufferedRegion().GetNumberOfPixels();
  const float *      buffer = image->GetBufferPointer();
  const std::size_t  stride = std::max<std::size_t>(1, n / 4000000);
  std::vector<float> values;
  values.reserve(n / stride + 1);
  for (std::size_t i = 0; i < n; i += stride)
  {
    if (std::isfinite(buffer[i]))
    {
      values.push_back(buffer[i]);
    }
  }
  if (values.empty())
  {
    return { 0.0, 1.0 };
  }
  auto at = [&values](double q) {
    const std::size_t k = static_cast<std::size_t>(std::lround(q * (values.size() - 1)));
    std::nth_element(values.begin(), values.begin() + k, values.end());
    return static_cast<double>(values[k]);
  };
  double lo = at(0.01);
  double hi = at(0.99);
  if (!(hi > lo))
  {
    // Nearly constant image: use the full range.
    const auto mm = std::minmax_element(values.begin(), values.end());
    lo = *mm.first;
    hi = *mm.second;
    if (!(hi > lo))
    {
      hi = lo + 1.0;
    }
  }
  return { lo, hi };
}

bool
Inside(const MaskImageType * mask, const PointType & p)
{
  MaskImageType::IndexType index;
  if (!mask->TransformPhysicalPointToIndex(p, index))
  {
    return false;
  }
  return mask->GetPixel(index) != 0;
}

/** Dice of two masks: voxel by voxel when they share a grid, else with the reference sampled at the
 * segmentation's voxel centres. -1 when both are empty. */
double
Dice(const MaskImageType * segmentation, const MaskImageType * reference)
{
  const bool sameGrid =
    segmentation->GetBufferedRegion() == reference->GetBufferedRegion() &&
    segmentation->GetOrigin().EuclideanDistanceTo(reference->GetOrigin()) < 1e-6 &&
    (segmentation->GetSpacing() - reference->GetSpacing()).GetNorm() < 1e-9 &&
    (segmentation->GetDirection().GetVnlMatrix() - reference->GetDirection().GetVnlMatrix()).frobenius_norm() < 1e-9;
  std::size_t both = 0;
  std::size_t a = 0;
  std::size_t b = 0;
  if (sameGrid)
  {
    const std::size_t n = segmentation->GetBufferedRegion().GetNumberOfPixels();
    for (std::size_t i = 0; i < n; ++i)
    {
      const bool s = segmentation->GetBufferPointer()[i] != 0;
      const bool r = reference->GetBufferPointer()[i] != 0;
      a += s;
      b += r;
      both += s && r;
    }
  }
  else
  {
    for (ImageRegionConstIteratorWithIndex<MaskImageType> it(segmentation, segmentation->GetBufferedRegion());
         !it.IsAtEnd();
         ++it)
    {
      PointType p;
      segmentation->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      const bool s = it.Get() != 0;
      const bool r = Inside(reference, p);
      a += s;
      b += r;
      both += s && r;
    }
  }
  return a + b > 0 ? 2.0 * both / static_cast<double>(a + b) : -1.0;
}

/** A round length (1, 2 or 5 times a power of ten, in mm) of at most `limit` mm. */
double
ScaleBarLength(double limit)
{
  double length = std::pow(10.0, std::floor(std::log10(std::max(limit, 1e-6))));
  for (const double factor : { 5.0, 2.0 })
  {
    if (length * factor <= limit)
    {
      return length * factor;
    }
  }
  return length;
}

std::string
Millimetres(double value)
{
  std::ostringstream text;
  text << std::fixed << std::setprecision(std::abs(value) < 10.0 && value != std::round(value) ? 1 : 0) << value
       << " mm";
  return text.str();
}

/** One view: the physical (LPS) axes to the right and down on the screen, the fixed axis, and the letters of the
 * patient's directions at the left, right, top and bottom edges (radiological convention: the patient's right on
 * the screen's left). */
struct View
{
  const char * name;
  unsigned int right;
  double       rightSign;
  unsigned int down;
  double       downSign;
  unsigned int fixed;
  const char * letters[4];
};
constexpr View Views[3] = {
  { "axial", 0, 1.0, 1, 1.0, 2, { "R", "L", "A", "P" } },
  { "coronal", 0, 1.0, 2, -1.0, 1, { "R", "L", "S", "I" } },
  { "sagittal", 1, 1.0, 2, -1.0, 0, { "A", "P", "S", "I" } },
};
} // namespace

SMSMSliceRendering
RenderSMSMSlices(const Image<float, 3> *         image,
                 const Image<unsigned char, 3> * segmentation,
                 const Image<unsigned char, 3> * reference,
                 const std::string &             pngFile,
                 const SMSMRenderOptions &       options)
{
  if (image == nullptr)
  {
    itkGenericExceptionMacro("Cannot render slices: no image given.");
  }
  CheckSize(options);
  if (options.slices < 1 || options.slices > SMSMRenderOptions::MaximumSlices)
  {
    itkGenericExceptionMacro("Cannot render slices: " << options.slices << " slices per view were asked for; give 1 to "
                                                      << SMSMRenderOptions::MaximumSlices << ".");
  }
  CheckWritable(pngFile);
  const auto region = image->GetBufferedRegion();
  if (region.GetNumberOfPixels() == 0)
  {
    itkGenericExceptionMacro("Cannot render slices: the image is empty.");
  }
  SMSMSliceRendering result;

  // What to show: the box of the structure (segmentation and reference together) with a margin, or the image.
  PointType lower;
  PointType upper;
  PointType structureLower;
  PointType structureUpper;
  bool      structure = false;
  for (const MaskImageType * mask : { segmentation, reference })
  {
    PointType lo;
    PointType hi;
    if (mask != nullptr && Bounds(mask, lo, hi))
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        structureLower[d] = structure ? std::min(structureLower[d], lo[d]) : lo[d];
        structureUpper[d] = structure ? std::max(structureUpper[d], hi[d]) : hi[d];
      }
      structure = true;
    }
  }
  ImageBounds(image, lower, upper);
  result.zoomed = structure && options.zoom;
  if (result.zoomed)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      const double margin = std::max(10.0, 0.5 * (structureUpper[d] - structureLower[d]));
      lower[d] = std::max(lower[d], structureLower[d] - margin);
      upper[d] = std::min(upper[d], structureUpper[d] + margin);
      if (!(upper[d] > lower[d])) // a structure outside the image: show it with its margin
      {
        lower[d] = structureLower[d] - margin;
        upper[d] = structureUpper[d] + margin;
      }
    }
  }
  // Slice positions along each view's fixed axis: through the centroid for one slice, else evenly through the
  // structure (or the image).
  PointType centre;
  if (!((segmentation && Centroid(segmentation, centre)) || (reference && Centroid(reference, centre))))
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      centre[d] = 0.5 * (lower[d] + upper[d]);
    }
  }
  const unsigned int N = options.slices;
  for (unsigned int v = 0; v < 3; ++v)
  {
    const unsigned int a = Views[v].fixed;
    const double       lo = structure ? structureLower[a] : lower[a];
    const double       hi = structure ? structureUpper[a] : upper[a];
    for (unsigned int k = 0; k < N; ++k)
    {
      result.slicePositions[v].push_back(N == 1 ? centre[a] : lo + (k + 0.5) * (hi - lo) / N);
    }
  }
  if (segmentation != nullptr && reference != nullptr)
  {
    result.dice = Dice(segmentation, reference);
  }
  const std::pair<double, double> window = Window(image);

  // Layout: a title band, the panels (one row of three views for one slice, else a row per view with a column
  // per slice), a legend band.
  const unsigned int W = options.width;
  const unsigned int H = options.height;
  const unsigned int rows = N == 1 ? 1 : 3;
  const unsigned int columns = N == 1 ? 3 : N;
  const int          fontSize = std::max(9, static_cast<int>(std::min(W / columns, H / rows) / 18));
  const int          titleBand = options.title.empty() ? 0 : fontSize * 2;
  // A picture too small for text (a thumbnail) gets the panels alone.
  const bool annotate = (static_cast<int>(H) - titleBand) / static_cast<int>(rows) >= 3 * (2 * fontSize + 16) &&
                        static_cast<int>(W / columns) >= 4 * fontSize;
  const int legendBand = annotate ? fontSize + 10 : 0;
  const int labelBand = annotate ? fontSize + 6 : 0;
  const int slotWidth = static_cast<int>(W / columns);
  const int slotHeight = (static_cast<int>(H) - titleBand - legendBand) / static_cast<int>(rows);
  const int panelWidth = slotWidth - 4;
  const int panelHeight = slotHeight - labelBand - 2;
  if (panelHeight < 8 || panelWidth < 8)
  {
    itkGenericExceptionMacro("Cannot render slices: " << W << " x " << H << " pixels leave no room for "
                                                      << rows * columns
                                                      << " panels; make the picture larger or ask for fewer slices.");
  }
  // One scale for every panel: the largest extent fits.
  double mmPerPixel = 0.0;
  for (const View & view : Views)
  {
    mmPerPixel = std::max({ mmPerPixel,
                            (upper[view.right] - lower[view.right]) / panelWidth,
                            (upper[view.down] - lower[view.down]) / panelHeight });
  }
  result.millimetresPerPixel = mmPerPixel;

  const Colour               background = BackgroundBytes(options.background);
  const Colour               textColour = TextColourOn(options.background);
  const Colour               letterColour{ { 255, 200, 0 } };
  std::vector<unsigned char> canvas(3 * static_cast<std::size_t>(W) * H);
  for (std::size_t i = 0; i < canvas.size(); i += 3)
  {
    std::copy(background.begin(), background.end(), canvas.begin() + i);
  }
  auto interpolator = LinearInterpolateImageFunction<FloatImageType, double>::New();
  interpolator->SetInputImage(image);
  const int thickness = std::max(1, static_cast<int>(std::min(W, H) / 500));
  // Outlines: mask pixels with a 4-neighbour outside the mask within `width` pixels.
  auto outline = [&](const std::vector<unsigned char> & mask, int pw, int ph, int x0, int y0, int width, Colour c) {
    for (int py = 0; py < ph; ++py)
    {
      for (int px = 0; px < pw; ++px)
      {
        if (!mask[static_cast<std::size_t>(py) * pw + px])
        {
          continue;
        }
        bool edge = false;
        for (int k = 1; k <= width && !edge; ++k)
        {
          const int nx[4] = { px - k, px + k, px, px };
          const int ny[4] = { py, py, py - k, py + k };
          for (int j = 0; j < 4; ++j)
          {
            edge = edge || nx[j] < 0 || ny[j] < 0 || nx[j] >= pw || ny[j] >= ph ||
                   !mask[static_cast<std::size_t>(ny[j]) * pw + nx[j]];
          }
        }
        if (edge)
        {
          std::copy(c.begin(), c.end(), &canvas[3 * (static_cast<std::size_t>(y0 + py) * W + (x0 + px))]);
        }
      }
    }
  };

  for (unsigned int v = 0; v < 3; ++v)
  {
    const View & view = Views[v];
    const int    pw = std::max(1, static_cast<int>(std::floor((upper[view.right] - lower[view.right]) / mmPerPixel)));
    const int    ph = std::max(1, static_cast<int>(std::floor((upper[view.down] - lower[view.down]) / mmPerPixel)));
    for (unsigned int k = 0; k < N; ++k)
    {
      const int                  row = N == 1 ? 0 : static_cast<int>(v);
      const int                  column = N == 1 ? static_cast<int>(v) : static_cast<int>(k);
      const int                  slotX = column * slotWidth;
      const int                  slotY = titleBand + row * slotHeight;
      const int                  x0 = slotX + 2 + (panelWidth - pw) / 2;
      const int                  y0 = slotY + labelBand + (panelHeight - ph) / 2;
      std::vector<unsigned char> segMask(static_cast<std::size_t>(pw) * ph, 0);
      std::vector<unsigned char> refMask(static_cast<std::size_t>(pw) * ph, 0);
      for (int py = 0; py < ph; ++py)
      {
        for (int px = 0; px < pw; ++px)
        {
          PointType point;
          point[view.fixed] = result.slicePositions[v][k];
          point[view.right] = view.rightSign > 0 ? lower[view.right] + (px + 0.5) * mmPerPixel
                                                 : upper[view.right] - (px + 0.5) * mmPerPixel;
          point[view.down] =
            view.downSign > 0 ? lower[view.down] + (py + 0.5) * mmPerPixel : upper[view.down] - (py + 0.5) * mmPerPixel;
          ContinuousIndex<double, 3> index;
          image->TransformPhysicalPointToContinuousIndex(point, index);
          unsigned char * pixel = &canvas[3 * (static_cast<std::size_t>(y0 + py) * W + (x0 + px))];
          if (interpolator->IsInsideBuffer(index))
          {
            const double t =
              (interpolator->EvaluateAtContinuousIndex(index) - window.first) / (window.second - window.first);
            pixel[0] = pixel[1] = pixel[2] =
              static_cast<unsigned char>(std::lround(255.0 * std::min(1.0, std::max(0.0, t))));
          }
          else
          {
            pixel[0] = pixel[1] = pixel[2] = 0; // outside the image
          }
          if (segmentation)
          {
            MaskImageType::IndexType voxel;
            segMask[static_cast<std::size_t>(py) * pw + px] =
              segmentation->TransformPhysicalPointToIndex(point, voxel) ? segmentation->GetPixel(voxel) : 0;
          }
          if (reference)
          {
            refMask[static_cast<std::size_t>(py) * pw + px] = Inside(reference, point);
          }
        }
      }
      // The reference twice as thick and under the segmentation: where the two coincide, both stay visible.
      if (reference)
      {
        outline(refMask, pw, ph, x0, y0, 2 * thickness, ReferenceColour);
      }
      if (segmentation && options.segmentationLabels.empty())
      {
        outline(segMask, pw, ph, x0, y0, thickness, SegmentationColour);
      }
      for (std::size_t l = 0; segmentation && l < options.segmentationLabels.size(); ++l)
      {
        std::vector<unsigned char> one(segMask.size());
        std::transform(segMask.begin(), segMask.end(), one.begin(), [l](unsigned char v) { return v == l + 1; });
        outline(one, pw, ph, x0, y0, thickness, SMSMGroupColour(static_cast<unsigned int>(l)));
      }
      if (!annotate)
      {
        continue;
      }
      // The patient's directions at the panel's edges.
      const int letterSize = std::max(8, fontSize - 2);
      DrawText(canvas, W, H, x0 + 2, y0 + ph / 2 - letterSize / 2, view.letters[0], letterSize, letterColour);
      DrawText(
        canvas, W, H, x0 + pw - letterSize, y0 + ph / 2 - letterSize / 2, view.letters[1], letterSize, letterColour);
      DrawText(canvas, W, H, x0 + pw / 2 - letterSize / 3, y0 + 1, view.letters[2], letterSize, letterColour);
      DrawText(canvas,
               W,
               H,
               x0 + pw / 2 - letterSize / 3,
               y0 + ph - (4 * letterSize) / 3,
               view.letters[3],
               letterSize,
               letterColour);
      std::ostringstream label;
      label << view.name << " "
            << "xyz"[view.fixed] << " " << Millimetres(result.slicePositions[v][k]);
      DrawText(canvas, W, H, slotX + 4, slotY + 2, label.str(), fontSize, textColour);
      // A scale bar in the first panel of each row: a round length of at most a third of the panel.
      if (column == 0)
      {
        const double length = ScaleBarLength(pw * mmPerPixel / 3.0);
        const int    bar = std::max(1, static_cast<int>(std::lround(length / mmPerPixel)));
        const int    barY = y0 + ph - 4 - 2 * thickness;
        for (int y = barY; y < barY + 2 * thickness && y < static_cast<int>(H); ++y)
        {
          for (int x = x0 + 4; x < x0 + 4 + bar && x < static_cast<int>(W); ++x)
          {
            std::copy(letterColour.begin(), letterColour.end(), &canvas[3 * (static_cast<std::size_t>(y) * W + x)]);
          }
        }
        DrawText(canvas, W, H, x0 + 4, barY - (4 * letterSize) / 3 - 2, Millimetres(length), letterSize, letterColour);
      }
    }
  }
  if (!options.title.empty())
  {
    DrawText(canvas, W, H, 6, 4, options.title, fontSize + 4, textColour);
  }
  if (!annotate)
  {
    WritePNG(canvas, W, H, pngFile);
    return result;
  }
  int       x = 6;
  const int legendY = static_cast<int>(H) - legendBand + 4;
  if (segmentation && options.segmentationLabels.empty())
  {
    x += DrawText(canvas, W, H, x, legendY, "segmentation", fontSize, SegmentationColour) + 2 * fontSize;
  }
  for (std::size_t l = 0; segmentation && l < options.segmentationLabels.size(); ++l)
  {
    x += DrawText(canvas,
                  W,
                  H,
                  x,
                  legendY,
                  options.segmentationLabels[l],
                  fontSize,
                  SMSMGroupColour(static_cast<unsigned int>(l))) +
         fontSize;
  }
  if (reference)
  {
    x += DrawText(canvas, W, H, x, legendY, "reference", fontSize, ReferenceColour) + 2 * fontSize;
  }
  if (result.dice >= 0.0)
  {
    std::ostringstream dice;
    dice << "Dice " << std::fixed << std::setprecision(3) << result.dice;
    x += DrawText(canvas, W, H, x, legendY, dice.str(), fontSize, textColour) + 2 * fontSize;
  }
  std::ostringstream frame;
  frame << "radiological (R on the left), LPS mm" << (result.zoomed ? ", zoomed" : "");
  DrawText(canvas, W, H, x, legendY, frame.str(), std::max(8, fontSize - 2), textColour);
  WritePNG(canvas, W, H, pngFile);
  return result;
}

} // end namespace itk
