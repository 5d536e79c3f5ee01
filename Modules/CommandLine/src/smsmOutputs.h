/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
// The outputs of a command, as one transaction. Every command declares its inputs and its outputs before it
// works; the declaration refuses (usage error, exit code 2) an output that would overwrite an input or another
// output of the same command (same device and inode for existing files, same canonical path otherwise, or a file
// inside a DICOM folder input), an output whose extension is of the wrong kind, and (runtime error, exit code 1)
// an output folder that is missing or not writable. The files are written into a temporary folder beside their
// final place (".smsm-PID-N") and renamed into place by Commit(), all together; a command that fails, or is
// interrupted (SIGINT, SIGTERM, SIGHUP), leaves none of its outputs and no temporary file.
#ifndef smsmOutputs_h
#define smsmOutputs_h

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace smsm
{

/** What a file holds: decides the accepted extensions. */
enum class FileKind
{
  Image,   // .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd
  Model,   // .vtp
  Surface, // .stl, .obj, .ply, .vtp
  Png,     // .png
  Json,    // .json
  Html,    // .html, .htm
  Any
};

/** The accepted extensions of a kind, for messages: ".nii.gz, .nii, .nrrd, .nhdr, .mha or .mhd". */
std::string
ExtensionsOf(FileKind kind);

class OutputTransaction
{
public:
  explicit OutputTransaction(std::string command);
  /** Removes every temporary (and the folders the transaction created) unless Commit() succeeded. */
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction &) = delete;
  OutputTransaction &
  operator=(const OutputTransaction &) = delete;

  /** An input file or folder; `option` names it in messages ("MODEL", "--image"). Empty paths are ignored. */
  void
  AddInput(const std::string & path, const std::string & option);

  /** An output file: checks it (see above) and returns the temporary name to write it to (same extension). An
   * empty path is ignored and gives an empty name. */
  std::string
  AddOutput(const std::string & path, FileKind kind, const std::string & option);

  /** An output folder holding the given files (relative names, which may contain one folder level, such as
   * "sample/image.nii.gz"): checks each as AddOutput does and returns the temporary folder to write them in,
   * under the same relative names. The folder is created when missing (and removed again on failure). */
  std::string
  AddOutputFolder(const std::string &                                   folder,
                  const std::vector<std::pair<std::string, FileKind>> & files,
                  const std::string &                                   option);

  /** Runs `write`; an exception from it is rethrown with the user's paths in place of the temporary ones. */
  void
  Write(const std::function<void()> & write) const;

  /** Renames every output into place (signals are held back meanwhile). Throws when interrupted before, or when
   * a rename fails (then the outputs already renamed are removed again). */
  void
  Commit();

  /** The user's name of a temporary path (for messages). */
  std::string
  UserPath(const std::string & text) const;

private:
  struct Input
  {
    std::string path;
    std::string option;
  };
  struct Output
  {
    std::string temporary;
    std::string final;
  };
  struct TemporaryFolder
  {
    std::string path;      // .../.smsm-PID-N
    std::string finalPath; // the folder the outputs go to
  };

  void
  CheckConflicts(const std::string & path, FileKind kind, const std::string & option);
  std::string
  TemporaryFolderFor(const std::string & directory);
  void
  Rollback();

  std::string                  m_Command;
  std::vector<Input>           m_Inputs;
  std::vector<Input>           m_Outputs; // final paths, for the conflict checks
  std::vector<Output>          m_Files;
  std::vector<TemporaryFolder> m_Folders;
  std::vector<std::string>     m_CreatedFolders;
  bool                         m_Committed{ false };
};

/** Installs the handlers of SIGINT, SIGTERM and SIGHUP (main() calls it once). While an InterruptGuard is alive,
 * a signal only sets the flag (Interrupted()), so a command polling it stops cleanly; otherwise, or at a second
 * signal, the handler removes the temporaries of the transactions alive, prints one line and exits with 1. */
void
InstallSignalHandlers();

} // namespace smsm

#endif
