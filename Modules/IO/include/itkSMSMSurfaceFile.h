/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkSMSMSurfaceFile_h
#define itkSMSMSurfaceFile_h

#include "itkStableMassSpringModel.h"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace itk
{

/** World coordinate convention of an exported surface. LPS is ITK's (and the model file's): +x left, +y posterior,
 * +z superior. RAS (3D Slicer's scene, FreeSurfer, nibabel) negates x and y, a rotation by 180 degrees about z, so
 * triangles keep their orientation.
 * \ingroup StableMassSpringModels */
enum class SMSMCoordinates
{
  LPS,
  RAS
};

/** "lps" or "ras" (any case); throws an itk::ExceptionObject for anything else. */
SMSMCoordinates
SMSMCoordinatesFromString(const std::string & text);

/** The closed surface of a model for other tools: the masses its faces use (renumbered from 0 in the order of
 * the model's masses) and its triangles, outward normals (counter-clockwise seen from outside), in mm. */
struct SMSMSurfaceMesh
{
  std::vector<std::array<double, 3>>      points;
  std::vector<std::array<std::size_t, 3>> triangles;
};

/** The surface of every surface group of the model in the given coordinates. Throws an itk::ExceptionObject
 * when the model has no faces (generated with --no-surface / GenerateSurfaceOff). */
SMSMSurfaceMesh
SMSMExtractSurface(const StableMassSpringModel & model, SMSMCoordinates coordinates = SMSMCoordinates::LPS);

/** Writes the model's surface (SMSMExtractSurface: triangles only, no masses or springs) for other tools, in the
 * format its extension names: .stl (binary, vtkSTLWriter), .obj (vtkOBJWriter), .ply (binary, vtkPLYWriter) or
 * .vtp (vtkXMLPolyDataWriter). The coordinate convention is recorded where the format has room: the STL header,
 * a PLY comment and the VTP field data hold "SPACE=LPS" or "SPACE=RAS", as 3D Slicer reads them. The file is
 * written through SMSMWriteFileContents (every write checked; complete or not at all). Throws an
 * itk::ExceptionObject naming the file for another extension, a model without faces, or a failed write.
 * \ingroup StableMassSpringModels */
void
SMSMWriteSurface(const StableMassSpringModel & model,
                 const std::string &           fileName,
                 SMSMCoordinates               coordinates = SMSMCoordinates::LPS);

} // end namespace itk

#endif
