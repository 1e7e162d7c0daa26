#include "io/format/staged_dir.h"

#include <unistd.h>

#include <fstream>
#include <stdexcept>

namespace hinfdob::io {

namespace fs = std::filesystem;

StagedDir::StagedDir(const fs::path& final_dir) : final_(final_dir) {
  const fs::path parent = fs::absolute(final_dir).parent_path();
  fs::create_directories(parent);
  tmp_ = parent / ("." + final_dir.filename().string() + ".tmp." + std::to_string(::getpid()));
  fs::remove_all(tmp_);
  fs::create_directories(tmp_);
}

StagedDir::~StagedDir() {
  std::error_code ec;
  if (!committed_) fs::remove_all(tmp_, ec);
}

void StagedDir::WriteText(const std::string& name, const std::string& text) const {
  std::ofstream out(File(name), std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + File(name).string());
}

void StagedDir::Commit() {
  fs::create_directories(final_);
  for (const auto& e : fs::recursive_directory_iterator(tmp_)) {
    const fs::path rel = fs::relative(e.path(), tmp_);
    if (e.is_directory()) {
      fs::create_directories(final_ / rel);
    } else {
      fs::create_directories((final_ / rel).parent_path());
      fs::rename(e.path(), final_ / rel);
    }
  }
  fs::remove_all(tmp_);
  committed_ = true;
}

}  // namespace hinfdob::io
