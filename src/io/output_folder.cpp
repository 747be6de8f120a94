#include "io/output_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace facet {

// final.vtk: what runs wrote before the ParaView files were .vtp (still an earlier run's).
const char* const kRunOutputs[] = {
    "summary.json",  "log.txt",      "final.facet", "final.vtp",     "final_contacts.vtp",
    "particles.pvd", "contacts.pvd", "final.vtk",   "discharge.csv", "settled.facet",
    "movie.mp4",     "snapshots",    "frames",      "bodies.csv",    "checkpoint",
    nullptr};

namespace {

namespace fs = std::filesystem;

// Whether `path` is `item` or lies inside it.
bool within(const fs::path& path, const fs::path& item) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec), i = fs::weakly_canonical(item, ec);
  auto pi = p.begin();
  for (auto ii = i.begin(); ii != i.end(); ++ii, ++pi)
    if (pi == p.end() || *pi != *ii) return false;
  return true;
}

}  // namespace

OutputFolder::OutputFolder(const std::string& dir, bool replace, const std::string& keep,
                           bool resume) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw std::runtime_error(dir + ": exists and is not a folder; give another --out");
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the output folder: " + ec.message());
  const std::string lock = dir + "/.facet-lock";
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(dir + ": cannot write in the output folder (" + std::strerror(errno) +
                             ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(dir +
                             ": another facet run is writing into this folder now; give "
                             "another --out");
  }
  if (resume) {
    if (fs::exists(fs::path(dir) / "checkpoint" / "progress.json", ec)) return;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(dir +
                             ": holds no checkpoint to resume (checkpoint/progress.json): its "
                             "run finished, or never began a stage; run it without --resume");
  }
  std::string found;
  for (const char* const* k = kRunOutputs; *k; ++k)
    if (fs::exists(fs::path(dir) / *k, ec)) found += std::string(found.empty() ? "" : ", ") + *k;
  if (found.empty()) return;
  if (!replace) {
    ::close(fd_);
    fd_ = -1;
    const bool checkpoint = fs::exists(fs::path(dir) / "checkpoint" / "progress.json", ec);
    throw std::runtime_error(dir + ": holds the outputs of an earlier run (" + found + "); give " +
                             (checkpoint ? "--resume to continue it from its checkpoint, " : "") +
                             "--replace to delete them first, or another --out");
  }
  for (const char* const* k = kRunOutputs; *k; ++k) {
    const fs::path item = fs::path(dir) / *k;
    if (!keep.empty() && fs::exists(item, ec) && within(keep, item)) {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(dir + ": --replace would delete " + item.string() +
                               ", which holds the snapshot to start from (" + keep +
                               "); copy it out first, or give another --out");
    }
  }
  for (const char* const* k = kRunOutputs; *k; ++k) fs::remove_all(fs::path(dir) / *k, ec);
  replaced_ = found;
}

OutputFolder::~OutputFolder() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace facet
