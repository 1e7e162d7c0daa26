// Output folders that appear whole or not at all, holding only one run's files.
//
// A StagedDir checks the folder (CheckOutputDir), takes its lock, removes what
// killed runs left, and stages every file in a hidden sibling folder. Commit()
// swaps the staged folder into place in one rename (renameat2 RENAME_EXCHANGE),
// so DIR is at every instant either the previous run's folder or this run's,
// never a mix; the previous folder is then deleted. A StagedDir destroyed
// without Commit() removes its staging folder and leaves DIR as it was.
//
// Siblings of DIR, all hidden: .DIR.lock (flock, held for the StagedDir's
// lifetime: a second run into DIR fails at once), .DIR.tmp.PID (staging),
// .DIR.old.PID (the previous folder, only on file systems without
// RENAME_EXCHANGE, between its two renames).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace hinfdob::io {

/// The marker file of an output folder: DIR may be replaced whole only if it
/// holds this file (or is empty, or is an output of an earlier hinfdob).
constexpr const char* kOutputMarker = ".hinfdob-output";

/// Throws InputError("--out DIR: <why>") unless DIR can be an output folder:
/// not empty text, not an existing non-folder or a dangling link, not the current folder or one
/// of its ancestors, and if it exists, empty or an hinfdob output folder; and
/// none of `inputs` (the files the run reads) inside it, since it is replaced whole.
void CheckOutputDir(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& inputs = {});

/// Throws InputError("<option> FILE: <why>") unless FILE can be written in
/// place as one file: not empty text, nothing there but a regular file (not a
/// folder, a device, a FIFO or a link), not one of `inputs`. A missing parent
/// folder is created (as --out creates its parent).
void CheckOutputFile(const std::filesystem::path& file, const std::string& option,
                     const std::vector<std::filesystem::path>& inputs = {});

/// Writes `text` to `file` through a sibling temporary file and a rename: the
/// file is either its old content or the new one.
void WriteFileAtomically(const std::filesystem::path& file, const std::string& text);

class StagedDir {
 public:
  /// Throws InputError for a folder CheckOutputDir refuses (with `inputs`) or
  /// whose lock another run holds.
  explicit StagedDir(const std::filesystem::path& final_dir, const std::vector<std::filesystem::path>& inputs = {});
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  /// Where to write: a path inside the staging folder.
  std::filesystem::path File(const std::string& name) const { return tmp_ / name; }
  void WriteText(const std::string& name, const std::string& text) const;
  /// Puts the staged folder in place of DIR (see the file comment).
  void Commit();

 private:
  std::filesystem::path final_, tmp_, parent_;
  std::string name_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

}  // namespace hinfdob::io
