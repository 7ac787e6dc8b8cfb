#pragma once
// Small helpers shared by the subcommands: option validators with plain
// messages, the one-line error, timing and extensions.

#include <CLI/CLI.hpp>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

namespace featline::tools {

/// A finite number for which `ok` holds; `bound` (as "> 0") names the rule.
template <class Ok>
CLI::Validator number_where(Ok ok, const std::string& bound) {
  return CLI::Validator(
      [ok, bound](std::string& v) -> std::string {
        try {
          std::size_t end = 0;
          const double x = std::stod(v, &end);
          if (end == v.size() && std::isfinite(x) && ok(x)) return {};
        } catch (const std::exception&) {
        }
        return "must be a number " + bound + ", got '" + v + "'";
      },
      bound);
}

/// A finite number above `lo` (written as `name`).
inline CLI::Validator above(double lo, const std::string& name) {
  return number_where([lo](double x) { return x > lo; }, "> " + name);
}

/// A finite number > 0.
inline CLI::Validator positive() { return above(0.0, "0"); }

/// A finite number >= 0.
inline CLI::Validator non_negative() {
  return number_where([](double x) { return x >= 0; }, ">= 0");
}

/// An integer >= 0.
inline CLI::Validator non_negative_int() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        try {
          std::size_t end = 0;
          if (std::stol(v, &end) >= 0 && end == v.size()) return {};
        } catch (const std::exception&) {
        }
        return "must be an integer >= 0, got '" + v + "'";
      },
      ">= 0");
}

/// Prints an error as the command's one line on stderr: "featline: error: "
/// and the message, its line breaks turned into "; " (scripts read one line
/// per error).
inline void print_error(const std::string& message) {
  std::string line;
  for (const char c : message) {
    if (c == '\n') {
      if (!line.empty() && line.back() != ' ') line += "; ";
    } else if (c != '\r') {
      line += c;
    }
  }
  while (!line.empty() && (line.back() == ' ' || line.back() == ';')) line.pop_back();
  std::cerr << "featline: error: " << line << '\n';
}

/// A parse error of CLI11 as the command's exit code: --help and --version
/// print to stdout and give 0; any other is a usage error, printed as one
/// line (without CLI11's "Run with --help" line), exit 2.
inline int parse_error_exit(const CLI::App& app, const CLI::ParseError& e, int usage_code) {
  if (e.get_exit_code() == 0) return app.exit(e);
  print_error(e.what());
  return usage_code;
}

/// Milliseconds since t.
inline double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

/// The extension of a path, lower case, with its dot ("" for none).
inline std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace featline::tools
