#pragma once
/// @file temp_dir.h
/// A unique temporary folder for a test's files (mkdtemp under the system
/// temporary folder), removed with its contents when the object goes: two
/// runs of the suite at once never share a path.

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace featline::testing {

class TempDir {
 public:
  /// A new folder named `prefix` + 6 random characters.
  explicit TempDir(const std::string& prefix = "featline_test_") {
    std::string templ = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
    if (mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + templ);
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// The path of `name` in the folder.
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace featline::testing
