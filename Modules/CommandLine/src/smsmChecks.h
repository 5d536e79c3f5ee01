/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Checks of a command's inputs that need the data (not only the command line): the placement of a model in an
// image, the landmarks, the size of what a command is about to build. Each throws smsm::CommandError (exit code
// 1) with one line that names the file, what is wrong and what to do.
#ifndef smsmChecks_h
#define smsmChecks_h

#include "itkImage.h"
#include "itkStableMassSpringModel.h"
#include "itkTransform.h"

#include <string>
#include <vector>

namespace smsm
{

/** The initial transform must map the model to a non-degenerate, finite shape (local scale, the cube root of the
 * determinant of its Jacobian at the model's centre, in [MinimumPlacementScale, MaximumPlacementScale]) and put at
 * least one mass inside the image. */
void
CheckInitialTransform(const itk::Transform<double, 3, 3> * transform,
                      const itk::StableMassSpringModel &   model,
                      const itk::ImageBase<3> *            image,
                      const std::string &                  fileName);

inline constexpr double MinimumPlacementScale = 0.05;
inline constexpr double MaximumPlacementScale = 20.0;

/** Landmarks must not be coincident or collinear (they must span a plane), on either side. */
void
CheckLandmarksSpread(const std::vector<itk::Point<double, 3>> & points, const std::string & fileName);

/** An empty segmentation is an error: says why it may be empty and what to do. */
void
CheckSegmentationNotEmpty(std::size_t voxels, const std::string & output);

} // namespace smsm

#endif
