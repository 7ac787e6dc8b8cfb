#pragma once
/// @file text.h
/// Shared internals of io.h's readers and writers: the error messages, a
/// buffered file reader (text lines or binary windows) and number parsing
/// with std::from_chars, independent of the C locale.

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "featline/types.h"

namespace featline::io {

// ---------------------------------------------------------------------------
// Errors (the message forms of io.h)

/// Throws IoError `path:line: what`.
[[noreturn]] void fail_line(const std::string& path, std::size_t line, const std::string& what);

/// Throws IoError `path: where: what`.
[[noreturn]] void fail_at(const std::string& path, const std::string& where, const std::string& what);

/// strerror(err), or "unknown error" for 0.
std::string errno_text(int err);

/// A token or line for an error message: quoted, at most 40 characters,
/// control characters replaced so that the message stays on one line.
std::string quote(std::string_view s);

/// ASCII lower case (std::tolower depends on the locale).
std::string lower(std::string s);

/// Lower-case extension with its dot (".ply"), or "" when there is none.
std::string extension_of(const std::string& path);

// ---------------------------------------------------------------------------
// Buffered input

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Sequential reader of a file through one reusable buffer, as text lines
/// (counted, 1-based) or as binary windows. Reading in chunks keeps the
/// memory touched by a reader close to the size of its result.
class InputFile {
 public:
  /// Opens `path` and buffers its first chunk.
  /// @throws IoError `path: cannot open: ...` when it is missing or a directory.
  explicit InputFile(const std::string& path);
  /// Size of the file when it was opened (0 when unknown).
  std::size_t size_hint() const { return size_hint_; }
  /// True when the file holds nothing but whitespace (checked on the first chunk).
  bool blank() const {
    return eof_ && std::all_of(buf_.get() + begin_, buf_.get() + end_, [](char c) { return is_blank(c) || c == '\n'; });
  }

  /// Next line without '\n' and a trailing '\r'; false at the end of the
  /// file. The view is valid until the next call of any member.
  bool next_line(std::string_view& line) {
    std::size_t scanned = 0;
    for (;;) {
      const char* b = buf_.get() + begin_;
      const std::size_t avail = end_ - begin_;
      const auto* nl = static_cast<const char*>(std::memchr(b + scanned, '\n', avail - scanned));
      if (nl != nullptr || (eof_ && avail > 0)) {
        const char* e = nl != nullptr ? nl : b + avail;
        line = std::string_view(b, static_cast<std::size_t>(e - b));
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        begin_ = nl != nullptr ? static_cast<std::size_t>(nl + 1 - buf_.get()) : end_;
        ++line_;
        return true;
      }
      if (eof_) return false;
      scanned = avail;
      refill();
    }
  }
  /// Number of the line last returned by next_line() (0 before the first).
  std::size_t line() const { return line_; }

  /// Buffered bytes at the read position.
  const char* data() const { return buf_.get() + begin_; }
  std::size_t available() const { return end_ - begin_; }
  bool eof() const { return eof_; }
  /// Buffers at least n bytes unless the file ends first; returns available().
  std::size_t fill(std::size_t n) {
    while (available() < n && !eof_) refill();
    return available();
  }
  /// Drops n buffered bytes (n <= available()).
  void consume(std::size_t n) { begin_ += n; }
  /// Skips up to n bytes; returns how many were skipped (< n at the end of the file).
  std::uint64_t skip(std::uint64_t n) {
    std::uint64_t done = 0;
    while (done < n) {
      if (available() == 0 && fill(1) == 0) break;
      const auto k = static_cast<std::size_t>(std::min<std::uint64_t>(n - done, available()));
      consume(k);
      done += k;
    }
    return done;
  }

 private:
  static constexpr std::size_t kChunk = std::size_t{1} << 20;
  static constexpr std::size_t kMinChunk = std::size_t{1} << 12;

  /// Moves the unread bytes to the front (growing the buffer when they fill
  /// it) and reads what fits.
  void refill();

  std::string path_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, &std::fclose};
  std::size_t size_hint_ = 0;
  std::unique_ptr<char[]> buf_;
  std::size_t cap_ = 0, begin_ = 0, end_ = 0;
  bool eof_ = false;
  std::size_t line_ = 0;
};

// ---------------------------------------------------------------------------
// Tokens and numbers

inline std::string_view strip_comment(std::string_view line) {
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

/// Whitespace-separated tokens of a line.
inline void split(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  const char* p = line.data();
  const char* end = p + line.size();
  while (p < end) {
    while (p < end && is_blank(*p)) ++p;
    if (p == end) break;
    const char* b = p;
    while (p < end && !is_blank(*p)) ++p;
    tokens.emplace_back(b, static_cast<std::size_t>(p - b));
  }
}

/// The value from_chars refused as out of range in [b, e): +-inf on
/// overflow, +-0 on underflow, judged from the decimal exponent of the
/// leading digit.
double out_of_range_value(const char* b, const char* e);

/// Parses a whole token as a decimal floating-point number (a leading '+'
/// allowed; "nan" and "inf" parse to non-finite values).
inline bool parse_double(std::string_view tok, double& value) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '+' || *b == '-')) return false;
  }
  if (b == e) return false;
  const auto r = std::from_chars(b, e, value);
  if (r.ptr != e) return false;
  if (r.ec == std::errc::result_out_of_range) {
    value = out_of_range_value(b, e);
    return true;
  }
  return r.ec == std::errc();
}

/// Parses a whole token as a non-negative decimal integer.
inline bool parse_count(std::string_view tok, std::uint64_t& value) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b == e) return false;
  const auto r = std::from_chars(b, e, value);
  return r.ec == std::errc() && r.ptr == e;
}

inline std::string non_numeric(std::string_view tok) { return "non-numeric token " + quote(tok); }

}  // namespace featline::io
