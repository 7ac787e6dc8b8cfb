// sample_mesh: a seeded point cloud drawn uniformly from a mesh's triangles,
// written as a binary little-endian PLY with float x y z.
//
//   sample_mesh MESH N SEED OUT.ply [--noise X]
//
// MESH is read by featline::read_triangle_mesh (OFF, PLY, OBJ, STL). The
// points come from featline::testing::sample_mesh, so a cloud written here
// equals the one the tests and bench_extract draw from the same arguments
// (up to the rounding to float). --noise is the standard deviation of a
// displacement along the face normal in units of the nominal spacing
// sqrt(area / N) (default 0). Exit codes as featline's: 2 usage, 3 bad input.

#include "featline/io.h"
#include "shapes.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage = "usage: sample_mesh MESH N SEED OUT.ply [--noise X]\n";

[[noreturn]] void usage_error(const std::string& what) {
  throw std::invalid_argument(what + "\n" + kUsage);
}

std::uint64_t parse_unsigned(const std::string& name, const std::string& s) {
  if (s.empty() || s[0] == '-') usage_error(name + " must be a non-negative integer, got '" + s + "'");
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') usage_error(name + " must be a non-negative integer, got '" + s + "'");
  return v;
}

double parse_double(const std::string& name, const std::string& s) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || errno != 0 || *end != '\0' || !std::isfinite(v))
    usage_error(name + " must be a finite number, got '" + s + "'");
  return v;
}

// Little-endian bytes of a float, independent of the host's byte order.
char* put_f32_le(char* p, double value) {
  const auto f = static_cast<float>(value);
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof bits);
  for (int b = 0; b < 4; ++b) *p++ = static_cast<char>((bits >> (8 * b)) & 0xffu);
  return p;
}

void write_ply(const std::string& path, const featline::Points& points) {
  const auto n = static_cast<std::size_t>(points.rows());
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment sample_mesh\nelement vertex " +
                             std::to_string(n) +
                             "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  std::vector<char> body(n * 12);
  char* p = body.data();
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    for (int d = 0; d < 3; ++d) p = put_f32_le(p, points(i, d));
  featline::write_file_atomically(path, [&](std::ostream& os) {
    os.write(header.data(), static_cast<std::streamsize>(header.size()));
    os.write(body.data(), static_cast<std::streamsize>(body.size()));
  });
}

int run(int argc, char** argv) {
  std::vector<std::string> pos;
  double noise = 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--noise") {
      if (i + 1 >= argc) usage_error("--noise needs a value");
      noise = parse_double("--noise", argv[++i]);
      if (noise < 0) usage_error("--noise must be >= 0");
    } else if (a.rfind("--", 0) == 0) {
      usage_error("unknown option '" + a + "'");
    } else {
      pos.push_back(a);
    }
  }
  if (pos.size() != 4) usage_error("expected 4 arguments, got " + std::to_string(pos.size()));
  const std::uint64_t n = parse_unsigned("N", pos[1]);
  if (n == 0) usage_error("N must be positive");
  const std::uint64_t seed = parse_unsigned("SEED", pos[2]);

  const featline::TriangleMesh mesh = featline::read_triangle_mesh(pos[0]);
  const featline::testing::Shape shape =
      featline::testing::sample_mesh(mesh, static_cast<std::size_t>(n), seed, noise);
  write_ply(pos[3], shape.cloud.points);
  std::cout << "wrote " << pos[3] << ": " << n << " points (seed " << seed << ", noise " << noise
            << " spacing, spacing " << shape.spacing << ", " << shape.creases.size()
            << " true crease segments)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const featline::IoError& e) {
    std::cerr << "sample_mesh: error: " << e.what() << '\n';
    return 3;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sample_mesh: error: " << e.what();
    if (std::string(e.what()).back() != '\n') std::cerr << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sample_mesh: error: " << e.what() << '\n';
    return 1;
  }
}
