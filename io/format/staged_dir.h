// Output folders that appear whole or not at all: files are written into a
// temporary sibling folder and moved into place by Commit(); a StagedDir
// destroyed without Commit() removes its temporary folder.
#pragma once

#include <filesystem>
#include <string>

namespace hinfdob::io {

class StagedDir {
 public:
  explicit StagedDir(const std::filesystem::path& final_dir);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  /// Where to write: a path inside the temporary folder.
  std::filesystem::path File(const std::string& name) const { return tmp_ / name; }
  void WriteText(const std::string& name, const std::string& text) const;
  /// Creates the final folder if needed and moves every staged file into it.
  void Commit();

 private:
  std::filesystem::path final_, tmp_;
  bool committed_ = false;
};

}  // namespace hinfdob::io
