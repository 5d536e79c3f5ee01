/*=========================================================================
 *
 *  StableMassSpringModels: the HTML report of a segmentation
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef smsmReport_h
#define smsmReport_h

#include "smsmCommand.h"

#include <string>

namespace smsm
{

/** What a report shows. */
struct ReportInputs
{
  std::string image;
  std::string seriesUID;
  std::string segmentation;
  /** Optional: a reference segmentation (its outline, Dice and distances). */
  std::string reference;
  /** Optional: the JSON summary of `smsm segment --json` (its text): quality, placement, times, warnings. */
  std::string summary;
  std::string title;
  /** NiiVue's UMD bundle (niivue.umd.js) for the interactive viewer; empty: NiiVueBundle() finds it. */
  std::string niivue;
};

/** The NiiVue bundle to embed: `requested` when given (it must exist), else $SMSM_NIIVUE, else the one the build
 * fetched, else the installed one beside the program (../share/StableMassSpringModels/niivue.umd.js); empty when
 * there is none (the report then has the static pictures only). */
std::string
NiiVueBundle(const std::string & requested);

/** Writes one self-contained HTML page to `htmlFile`: the quality score and the placement figures (from the
 * summary), the volumes, the Dice and distances against the reference, the warnings, static mosaics of the three
 * views, and, when a NiiVue bundle is found, an interactive viewer of the image with the outlines in three planes
 * and in 3D. Nothing on the page is loaded from elsewhere. Returns whether the viewer is in it. */
bool
WriteReport(const ReportInputs & inputs, const std::string & htmlFile, const GlobalOptions & global);

} // namespace smsm

#endif
