/*=========================================================================
 *
 *  StableMassSpringModels
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// Internal (not installed): conversion between the model and VTK PolyData, for the model files and the
// renderer. Only compiled sources of the module include it, so users' builds never see VTK.
#ifndef itkSMSMPolyDataConversion_h
#define itkSMSMPolyDataConversion_h

#include "itkStableMassSpringModel.h"

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <string>

namespace itk
{
/** The model as PolyData: masses as points (with vertex cells), springs as lines, faces as triangles. */
vtkSmartPointer<vtkPolyData>
SMSMModelToPolyData(const StableMassSpringModel & model);

/** The model held by PolyData written by SMSMModelToPolyData; throws with a message naming `source`. */
StableMassSpringModel::Pointer
SMSMPolyDataToModel(vtkPolyData * polyData, const std::string & source);
} // namespace itk

#endif
