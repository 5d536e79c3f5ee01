/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMRendering_h
#define itkSMSMRendering_h

#include "itkImage.h"
#include "itkStableMassSpringModel.h"

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace itk
{

/** \brief Options of RenderSMSMModel() and RenderSMSMSlices().
 * \ingroup StableMassSpringModels
 */
struct SMSMRenderOptions
{
  /** Size of the picture in pixels. */
  unsigned int width{ 800 };
  unsigned int height{ 800 };
  /** Model pictures: a named view, "front" (looking along +y, the world z axis up), "side" (looking along -x),
   * "top" (looking along -z, -y up) or "iso" (front turned by azimuth 45 and elevation 30 degrees); or empty
   * for the front view. The azimuth and elevation (degrees) below turn the camera further about the model. */
  std::string view{ "iso" };
  double      azimuth{ 0.0 };
  double      elevation{ 0.0 };
  /** Background colour, RGB in [0, 1]. */
  std::array<double, 3> background{ { 1.0, 1.0, 1.0 } };
  /** Text written at the top of the picture (nothing if empty). */
  std::string title;
  /** Model pictures: radius of the mass spheres in mm; 0 chooses 12% of the mean spring length. */
  double massRadius{ 0.0 };
  /** Model pictures: opacity of the faces in [0, 1]. */
  double faceOpacity{ 0.35 };
  /** Model pictures: the closed surface alone (the faces, opaque), without masses and springs. */
  bool surfaceOnly{ false };
  /** Model pictures: what colours the surface. Group: each sensor group its colour (SMSMGroupColour). The others
   * draw the surface alone with a colour bar: Displacement, each mass's distance (mm) from its place in the rest
   * shape after the best rigid fit of the rest shape onto the model (0 for a model as generated), from blue (0) to
   * red (the largest); Quality, the per-mass quality in [0, 1] that a segmentation stores in its output model, from
   * red (0) to green (1). */
  enum class Colouring
  {
    Group,
    Displacement,
    Quality
  };
  Colouring colouring{ Colouring::Group };
  /** Segmentation pictures: the label to draw (NaN: every label, each in its own colour when there are at most
   * MaximumDrawnLabels, else every non-zero voxel as one object). */
  double                        label{ std::numeric_limits<double>::quiet_NaN() };
  static constexpr unsigned int MaximumDrawnLabels = 32;
  /** Slice pictures: slices per view (1 to MaximumSlices). One gives the three views side by side through the
   * structure's centroid; more give a mosaic, a row per view with the slices spread evenly through the structure. */
  unsigned int                  slices{ 1 };
  static constexpr unsigned int MaximumSlices = 16;
  /** Slice pictures: show the structure (the segmentation and the reference) with a margin of half its extent,
   * at least 10 mm, within the image, rather than the whole image. Without a structure the whole image is shown. */
  bool zoom{ true };
  /** Slice pictures: the names of the segmentation's values 1, 2, ... when it is a label map of several structures
   * given as indices (smsm render-slices does so): each value's outline in its own colour (SMSMGroupColour(value -
   * 1)) and its name in the legend. Empty: one outline of every non-zero voxel. */
  std::vector<std::string> segmentationLabels;
};

/** What RenderSMSMSlices() drew. */
struct SMSMSliceRendering
{
  /** Dice of the segmentation and the reference (on the segmentation's grid), -1 unless both were given. */
  double dice{ -1.0 };
  /** The scale of every panel. */
  double millimetresPerPixel{ 0.0 };
  /** True when the panels show the structure, not the whole image. */
  bool zoomed{ false };
  /** The physical (LPS) coordinate of each slice along its view's fixed axis: axial z, coronal y, sagittal x. */
  std::vector<double> slicePositions[3];
};

/** What RenderSMSMModel() and RenderSMSMSegmentation() drew. */
struct SMSMSurfaceRendering
{
  /** Triangles of the surface, and the triangles drawn (fewer when the surface was decimated for display). */
  std::size_t triangles{ 0 };
  std::size_t drawnTriangles{ 0 };
  /** True when masses were drawn as spheres (false: as points, for a large model, or not at all). */
  bool massGlyphs{ false };
  /** Colour bar range (Displacement and Quality colouring), else 0 and 0. */
  double minimum{ 0.0 };
  double maximum{ 0.0 };
  /** Segmentations: the labels drawn, each as one object (one value 1 when every non-zero voxel is one object). */
  std::vector<double> labels;
};

/** Models of more faces than this, and segmentation surfaces of more triangles, are decimated for display (point
 * binning, vtkBinnedDecimation, with bins of two pixels of an object that fills the picture's smaller side), so that a
 * picture of a large model takes seconds; models of more masses than MassGlyphLimit draw their masses as points, not
 * spheres. */
constexpr std::size_t SMSMDisplayTriangleLimit = 200000;
constexpr std::size_t SMSMMassGlyphLimit = 20000;

/** The colour (RGB bytes) used for sensor group `group`: distinct, saturated colours for the first groups,
 * then a deterministic sequence. Links between groups are drawn grey (128, 128, 128). */
std::array<unsigned char, 3>
SMSMGroupColour(unsigned int group);

/** True when an X display can be opened, which VTK's off-screen rendering needs on Debian (GLX). When it
 * cannot, `reason` (if given) says why (DISPLAY unset, or the X server refuses the connection). */
bool
SMSMRenderingDisplayAvailable(std::string * reason = nullptr);

/** Renders a model into a PNG file with VTK off-screen rendering: masses as spheres coloured by sensor group,
 * springs as thin lines in their group's colour (links between groups grey), faces translucent, a legend
 * of the groups and the title. options.surfaceOnly draws the faces alone, opaque; options.colouring other than
 * Group colours the surface by each mass's displacement from the rest shape or by its quality, with a colour bar.
 * A model of more than SMSMMassGlyphLimit masses draws its masses as points, and a surface of more than
 * SMSMDisplayTriangleLimit triangles is decimated for display. Letters at the picture's edges name the patient
 * directions (LPS: L, R, P, A, S, I) where a view looks along an axis.
 *
 * Needs an X display (run under xvfb-run from the Debian package xvfb when there is none): when none is
 * available an itk::ExceptionObject says so before any window is created, so the program never aborts.
 * Throws also for an empty model, a bad size, a file that cannot be written, a surface colouring of a model
 * without faces, and Quality colouring of a model that stores no per-mass quality (one that was not segmented).
 *
 * \ingroup StableMassSpringModels */
SMSMSurfaceRendering
RenderSMSMModel(const StableMassSpringModel & model, const std::string & pngFile, const SMSMRenderOptions & options);

/** The checks of its input that RenderSMSMModel() makes before it opens a display (the same exceptions), for a
 * caller that reports bad input before it starts a virtual display. */
void
SMSMCheckModelForRendering(const StableMassSpringModel & model, const SMSMRenderOptions & options);

/** The checks of its input that RenderSMSMSegmentation() makes before it opens a display (the same exceptions);
 * returns the segmentation's labels (its distinct non-zero values) in ascending order. */
std::vector<double>
SMSMCheckSegmentationForRendering(const Image<float, 3> *   segmentation,
                                  const std::string &       name,
                                  const SMSMRenderOptions & options);

/** Renders a segmentation (a binary mask or a label map) into a PNG file as the surfaces of its objects: discrete
 * flying edges (vtkDiscreteFlyingEdges3D) on the voxels, placed in the patient frame (LPS mm: the image's origin,
 * spacing and direction honoured, as in the model pictures and RenderSMSMSlices()), each label in its own colour
 * with a legend of the labels and their voxel counts. options.label draws one label; a segmentation of more than
 * MaximumDrawnLabels labels is drawn as one object (every non-zero voxel). The views and the camera are those of
 * RenderSMSMModel(), so a model and its segmentation drawn with the same options line up.
 *
 * Needs an X display, as RenderSMSMModel(). Throws, naming `name` (the file), for a null or empty segmentation (no
 * non-zero voxel), a label it does not hold (the message lists its labels), an image of non-integer values or more
 * than 4096 distinct values (an intensity image, not a segmentation), a bad size or a file that cannot be written.
 *
 * \ingroup StableMassSpringModels */
SMSMSurfaceRendering
RenderSMSMSegmentation(const Image<float, 3> *   segmentation,
                       const std::string &       name,
                       const std::string &       pngFile,
                       const SMSMRenderOptions & options);

/** Writes a PNG of axial, coronal and sagittal slices of `image` through a structure, with the outlines of the
 * segmentation (green) and of the reference (magenta, drawn twice as thick and underneath, so that both stay
 * visible where they coincide), and returns what it drew.
 *
 * The views are in the patient's frame, not the image's index frame, so that any storage order or orientation gives
 * the same picture: the radiological convention (the patient's right on the screen's left; axial with anterior at
 * the top, coronal and sagittal with superior at the top, sagittal with anterior on the left). Letters at the edges
 * of every panel name the directions, each panel names its slice (LPS mm), the first panel of each row has a scale
 * bar, and the legend gives the Dice of the two masks when both are given. options.slices chooses one slice per
 * view or a mosaic, options.zoom whether to show the structure or the whole image. The masks may lie on other
 * grids than the image (they are sampled at the physical position of every pixel) and both may be null. The grey
 * values are windowed between the 1st and 99th percentile of the image; outside the image is black.
 *
 * The picture is composed in memory (no OpenGL), so this needs no display. Throws for a null or empty image,
 * a bad size or number of slices, or a file that cannot be written.
 *
 * \ingroup StableMassSpringModels */
SMSMSliceRendering
RenderSMSMSlices(const Image<float, 3> *         image,
                 const Image<unsigned char, 3> * segmentation,
                 const Image<unsigned char, 3> * reference,
                 const std::string &             pngFile,
                 const SMSMRenderOptions &       options);

} // end namespace itk

#endif
