/*=========================================================================
 *
 *  StableMassSpringModels: libFuzzer target for the model file reader
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The contract checked here: itk::ParseStableMassSpringModel() on any bytes either returns a model that
// passes Validate() and survives a write/read round trip, or throws itk::ExceptionObject. Any other exception,
// a crash, a sanitizer report, a hang (-timeout), a leak or more memory than .ci/fuzz.sh allows (-rss_limit_mb,
// -malloc_limit_mb: a memory bomb) fails. Accepted placement images and contour profiles are checked too.
#include "itkStableMassSpringModelFileReader.h"
#include "itkStableMassSpringModelFileWriter.h"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  const std::string                   contents(reinterpret_cast<const char *>(data), size);
  itk::StableMassSpringModel::Pointer model;
  try
  {
    model = itk::ParseStableMassSpringModel(contents, "<fuzz input>");
  }
  catch (const itk::ExceptionObject &)
  {
    return 0; // a clear refusal is the expected answer for most inputs
  }
  if (model.IsNull())
  {
    std::cerr << "ParseStableMassSpringModel returned a null model without throwing" << std::endl;
    std::abort();
  }
  // A model the reader accepted is valid: Validate() throwing here escapes and fails the run.
  model->Validate();
  const auto statistics = model->ComputeStatistics();
  (void)model->CheckSurface();
  for (const auto & normal : model->ComputeVertexNormals())
  {
    if (!std::isfinite(normal[0]) || !std::isfinite(normal[1]) || !std::isfinite(normal[2]))
    {
      std::cerr << "accepted model gives a non-finite vertex normal" << std::endl;
      std::abort();
    }
  }
  if (model->GetNumberOfMasses() > 0)
  {
    (void)model->ComputeBoundingBox();
  }
  // The placement image and the contour profiles as read: within the reader's bounds and finite.
  if (model->HasPlacementImage())
  {
    const auto & placement = model->GetPlacementImage();
    itk::StableMassSpringModel::ValidatePlacementImage(placement);
    if (placement.GetNumberOfVoxels() > (std::size_t{ 1 } << 21))
    {
      std::cerr << "accepted placement image beyond the reader's voxel bound" << std::endl;
      std::abort();
    }
  }
  const auto & settings = model->GetProfileSettings();
  for (const auto & mass : model->GetMasses())
  {
    if (!mass.profile.empty() && mass.profile.size() != settings.Width() * settings.levels)
    {
      std::cerr << "accepted contour profile of the wrong length" << std::endl;
      std::abort();
    }
    for (const float v : mass.profile)
    {
      if (!std::isfinite(v))
      {
        std::cerr << "accepted non-finite contour profile value" << std::endl;
        std::abort();
      }
    }
  }
  // What was read is written again and reads again to the same counts.
  const char *      tmp = std::getenv("TMPDIR");
  const std::string file = std::string(tmp != nullptr ? tmp : "/tmp") + "/smsm-fuzz-round-trip-" +
                           std::to_string(static_cast<long>(::getpid())) + ".vtp";
  itk::WriteStableMassSpringModel(model, file);
  auto again = itk::ReadStableMassSpringModel(file);
  std::remove(file.c_str());
  if (again->GetNumberOfMasses() != statistics.sensors || again->GetNumberOfSprings() != statistics.springs ||
      again->GetNumberOfFaces() != statistics.faces || again->GetNumberOfGroups() != statistics.groups)
  {
    std::cerr << "round trip of an accepted model changed its size" << std::endl;
    std::abort();
  }
  return 0;
}
