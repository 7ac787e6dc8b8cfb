/// @file atomic_output.cpp
/// Atomic file output: a temporary file renamed over the target once it is
/// complete, alone or with every file of an OutputBatch (io.h).

#include <unistd.h>  // getpid

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "featline/io.h"
#include "io/text.h"

namespace featline {

using io::errno_text;

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  FEATLINE_CHECK(static_cast<bool>(write), "write_file_atomically: no writer given");
  static std::atomic<unsigned> counter{0};
  const std::string tmp =
      path + ".tmp." + std::to_string(static_cast<long long>(::getpid())) + "." + std::to_string(counter.fetch_add(1));
  errno = 0;
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path + ": cannot write: " + errno_text(errno));
  auto discard = [&] {
    if (out.is_open()) out.close();
    std::remove(tmp.c_str());
  };
  try {
    write(out);
  } catch (...) {
    discard();
    throw;
  }
  errno = 0;
  out.flush();
  if (!out) {
    const int err = errno;
    discard();
    throw IoError(path + ": cannot write: " + (err != 0 ? errno_text(err) : "stream error"));
  }
  out.close();
  if (!out) {
    const int err = errno;
    discard();
    throw IoError(path + ": cannot write: " + (err != 0 ? errno_text(err) : "error closing the file"));
  }
  if (OutputBatch::current_ != nullptr) {  // renamed with the batch
    OutputBatch::current_->pending_.emplace_back(tmp, path);
    return;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    discard();
    throw IoError(path + ": cannot write: " + errno_text(err));
  }
}

thread_local OutputBatch* OutputBatch::current_ = nullptr;

OutputBatch::OutputBatch() : outer_(current_) { current_ = this; }

OutputBatch::~OutputBatch() {
  current_ = outer_;
  for (const auto& [tmp, path] : pending_) std::remove(tmp.c_str());
}

void OutputBatch::commit() {
  FEATLINE_CHECK(current_ == this, "OutputBatch::commit: not the innermost batch");
  current_ = outer_;
  std::vector<std::pair<std::string, std::string>> pending;
  pending.swap(pending_);
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (std::rename(pending[i].first.c_str(), pending[i].second.c_str()) != 0) {
      const int err = errno;
      for (std::size_t j = i; j < pending.size(); ++j) std::remove(pending[j].first.c_str());
      throw IoError(pending[i].second + ": cannot write: " + errno_text(err));
    }
  }
}

}  // namespace featline
