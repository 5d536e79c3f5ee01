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
#include <string>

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
};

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
 * of the groups and the title.
 *
 * Needs an X display (run under xvfb-run from the Debian package xvfb when there is none): when none is
 * available an itk::ExceptionObject says so before any window is created, so the program never aborts.
 * Throws also for an empty model, a bad size or a file that cannot be written.
 *
 * \ingroup StableMassSpringModels */
void
RenderSMSMModel(const StableMassSpringModel & model, const std::string & pngFile, const SMSMRenderOptions & options);

/** Writes a PNG with three orthogonal slices of `image` side by side (axial: index axes i to the right and j
 * down; coronal: i right, k up; sagittal: j right, k up), drawn with square pixels in physical proportions.
 * The slices pass through the centroid of the segmentation (or of the reference when there is no
 * segmentation, or through the image centre when there is neither). The grey values are windowed between the
 * 1st and 99th percentile of the image. The outline of the segmentation is drawn in green, that of the
 * reference in magenta, with a legend; both may be on other grids than the image (they are sampled at the
 * physical position of every pixel) and both may be null.
 *
 * The picture is composed in memory (no OpenGL), so this needs no display. Throws for a null or empty image,
 * a bad size, or a file that cannot be written.
 *
 * \ingroup StableMassSpringModels */
void
RenderSMSMSlices(const Image<float, 3> *         image,
                 const Image<unsigned char, 3> * segmentation,
                 const Image<unsigned char, 3> * reference,
                 const std::string &             pngFile,
                 const SMSMRenderOptions &       options);

} // end namespace itk

#endif
