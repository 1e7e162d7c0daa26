#include "io/format/staged_dir.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2 (glibc >= 2.28)
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "io/format/json_path.h"

namespace hinfdob::io {

namespace fs = std::filesystem;

namespace {

// Files whose presence marks a folder written by an hinfdob from before the
// marker file existed.
bool IsLegacyOutput(const fs::path& dir) {
  std::error_code ec;
  for (const char* f : {"result.json", "analysis.json", "simulation.json", "sweep.jsonl"})
    if (fs::is_regular_file(dir / f, ec)) return true;
  return false;
}

[[noreturn]] void Refuse(const std::string& option, const fs::path& p, const std::string& why) {
  throw InputError(option + " " + (p.empty() ? std::string("\"\"") : p.string()) + ": " + why);
}

// The canonical form of a path that may not exist yet.
fs::path Canonical(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p).lexically_normal() : c;
}

bool IsPrefix(const fs::path& prefix, const fs::path& p) {
  auto a = prefix.begin(), b = p.begin();
  for (; a != prefix.end(); ++a, ++b) {
    if (a->empty()) continue;  // a trailing separator
    if (b == p.end() || *a != *b) return false;
  }
  return true;
}

// Removes `p` (a file or a folder tree); errors are ignored: what is left is
// removed by the next run.
void RemoveQuietly(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

}  // namespace

void CheckOutputDir(const fs::path& dir, const std::vector<fs::path>& inputs) {
  const std::string opt = "--out";
  if (dir.empty()) Refuse(opt, dir, "empty path");
  const fs::path c = Canonical(dir);
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (!ec && IsPrefix(c, Canonical(cwd)))
    Refuse(opt, dir, "is the current folder or contains it; name a folder for the outputs");
  if (c == c.root_path()) Refuse(opt, dir, "is a root folder");
  for (const fs::path& in : inputs)
    if (!in.empty() && IsPrefix(c, Canonical(in)))
      Refuse(opt, dir, "holds the input " + in.string() + ", and the folder is replaced whole; name another folder");
  const fs::file_status lst = fs::symlink_status(dir, ec);
  if (fs::is_symlink(lst) && !fs::exists(fs::status(dir, ec)))
    Refuse(opt, dir, "is a symbolic link to nothing (the folder is replaced whole by a rename); name a folder");
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st)) Refuse(opt, dir, "exists and is not a folder");
  const bool empty = fs::is_empty(dir, ec);
  if (ec) Refuse(opt, dir, "cannot be read: " + ec.message());
  if (!empty && !fs::exists(dir / kOutputMarker) && !IsLegacyOutput(dir))
    Refuse(opt, dir,
           std::string("exists, is not empty and is not an hinfdob output folder (no ") + kOutputMarker +
               "); it would be replaced whole, so name a new folder");
}

void CheckOutputFile(const fs::path& file, const std::string& option, const std::vector<fs::path>& inputs) {
  if (file.empty()) Refuse(option, file, "empty path");
  std::error_code ec;
  if (fs::is_directory(file, ec)) Refuse(option, file, "is a folder; name a file");
  // The file is replaced by a rename: only a regular file (or nothing) may be there.
  const fs::file_status lst = fs::symlink_status(file, ec);
  if (fs::exists(lst) && !fs::is_regular_file(lst))
    Refuse(option, file, "exists and is not a regular file (a device, a FIFO, a link, ...); name a new file");
  for (const fs::path& in : inputs)
    if (!in.empty() && Canonical(in) == Canonical(file)) Refuse(option, file, "is one of this run's inputs");
  const fs::path parent = fs::absolute(file).parent_path();
  if (fs::exists(parent, ec) && !fs::is_directory(parent, ec)) Refuse(option, file, "its parent is not a folder");
  if (!fs::exists(parent, ec)) {
    fs::create_directories(parent, ec);
    if (ec) Refuse(option, file, "cannot create its folder: " + ec.message());
  }
}

void WriteFileAtomically(const fs::path& file, const std::string& text) {
  const fs::path abs = fs::absolute(file);
  const fs::path tmp = abs.parent_path() / ("." + abs.filename().string() + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      RemoveQuietly(tmp);
      throw std::runtime_error("cannot write " + file.string());
    }
  }
  std::error_code ec;
  fs::rename(tmp, abs, ec);
  if (ec) {
    RemoveQuietly(tmp);
    throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
  }
}

StagedDir::StagedDir(const fs::path& final_dir, const std::vector<fs::path>& inputs) {
  CheckOutputDir(final_dir, inputs);
  final_ = fs::absolute(final_dir).lexically_normal();
  if (final_.filename().empty()) final_ = final_.parent_path();  // "out/" -> "out"
  parent_ = final_.parent_path();
  name_ = final_.filename().string();
  std::error_code ec;
  fs::create_directories(parent_, ec);
  if (ec) Refuse("--out", final_dir, "cannot create its parent folder: " + ec.message());

  const fs::path lock = parent_ / ("." + name_ + ".lock");
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) Refuse("--out", final_dir, std::string("cannot create its lock file: ") + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    Refuse("--out", final_dir, "another hinfdob run is writing it (lock " + lock.string() + ")");
  }

  // With the lock held, every staging folder beside DIR is a killed run's.
  // A previous folder moved aside (.old) with DIR missing is a run killed
  // between the two renames of the fallback commit: it goes back in place.
  const std::string tmp_prefix = "." + name_ + ".tmp.", old_prefix = "." + name_ + ".old.";
  for (const auto& e : fs::directory_iterator(parent_, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(tmp_prefix, 0) == 0) {
      RemoveQuietly(e.path());
    } else if (f.rfind(old_prefix, 0) == 0) {
      std::error_code ec2;
      if (!fs::exists(final_, ec2))
        fs::rename(e.path(), final_, ec2);
      else
        RemoveQuietly(e.path());
    }
  }
  tmp_ = parent_ / (tmp_prefix + std::to_string(::getpid()));
  fs::create_directories(tmp_, ec);
  if (ec) Refuse("--out", final_dir, "cannot create the staging folder: " + ec.message());
  WriteText(kOutputMarker, "written by hinfdob; the next run into this folder replaces it whole\n");
}

StagedDir::~StagedDir() {
  if (!committed_) RemoveQuietly(tmp_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

void StagedDir::WriteText(const std::string& name, const std::string& text) const {
  std::ofstream out(File(name), std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + File(name).string());
}

void StagedDir::Commit() {
  std::error_code ec;
  if (!fs::exists(final_, ec)) {
    fs::rename(tmp_, final_);  // atomic: DIR appears whole
  } else if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) == 0) {
    RemoveQuietly(tmp_);  // now the previous folder
  } else {
    // No RENAME_EXCHANGE on this file system: move the previous folder aside,
    // then the new one in. A kill between the two is repaired by the next run.
    const fs::path old = parent_ / ("." + name_ + ".old." + std::to_string(::getpid()));
    fs::rename(final_, old);
    fs::rename(tmp_, final_);
    RemoveQuietly(old);
  }
  committed_ = true;
}

}  // namespace hinfdob::io
