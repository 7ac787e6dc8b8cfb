/// @file text.cpp
/// The readers' error messages, the buffered file reader and the decimal
/// exponent rule for numbers out of range (text.h).

#include "io/text.h"

#include <cerrno>
#include <cmath>
#include <filesystem>

namespace featline::io {

[[noreturn]] void fail_line(const std::string& path, std::size_t line, const std::string& what) {
  throw IoError(path + ":" + std::to_string(line) + ": " + what);
}

[[noreturn]] void fail_at(const std::string& path, const std::string& where, const std::string& what) {
  throw IoError(path + ": " + where + ": " + what);
}

std::string errno_text(int err) { return err != 0 ? std::strerror(err) : "unknown error"; }

std::string quote(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string q = "'";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    q += (c < 0x20 || c == 0x7f) ? '?' : s[i];
  }
  if (s.size() > kMax) q += "...";
  q += '\'';
  return q;
}

std::string lower(std::string s) {
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

std::string extension_of(const std::string& path) { return lower(std::filesystem::path(path).extension().string()); }

InputFile::InputFile(const std::string& path) : path_(path) {
  errno = 0;
  file_.reset(std::fopen(path.c_str(), "rb"));
  if (file_ == nullptr) throw IoError(path + ": cannot open: " + errno_text(errno));
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": cannot open: " + errno_text(EISDIR));
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  size_hint_ = ec ? 0 : static_cast<std::size_t>(size);
  refill();
}

void InputFile::refill() {
  if (begin_ > 0) {
    std::memmove(buf_.get(), buf_.get() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == cap_) {
    // The first buffer takes a small file whole (one byte more, so that
    // its end is seen at once) instead of a full chunk.
    const std::size_t first = size_hint_ > 0 ? std::clamp(size_hint_ + 1, kMinChunk, kChunk) : kChunk;
    const std::size_t cap = cap_ == 0 ? first : std::max(kChunk, 2 * cap_);
    std::unique_ptr<char[]> bigger(new char[cap]);
    if (end_ > 0) std::memcpy(bigger.get(), buf_.get(), end_);
    buf_ = std::move(bigger);
    cap_ = cap;
  }
  const std::size_t want = cap_ - end_;
  const std::size_t got = std::fread(buf_.get() + end_, 1, want, file_.get());
  end_ += got;
  if (got < want) {
    if (std::ferror(file_.get())) throw IoError(path_ + ": cannot read: " + errno_text(errno));
    eof_ = true;
  }
}

double out_of_range_value(const char* b, const char* e) {
  const bool negative = *b == '-';
  if (negative) ++b;
  long long magnitude = 0;  // decimal exponent of the first nonzero digit
  bool seen_digit = false, after_point = false;
  long long int_digits = 0, leading_frac_zeros = 0;
  const char* p = b;
  for (; p < e && *p != 'e' && *p != 'E'; ++p) {
    if (*p == '.') {
      after_point = true;
    } else if (!after_point) {
      if (seen_digit || *p != '0') {
        seen_digit = true;
        ++int_digits;
      }
    } else if (!seen_digit) {
      if (*p == '0') {
        ++leading_frac_zeros;
      } else {
        seen_digit = true;
      }
    }
  }
  magnitude = int_digits > 0 ? int_digits - 1 : -(leading_frac_zeros + 1);
  if (p < e) {
    long long exponent = 0;
    const char* q = p + 1;
    const bool neg_exp = q < e && *q == '-';
    if (q < e && (*q == '-' || *q == '+')) ++q;
    for (; q < e && exponent < 100000; ++q) exponent = 10 * exponent + (*q - '0');
    magnitude += neg_exp ? -exponent : exponent;
  }
  const double v = magnitude > 0 ? HUGE_VAL : 0.0;
  return negative ? -v : v;
}

}  // namespace featline::io
