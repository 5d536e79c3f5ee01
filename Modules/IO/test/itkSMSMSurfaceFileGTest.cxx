/*=========================================================================
 *
 *  StableMassSpringModels: tests of the surface export (itkSMSMSurfaceFile.h)
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "itkSMSMSurfaceFile.h"
#include "itkStableMassSpringModelGenerator.h"

#include "itkSMSMTestUtilities.h"

#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkFeatureEdges.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <array>
#include <cmath>
#include <string>

namespace
{
using ImageType = itk::Image<float, 3>;
using GeneratorType = itk::StableMassSpringModelGenerator<ImageType, ImageType>;

const std::array<double, 3> Centre{ { 5.0, -3.0, 7.0 } };
constexpr double            Radius = 10.0;

/** A model generated from a binary ball of radius 10 mm centred at (5, -3, 7) mm (LPS) on a 1 mm grid. */
itk::StableMassSpringModel::Pointer
SphereModel(bool surface = true)
{
  auto                   image = ImageType::New();
  ImageType::SizeType    size{ { 36, 36, 36 } };
  ImageType::PointType   origin;
  ImageType::SpacingType spacing(1.0);
  for (unsigned int d = 0; d < 3; ++d)
  {
    origin[d] = Centre[d] - 17.5;
  }
  image->SetRegions(ImageType::RegionType(size));
  image->SetOrigin(origin);
  image->SetSpacing(spacing);
  image->Allocate();
  for (itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    ImageType::PointType p;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    double r2 = 0.0;
    for (unsigned int d = 0; d < 3; ++d)
    {
      r2 += (p[d] - Centre[d]) * (p[d] - Centre[d]);
    }
    it.Set(r2 <= Radius * Radius ? 1.0f : 0.0f);
  }
  auto generator = GeneratorType::New();
  generator->SetSegmentation(image);
  generator->SetGenerateSurface(surface);
  generator->SetSurfaceEdgeLength(2.5);
  generator->SetSurfaceTargetNumberOfFaces(0);
  generator->StorePlacementImageOff();
  generator->Update();
  itk::StableMassSpringModel::Pointer model = generator->GetOutput();
  return model;
}

template <typename TReader>
vtkSmartPointer<vtkPolyData>
ReadWith(const std::string & file)
{
  vtkNew<TReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  return reader->GetOutput();
}

/** The file read back with VTK's reader of its format (STL's points merged, as Slicer reads it). */
vtkSmartPointer<vtkPolyData>
ReadBack(const std::string & file)
{
  const std::string extension = file.substr(file.rfind('.'));
  if (extension == ".stl")
  {
    return ReadWith<vtkSTLReader>(file);
  }
  if (extension == ".obj")
  {
    return ReadWith<vtkOBJReader>(file);
  }
  if (extension == ".ply")
  {
    return ReadWith<vtkPLYReader>(file);
  }
  return ReadWith<vtkXMLPolyDataReader>(file);
}

/** Edges on the boundary or shared by more than two triangles (0 for a closed manifold surface). */
vtkIdType
OpenOrNonManifoldEdges(vtkPolyData * surface)
{
  vtkNew<vtkFeatureEdges> edges;
  edges->SetInputData(surface);
  edges->BoundaryEdgesOn();
  edges->NonManifoldEdgesOn();
  edges->FeatureEdgesOff();
  edges->ManifoldEdgesOff();
  edges->Update();
  return edges->GetOutput()->GetNumberOfCells();
}
} // namespace

TEST(SMSMSurfaceFile, EveryFormatReadsBackAsTheClosedSurfaceInItsCoordinates)
{
  const auto model = SphereModel();
  const auto faces = model->GetFaces().size();
  ASSERT_GT(faces, 100u);
  itk::SMSMTest::TemporaryFolder folder("smsm-surface");
  for (const std::string coordinates : { "lps", "ras" })
  {
    const auto   convention = itk::SMSMCoordinatesFromString(coordinates);
    const double sign = coordinates == "ras" ? -1.0 : 1.0;
    const auto   mesh = itk::SMSMExtractSurface(*model, convention);
    EXPECT_EQ(mesh.triangles.size(), faces);
    EXPECT_LT(mesh.points.size(), model->GetMasses().size()); // the surface's masses alone
    for (const std::string extension : { ".stl", ".obj", ".ply", ".vtp" })
    {
      SCOPED_TRACE(coordinates + extension);
      const std::string file = folder.File("surface-" + coordinates + extension);
      itk::SMSMWriteSurface(*model, file, convention);
      const auto surface = ReadBack(file);
      ASSERT_EQ(surface->GetNumberOfPolys(), static_cast<vtkIdType>(faces));
      EXPECT_EQ(surface->GetNumberOfVerts(), 0);
      EXPECT_EQ(surface->GetNumberOfLines(), 0);
      EXPECT_EQ(surface->GetNumberOfPoints(), static_cast<vtkIdType>(mesh.points.size()));
      EXPECT_EQ(OpenOrNonManifoldEdges(surface), 0);
      // Centre and radius in the chosen frame (RAS: x and y negated), and the enclosed volume with outward
      // triangles (positive), close to the ball's.
      std::array<double, 3> mean{ { 0.0, 0.0, 0.0 } };
      for (vtkIdType i = 0; i < surface->GetNumberOfPoints(); ++i)
      {
        const double * p = surface->GetPoint(i);
        for (unsigned int d = 0; d < 3; ++d)
        {
          mean[d] += p[d] / static_cast<double>(surface->GetNumberOfPoints());
        }
      }
      EXPECT_NEAR(mean[0], sign * Centre[0], 0.3);
      EXPECT_NEAR(mean[1], sign * Centre[1], 0.3);
      EXPECT_NEAR(mean[2], Centre[2], 0.3);
      double radius = 0.0;
      for (vtkIdType i = 0; i < surface->GetNumberOfPoints(); ++i)
      {
        const double * p = surface->GetPoint(i);
        radius +=
          std::sqrt((p[0] - sign * Centre[0]) * (p[0] - sign * Centre[0]) +
                    (p[1] - sign * Centre[1]) * (p[1] - sign * Centre[1]) + (p[2] - Centre[2]) * (p[2] - Centre[2])) /
          static_cast<double>(surface->GetNumberOfPoints());
      }
      EXPECT_NEAR(radius, Radius, 0.75);
      double               volume = 0.0;
      vtkNew<vtkIdList>    ids;
      vtkCellArray * const polys = surface->GetPolys();
      for (polys->InitTraversal(); polys->GetNextCell(ids);)
      {
        ASSERT_EQ(ids->GetNumberOfIds(), 3);
        const double *              a = surface->GetPoint(ids->GetId(0));
        const std::array<double, 3> p0{ { a[0], a[1], a[2] } };
        const double *              b = surface->GetPoint(ids->GetId(1));
        const std::array<double, 3> p1{ { b[0], b[1], b[2] } };
        const double *              c = surface->GetPoint(ids->GetId(2));
        volume += (p0[0] * (p1[1] * c[2] - p1[2] * c[1]) - p0[1] * (p1[0] * c[2] - p1[2] * c[0]) +
                   p0[2] * (p1[0] * c[1] - p1[1] * c[0])) /
                  6.0;
      }
      EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI * Radius * Radius * Radius, 0.12 * 4.0 / 3.0 * M_PI * 1000.0);
    }
    // The frame is recorded where the format has room for it, as 3D Slicer reads it.
    const std::string space = coordinates == "ras" ? "SPACE=RAS" : "SPACE=LPS";
    EXPECT_EQ(itk::SMSMTest::ReadTextFile(folder.File("surface-" + coordinates + ".stl")).substr(0, 9), space);
    EXPECT_NE(itk::SMSMTest::ReadTextFile(folder.File("surface-" + coordinates + ".ply")).find("comment " + space),
              std::string::npos);
  }
}

TEST(SMSMSurfaceFile, BadRequestsThrowNamingTheFile)
{
  const auto                     model = SphereModel();
  itk::SMSMTest::TemporaryFolder folder("smsm-surface-bad");
  const auto                     messageOf = [](const auto & f) {
    try
    {
      f();
    }
    catch (const itk::ExceptionObject & e)
    {
      return std::string(e.GetDescription());
    }
    return std::string();
  };
  const std::string png = folder.File("surface.png");
  EXPECT_NE(messageOf([&] { itk::SMSMWriteSurface(*model, png); }).find(".stl, .obj, .ply or .vtp"), std::string::npos);
  EXPECT_FALSE(itksys::SystemTools::FileExists(png));
  const std::string missing = folder.File("no-such-folder/surface.stl");
  EXPECT_NE(messageOf([&] { itk::SMSMWriteSurface(*model, missing); }).find(missing), std::string::npos);
  EXPECT_NE(messageOf([] { itk::SMSMCoordinatesFromString("xyz"); }).find("lps"), std::string::npos);
  const auto noSurface = SphereModel(false);
  EXPECT_NE(messageOf([&] { itk::SMSMWriteSurface(*noSurface, folder.File("s.stl")); }).find("no surface"),
            std::string::npos);
  EXPECT_FALSE(itksys::SystemTools::FileExists(folder.File("s.stl")));
}
