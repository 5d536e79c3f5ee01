/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmChecks.h"

#include "smsmCommand.h"
#include "smsmOptions.h"

#include "itkContinuousIndex.h"

#include <cmath>

namespace smsm
{

void
CheckInitialTransform(const itk::Transform<double, 3, 3> * transform,
                      const itk::StableMassSpringModel &   model,
                      const itk::ImageBase<3> *            image,
                      const std::string &                  fileName)
{
  const auto & masses = model.GetMasses();
  if (transform == nullptr || masses.empty())
  {
    return;
  }
  itk::Point<double, 3> centre;
  centre.Fill(0.0);
  double extent = 0.0;
  for (const auto & mass : masses)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      centre[d] += mass.position[d] / static_cast<double>(masses.size());
    }
  }
  for (const auto & mass : masses)
  {
    extent = std::max(extent, mass.position.EuclideanDistanceTo(centre));
  }
  // The Jacobian by central differences over a tenth of the model's size: any transform type, its local scale.
  const double h = std::max(1e-3, 0.1 * extent);
  double       J[3][3];
  const auto   mappedCentre = transform->TransformPoint(centre);
  bool         finite = true;
  for (unsigned int j = 0; j < 3; ++j)
  {
    auto plus = centre;
    auto minus = centre;
    plus[j] += h;
    minus[j] -= h;
    const auto a = transform->TransformPoint(plus);
    const auto b = transform->TransformPoint(minus);
    for (unsigned int i = 0; i < 3; ++i)
    {
      J[i][j] = (a[i] - b[i]) / (2.0 * h);
      finite = finite && std::isfinite(J[i][j]) && std::isfinite(mappedCentre[i]);
    }
  }
  const double determinant = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                             J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                             J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
  if (!finite || !std::isfinite(determinant))
  {
    throw CommandError("Initial transform '" + Printable(fileName, 200) +
                       "' maps the model to non-finite points: check its parameters");
  }
  const double scale = std::cbrt(std::fabs(determinant));
  if (!(scale >= MinimumPlacementScale) || !(scale <= MaximumPlacementScale))
  {
    throw CommandError("Initial transform '" + Printable(fileName, 200) + "' scales the model by " +
                       ShortNumber(scale) + " (Jacobian determinant " + ShortNumber(determinant) + ")" +
                       (scale < 1e-6 ? ", it is singular" : "") + "; give a transform whose scale is in [" +
                       ShortNumber(MinimumPlacementScale) + ", " + ShortNumber(MaximumPlacementScale) +
                       "] (it maps model points, in mm, to image points)");
  }
  if (image != nullptr)
  {
    const auto region = image->GetLargestPossibleRegion();
    for (const auto & mass : masses)
    {
      itk::ContinuousIndex<double, 3> index;
      image->TransformPhysicalPointToContinuousIndex(transform->TransformPoint(mass.position), index);
      bool inside = true;
      for (unsigned int d = 0; d < 3; ++d)
      {
        inside = inside && index[d] >= static_cast<double>(region.GetIndex(d)) - 0.5 &&
                 index[d] <= static_cast<double>(region.GetIndex(d) + region.GetSize(d)) - 0.5;
      }
      if (inside)
      {
        return;
      }
    }
    throw CommandError("Initial transform '" + Printable(fileName, 200) +
                       "' places the model entirely outside the image (the model's centre lands at " +
                       ShortNumber(mappedCentre[0]) + ", " + ShortNumber(mappedCentre[1]) + ", " +
                       ShortNumber(mappedCentre[2]) +
                       " mm): give a transform from model points to image points (mm, world coordinates)");
  }
}

void
CheckLandmarksSpread(const std::vector<itk::Point<double, 3>> & points, const std::string & fileName)
{
  if (points.size() < 3)
  {
    return; // the filter asks for at least 4 pairs
  }
  // Collinear (or coincident) points: the largest cross product of two spans is ~0 against the spread.
  double      longest = 0.0;
  std::size_t far = 0;
  for (std::size_t i = 1; i < points.size(); ++i)
  {
    const double d = points[i].EuclideanDistanceTo(points[0]);
    if (d > longest)
    {
      longest = d;
      far = i;
    }
  }
  double area = 0.0;
  if (longest > 0.0)
  {
    const auto u = points[far] - points[0];
    for (const auto & p : points)
    {
      const auto   v = p - points[0];
      const double cx = u[1] * v[2] - u[2] * v[1];
      const double cy = u[2] * v[0] - u[0] * v[2];
      const double cz = u[0] * v[1] - u[1] * v[0];
      area = std::max(area, std::sqrt(cx * cx + cy * cy + cz * cz));
    }
  }
  if (!(longest > 0.0) || area < 1e-6 * longest * longest)
  {
    throw CommandError("Landmark file '" + Printable(fileName, 200) + "': its " + std::to_string(points.size()) +
                       " points are " + (longest > 0.0 ? "collinear" : "all the same point") +
                       ", so they do not determine a placement; give points that span a plane or, better, a volume");
  }
}

void
CheckSegmentationNotEmpty(std::size_t voxels, const std::string & output)
{
  if (voxels == 0)
  {
    throw CommandError("The segmentation for '" + Printable(output, 200) +
                       "' is empty: the placed model covers no voxel of the image (placed outside it, or collapsed); "
                       "check --initial-transform or --landmarks; nothing was written");
  }
}

} // namespace smsm
