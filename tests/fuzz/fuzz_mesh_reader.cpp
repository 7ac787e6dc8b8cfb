// libFuzzer target: the triangle mesh reader (read_triangle_mesh, through
// OpenMesh). Byte 0 picks the extension (.off, .ply, .obj, .stl), the rest
// is the file. IoError is the expected outcome of bad bytes; a mesh read
// must have vertices and faces whose corners are vertices.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "featline/io.h"
#include "fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return -1;
  static const char* const kExtensions[] = {".off", ".ply", ".obj", ".stl"};
  const std::string path = featline::fuzz::write_temp(
      std::string_view(reinterpret_cast<const char*>(data + 1), size - 1), kExtensions[data[0] % 4]);
  try {
    const featline::TriangleMesh m = featline::read_triangle_mesh(path);
    using featline::fuzz::require;
    require(m.vertices.rows() > 0);
    for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
      for (int k = 0; k < 3; ++k) require(m.faces(f, k) >= 0 && m.faces(f, k) < m.vertices.rows());
  } catch (const featline::IoError&) {
  }
  return 0;
}
