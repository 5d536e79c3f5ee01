/*=========================================================================
 *
 *  StableMassSpringModels: the smsm command-line program
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#include "smsmOutputs.h"

#include "smsmCommand.h"
#include "smsmOptions.h"

#include "itkMacro.h"
#include "itksys/Directory.hxx"
#include "itksys/SystemTools.hxx"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace smsm
{
namespace
{
// ---------------------------------------------------------------------------------------------------------------
// Signals. The handler may only use async-signal-safe calls: the temporary folders to remove are kept in a fixed
// table of C strings, and removed with open/getdents64/unlinkat.
constexpr int              MaximumFolders = 64;
constexpr int              MaximumPathLength = 4096;
char                       g_Folders[MaximumFolders][MaximumPathLength];
volatile char              g_FolderUsed[MaximumFolders];
char                       g_Created[MaximumFolders][MaximumPathLength];
volatile char              g_CreatedUsed[MaximumFolders];
volatile std::sig_atomic_t g_Interrupted = 0;
volatile std::sig_atomic_t g_Polling = 0;
volatile std::sig_atomic_t g_Finished = 0; // a transaction committed: a late signal changes nothing

struct LinuxDirent64
{
  std::uint64_t  d_ino;
  std::int64_t   d_off;
  unsigned short d_reclen;
  unsigned char  d_type;
  char           d_name[1];
};

/** Removes a folder and everything in it (two levels of subfolders), with async-signal-safe calls only. */
void
RemoveTree(const char * path, int depth)
{
  const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd >= 0)
  {
    for (int pass = 0; pass < 3; ++pass)
    {
      ::lseek(fd, 0, SEEK_SET);
      alignas(8) char buffer[4096];
      bool            removed = false;
      for (;;)
      {
        const long n = ::syscall(SYS_getdents64, fd, buffer, sizeof(buffer));
        if (n <= 0)
        {
          break;
        }
        for (long offset = 0; offset < n;)
        {
          const auto * entry = reinterpret_cast<const LinuxDirent64 *>(buffer + offset);
          offset += entry->d_reclen;
          const char * name = entry->d_name;
          if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0)
          {
            continue;
          }
          if (::unlinkat(fd, name, 0) == 0)
          {
            removed = true;
            continue;
          }
          if (depth < 3)
          {
            char         child[MaximumPathLength];
            const size_t a = std::strlen(path);
            const size_t b = std::strlen(name);
            if (a + b + 2 < sizeof(child))
            {
              std::memcpy(child, path, a);
              child[a] = '/';
              std::memcpy(child + a + 1, name, b + 1);
              RemoveTree(child, depth + 1);
              removed = true;
            }
          }
        }
      }
      if (!removed)
      {
        break;
      }
    }
    ::close(fd);
  }
  ::rmdir(path);
}

void
Say(const char * text)
{
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

extern "C" void
OnSignal(int)
{
  if (g_Finished != 0)
  {
    return;
  }
  const bool first = g_Interrupted == 0;
  g_Interrupted = 1;
  if (first && g_Polling > 0)
  {
    return; // the command stops at its next check and cleans up itself
  }
  for (int i = 0; i < MaximumFolders; ++i)
  {
    if (g_FolderUsed[i])
    {
      RemoveTree(g_Folders[i], 0);
    }
  }
  for (int i = MaximumFolders - 1; i >= 0; --i)
  {
    if (g_CreatedUsed[i])
    {
      ::rmdir(g_Created[i]);
    }
  }
  Say("smsm: error: interrupted; no output file was written\n");
  ::_exit(1);
}

int
Register(char (*table)[MaximumPathLength], volatile char * used, const std::string & path)
{
  for (int i = 0; i < MaximumFolders; ++i)
  {
    if (!used[i] && path.size() + 1 < static_cast<std::size_t>(MaximumPathLength))
    {
      std::memcpy(table[i], path.c_str(), path.size() + 1);
      std::atomic_signal_fence(std::memory_order_seq_cst);
      used[i] = 1;
      return i;
    }
  }
  return -1;
}

void
Unregister(char (*table)[MaximumPathLength], volatile char * used, const std::string & path)
{
  for (int i = 0; i < MaximumFolders; ++i)
  {
    if (used[i] && path == table[i])
    {
      used[i] = 0;
      std::atomic_signal_fence(std::memory_order_seq_cst);
    }
  }
}

/** Holds SIGINT, SIGTERM and SIGHUP back while alive. */
class SignalBlock
{
public:
  SignalBlock()
  {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    ::pthread_sigmask(SIG_BLOCK, &set, &m_Previous);
  }
  ~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &m_Previous, nullptr); }
  SignalBlock(const SignalBlock &) = delete;
  SignalBlock &
  operator=(const SignalBlock &) = delete;

private:
  sigset_t m_Previous;
};

// ---------------------------------------------------------------------------------------------------------------
// Paths.
namespace fs = std::filesystem;

struct FileIdentity
{
  bool        exists{ false };
  bool        folder{ false };
  dev_t       device{ 0 };
  ino_t       inode{ 0 };
  std::string canonical;
};

FileIdentity
Identify(const std::string & path)
{
  FileIdentity id;
  struct stat  s;
  if (::stat(path.c_str(), &s) == 0)
  {
    id.exists = true;
    id.folder = S_ISDIR(s.st_mode);
    id.device = s.st_dev;
    id.inode = s.st_ino;
  }
  std::error_code error;
  fs::path        canonical = fs::weakly_canonical(fs::absolute(path, error), error);
  id.canonical = error ? path : canonical.lexically_normal().string();
  while (id.canonical.size() > 1 && id.canonical.back() == '/')
  {
    id.canonical.pop_back();
  }
  return id;
}

bool
SameFile(const FileIdentity & a, const FileIdentity & b)
{
  if (a.exists && b.exists)
  {
    return a.device == b.device && a.inode == b.inode;
  }
  return a.canonical == b.canonical;
}

bool
Inside(const FileIdentity & file, const FileIdentity & folder)
{
  return folder.folder && file.canonical.size() > folder.canonical.size() &&
         file.canonical.compare(0, folder.canonical.size(), folder.canonical) == 0 &&
         file.canonical[folder.canonical.size()] == '/';
}

bool
EndsWith(const std::string & text, const std::string & end)
{
  return text.size() >= end.size() && text.compare(text.size() - end.size(), end.size(), end) == 0;
}

std::vector<std::string>
Extensions(FileKind kind)
{
  switch (kind)
  {
    case FileKind::Image:
      return { ".nii.gz", ".nii", ".nrrd", ".nhdr", ".mha", ".mhd" };
    case FileKind::Model:
      return { ".vtp" };
    case FileKind::Surface:
      return { ".stl", ".obj", ".ply", ".vtp" };
    case FileKind::Png:
      return { ".png" };
    case FileKind::Json:
      return { ".json" };
    case FileKind::Html:
      return { ".html", ".htm" };
    case FileKind::Any:
      break;
  }
  return {};
}

const char *
KindName(FileKind kind)
{
  switch (kind)
  {
    case FileKind::Image:
      return "an image";
    case FileKind::Model:
      return "a model";
    case FileKind::Surface:
      return "a surface";
    case FileKind::Png:
      return "a PNG picture";
    case FileKind::Json:
      return "a JSON file";
    case FileKind::Html:
      return "an HTML page";
    case FileKind::Any:
      break;
  }
  return "a file";
}

std::string
FolderOf(const std::string & path)
{
  const std::string folder = itksys::SystemTools::GetFilenamePath(path);
  return folder.empty() ? std::string(".") : folder;
}

std::string
Quote(const std::string & path)
{
  return "'" + Printable(path, 200) + "'";
}

void
ReplaceAll(std::string & text, const std::string & from, const std::string & to)
{
  if (from.empty())
  {
    return;
  }
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
  {
    text.replace(at, from.size(), to);
  }
}

std::atomic<unsigned long> g_Counter{ 0 };

/** The data files written beside a MetaImage (.mhd) or NRRD (.nhdr) header, named after it ("x.zraw",
 * "x.raw.gz"): (temporary path, final path) pairs. */
std::vector<std::pair<std::string, std::string>>
CompanionFiles(const std::string & temporary, const std::string & final)
{
  std::vector<std::pair<std::string, std::string>> files;
  const std::string                                lower = itksys::SystemTools::LowerCase(final);
  if (!EndsWith(lower, ".mhd") && !EndsWith(lower, ".nhdr"))
  {
    return files;
  }
  const std::string name = itksys::SystemTools::GetFilenameName(temporary);
  const std::string stem = itksys::SystemTools::GetFilenameWithoutLastExtension(name) + ".";
  const std::string from = FolderOf(temporary);
  const std::string to = FolderOf(final);
  itksys::Directory directory;
  if (directory.Load(from))
  {
    for (unsigned long i = 0; i < directory.GetNumberOfFiles(); ++i)
    {
      const std::string entry = directory.GetFile(i);
      if (entry != name && entry.compare(0, stem.size(), stem) == 0 &&
          !itksys::SystemTools::FileIsDirectory(from + "/" + entry))
      {
        files.emplace_back(from + "/" + entry, to + "/" + entry);
      }
    }
  }
  return files;
}
} // namespace

// -----------------------------------------------------------------------------------------------------------------
std::string
ExtensionsOf(FileKind kind)
{
  const std::vector<std::string> all = Extensions(kind);
  std::string                    text;
  for (std::size_t i = 0; i < all.size(); ++i)
  {
    text += (i == 0 ? "" : (i + 1 == all.size() ? " or " : ", ")) + all[i];
  }
  return text;
}

OutputTransaction::OutputTransaction(std::string command)
    : m_Command(std::move(command))
{}

OutputTransaction::~OutputTransaction()
{
  if (!m_Committed)
  {
    this->Rollback();
  }
}

void
OutputTransaction::AddInput(const std::string & path, const std::string & option)
{
  if (!path.empty())
  {
    m_Inputs.push_back({ path, option });
  }
}

void
OutputTransaction::CheckConflicts(const std::string & path, FileKind kind, const std::string & option)
{
  const std::string lower = itksys::SystemTools::LowerCase(itksys::SystemTools::GetFilenameName(path));
  const auto        extensions = Extensions(kind);
  bool              known = extensions.empty();
  for (const std::string & e : extensions)
  {
    known = known || (EndsWith(lower, e) && lower.size() > e.size());
  }
  if (!known)
  {
    throw CLI::ValidationError(option,
                               Quote(path) + " is not a file name for " + KindName(kind) + ": give a name ending in " +
                                 ExtensionsOf(kind));
  }
  const FileIdentity output = Identify(path);
  if (output.folder)
  {
    throw CLI::ValidationError(option, Quote(path) + " is a folder: give a file name");
  }
  for (const Input & input : m_Inputs)
  {
    const FileIdentity in = Identify(input.path);
    if (SameFile(output, in))
    {
      throw CLI::ValidationError(option,
                                 Quote(path) + " is the input " + input.option +
                                   ": writing it would destroy the input; give another output file name");
    }
    if (Inside(output, in))
    {
      throw CLI::ValidationError(option,
                                 Quote(path) + " is inside the input folder " + input.option +
                                   ": writing it would change the input; write it elsewhere");
    }
  }
  for (const Input & other : m_Outputs)
  {
    if (SameFile(output, Identify(other.path)))
    {
      throw CLI::ValidationError(
        option, Quote(path) + " is also the output " + other.option + ": give each output its own file name");
    }
  }
  m_Outputs.push_back({ path, option });
}

std::string
OutputTransaction::TemporaryFolderFor(const std::string & directory)
{
  for (const TemporaryFolder & folder : m_Folders)
  {
    if (folder.finalPath == directory)
    {
      return folder.path;
    }
  }
  if (!itksys::SystemTools::FileIsDirectory(directory))
  {
    throw CommandError("Cannot write into " + Quote(directory) +
                       (itksys::SystemTools::FileExists(directory) ? ": it is a file, not a folder; give another path"
                                                                   : ": the folder does not exist; create it first"));
  }
  if (::access(directory.c_str(), W_OK | X_OK) != 0)
  {
    throw CommandError("Cannot write into " + Quote(directory) + ": the folder is not writable (" +
                       std::strerror(errno) + "); choose another folder");
  }
  const std::string path =
    directory + "/.smsm-" + std::to_string(static_cast<long>(::getpid())) + "-" + std::to_string(g_Counter++);
  if (::mkdir(path.c_str(), 0700) != 0)
  {
    throw CommandError("Cannot write into " + Quote(directory) + ": cannot create a temporary folder there (" +
                       std::strerror(errno) + ")");
  }
  Register(g_Folders, g_FolderUsed, path);
  m_Folders.push_back({ path, directory });
  return path;
}

std::string
OutputTransaction::AddOutput(const std::string & path, FileKind kind, const std::string & option)
{
  if (path.empty())
  {
    return {};
  }
  this->CheckConflicts(path, kind, option);
  const std::string folder = this->TemporaryFolderFor(FolderOf(path));
  const std::string temporary = folder + "/" + itksys::SystemTools::GetFilenameName(path);
  m_Files.push_back({ temporary, path });
  return temporary;
}

std::string
OutputTransaction::AddOutputFolder(const std::string &                                   folder,
                                   const std::vector<std::pair<std::string, FileKind>> & files,
                                   const std::string &                                   option)
{
  std::string directory = folder;
  while (directory.size() > 1 && directory.back() == '/')
  {
    directory.pop_back();
  }
  for (const auto & file : files)
  {
    this->CheckConflicts(directory + "/" + file.first, file.second, option);
  }
  if (itksys::SystemTools::FileExists(directory) && !itksys::SystemTools::FileIsDirectory(directory))
  {
    throw CLI::ValidationError(option, Quote(directory) + " is a file, not a folder: give a folder name");
  }
  for (const Input & input : m_Inputs)
  {
    if (SameFile(Identify(directory), Identify(input.path)))
    {
      throw CLI::ValidationError(option, Quote(directory) + " is the input " + input.option + ": write elsewhere");
    }
  }
  // Create the missing levels, outermost first, and remember them to remove them again on failure.
  std::vector<std::string> missing;
  for (std::string d = directory; !d.empty() && d != "." && d != "/" && !itksys::SystemTools::FileExists(d);
       d = itksys::SystemTools::GetFilenamePath(d))
  {
    missing.push_back(d);
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it)
  {
    if (::mkdir(it->c_str(), 0777) != 0)
    {
      throw CommandError("Cannot create the output folder " + Quote(*it) + ": " + std::strerror(errno));
    }
    Register(g_Created, g_CreatedUsed, *it);
    m_CreatedFolders.push_back(*it);
  }
  const std::string temporary = this->TemporaryFolderFor(directory);
  for (const auto & file : files)
  {
    const std::string sub = itksys::SystemTools::GetFilenamePath(file.first);
    if (!sub.empty())
    {
      itksys::SystemTools::MakeDirectory(temporary + "/" + sub);
    }
    m_Files.push_back({ temporary + "/" + file.first, directory + "/" + file.first });
  }
  return temporary;
}

std::string
OutputTransaction::UserPath(const std::string & text) const
{
  std::string result = text;
  for (const TemporaryFolder & folder : m_Folders)
  {
    const std::string prefix = folder.finalPath == "." ? std::string() : folder.finalPath + "/";
    ReplaceAll(result, folder.path + "/", prefix);
  }
  // The writers' own temporary names (itk::SMSMTemporaryFileName): ".writing-PID-N-name".
  for (std::size_t at = result.find(".writing-"); at != std::string::npos; at = result.find(".writing-", at + 1))
  {
    std::size_t end = at + 9;
    for (int number = 0; number < 2; ++number)
    {
      const std::size_t digits = end;
      while (end < result.size() && std::isdigit(static_cast<unsigned char>(result[end])))
      {
        ++end;
      }
      if (end == digits || end >= result.size() || result[end] != '-')
      {
        end = at;
        break;
      }
      ++end;
    }
    if (end > at)
    {
      result.erase(at, end - at);
    }
  }
  return result;
}

void
OutputTransaction::Write(const std::function<void()> & write) const
{
  try
  {
    write();
  }
  catch (const itk::ProcessAborted &)
  {
    throw;
  }
  catch (const itk::ExceptionObject & e)
  {
    itk::ExceptionObject copy(e);
    copy.SetDescription(this->UserPath(e.GetDescription()));
    throw copy;
  }
  catch (const CLI::Error &)
  {
    throw;
  }
  catch (const std::bad_alloc &)
  {
    throw CommandError("smsm " + m_Command + ": out of memory while writing the outputs; nothing was written");
  }
  catch (const std::exception & e)
  {
    throw CommandError(this->UserPath(e.what()));
  }
}

void
OutputTransaction::Commit()
{
  const SignalBlock block;
  if (Interrupted())
  {
    ThrowInterrupted(m_Command);
  }
  std::vector<const Output *> renamed;
  std::vector<std::string>    companions; // data files of MetaImage (.mhd) and NRRD (.nhdr) headers, moved along
  for (const Output & file : m_Files)
  {
    if (!itksys::SystemTools::FileExists(file.temporary, true))
    {
      continue; // an optional output the command did not produce (e.g. a picture it skipped)
    }
    const std::string parent = itksys::SystemTools::GetFilenamePath(file.final);
    if (!parent.empty() && !itksys::SystemTools::FileIsDirectory(parent))
    {
      if (::mkdir(parent.c_str(), 0777) == 0)
      {
        Register(g_Created, g_CreatedUsed, parent);
        m_CreatedFolders.push_back(parent);
      }
    }
    std::vector<std::pair<std::string, std::string>> moves;
    for (const auto & companion : CompanionFiles(file.temporary, file.final))
    {
      const bool declared = std::any_of(
        m_Files.begin(), m_Files.end(), [&](const Output & other) { return other.temporary == companion.first; });
      if (!declared)
      {
        moves.push_back(companion);
      }
    }
    moves.emplace_back(file.temporary, file.final);
    for (const auto & move : moves)
    {
      if (std::rename(move.first.c_str(), move.second.c_str()) != 0)
      {
        const std::string why = std::strerror(errno);
        for (const Output * done : renamed)
        {
          std::remove(done->final.c_str());
        }
        for (const std::string & done : companions)
        {
          std::remove(done.c_str());
        }
        throw CommandError("Cannot write " + Quote(file.final) + ": " + why + "; no output file was written");
      }
      if (move.first != file.temporary)
      {
        companions.push_back(move.second);
      }
    }
    renamed.push_back(&file);
  }
  m_Committed = true;
  g_Finished = 1;
  for (const TemporaryFolder & folder : m_Folders)
  {
    RemoveTree(folder.path.c_str(), 0);
    Unregister(g_Folders, g_FolderUsed, folder.path);
  }
  for (const std::string & created : m_CreatedFolders)
  {
    Unregister(g_Created, g_CreatedUsed, created);
  }
}

void
OutputTransaction::Rollback()
{
  const SignalBlock block;
  for (const TemporaryFolder & folder : m_Folders)
  {
    RemoveTree(folder.path.c_str(), 0);
    Unregister(g_Folders, g_FolderUsed, folder.path);
  }
  for (auto it = m_CreatedFolders.rbegin(); it != m_CreatedFolders.rend(); ++it)
  {
    ::rmdir(it->c_str());
    Unregister(g_Created, g_CreatedUsed, *it);
  }
}

// -----------------------------------------------------------------------------------------------------------------
void
InstallSignalHandlers()
{
  struct sigaction action;
  std::memset(&action, 0, sizeof(action));
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  for (const int signal : { SIGINT, SIGTERM, SIGHUP })
  {
    ::sigaction(signal, &action, nullptr);
  }
}

InterruptGuard::InterruptGuard()
{
  g_Interrupted = 0;
  g_Polling = g_Polling + 1;
}

InterruptGuard::~InterruptGuard() { g_Polling = g_Polling - 1; }

bool
Interrupted()
{
  return g_Interrupted != 0;
}

void
ThrowInterrupted(const std::string & command)
{
  itk::ProcessAborted e(__FILE__, __LINE__);
  e.SetDescription("smsm " + command + ": interrupted; no output file was written.");
  throw e;
}

} // namespace smsm
