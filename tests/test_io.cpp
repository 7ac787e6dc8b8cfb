// Tests of the io module: every reader on hand-made files in tests/data and
// generated binary PLY files, the error messages of broken inputs, the
// writers and atomic output.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "featline/io.h"

namespace featline {
namespace {

namespace fs = std::filesystem;

std::string data(const std::string& name) { return std::string(FEATLINE_TEST_DATA) + "/" + name; }

/// A fresh directory under the system temp directory, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("featline_test_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& content) const {
    std::ofstream out(file(name), std::ios::binary);
    out << content;
    return file(name);
  }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  fs::path path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The message of the IoError that f throws ("" and a failure when none).
std::string io_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const IoError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "multi-line message: " << msg;
    return msg;
  }
  ADD_FAILURE() << "no IoError thrown";
  return "";
}

std::string read_error(const std::string& path, const ReadOptions& opt = {}) {
  return io_error([&] { read_point_cloud(path, opt); });
}

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "'" << (text) << "' lacks '" << (part) << "'"

void expect_row(const Points& m, Eigen::Index i, double x, double y, double z) {
  ASSERT_LT(i, m.rows());
  EXPECT_DOUBLE_EQ(m(i, 0), x) << "row " << i;
  EXPECT_DOUBLE_EQ(m(i, 1), y) << "row " << i;
  EXPECT_DOUBLE_EQ(m(i, 2), z) << "row " << i;
}

/// Bytes of a binary PLY body in a chosen byte order.
class Bytes {
 public:
  explicit Bytes(bool big_endian) : swap_(big_endian == host_little_endian()) {}
  template <class T>
  Bytes& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (swap_) std::reverse(b, b + sizeof(T));
    s_.append(b, sizeof(T));
    return *this;
  }
  const std::string& str() const { return s_; }

 private:
  static bool host_little_endian() {
    const std::uint16_t one = 1;
    unsigned char c = 0;
    std::memcpy(&c, &one, 1);
    return c == 1;
  }
  bool swap_;
  std::string s_;
};

std::string ply_header(const std::string& format, const std::string& body) {
  return "ply\nformat " + format + " 1.0\n" + body + "end_header\n";
}

const std::string kXyzFloat = "property float x\nproperty float y\nproperty float z\n";
const std::string kNormalsFloat = "property float nx\nproperty float ny\nproperty float nz\n";

// ---------------------------------------------------------------------------
// Formats

TEST(Format, ParseFormat) {
  EXPECT_EQ(parse_format("ply"), Format::Ply);
  EXPECT_EQ(parse_format("PLY"), Format::Ply);
  EXPECT_EQ(parse_format("off"), Format::Off);
  EXPECT_EQ(parse_format("Obj"), Format::Obj);
  EXPECT_EQ(parse_format("xyz"), Format::Xyz);
  EXPECT_EQ(parse_format("pts"), Format::Xyz);
  EXPECT_EQ(parse_format("TXT"), Format::Xyz);
  EXPECT_EQ(parse_format("auto"), Format::Auto);
  EXPECT_THROW(parse_format("stl"), std::invalid_argument);
  EXPECT_THROW(parse_format(""), std::invalid_argument);
}

TEST(Format, FromExtension) {
  EXPECT_EQ(format_from_extension("a/b/cloud.ply"), Format::Ply);
  EXPECT_EQ(format_from_extension("CLOUD.PLY"), Format::Ply);
  EXPECT_EQ(format_from_extension("x.Off"), Format::Off);
  EXPECT_EQ(format_from_extension("x.obj"), Format::Obj);
  EXPECT_EQ(format_from_extension("x.pts"), Format::Xyz);
  EXPECT_EQ(format_from_extension("x.txt"), Format::Xyz);
  EXPECT_EQ(format_from_extension("dir.v2/x.XYZ"), Format::Xyz);
  const std::string unknown = io_error([] { format_from_extension("dir/cloud.stl"); });
  EXPECT_CONTAINS(unknown, "dir/cloud.stl: unknown format");
  EXPECT_CONTAINS(unknown, "'.stl'");
  EXPECT_CONTAINS(io_error([] { format_from_extension("dir.v2/cloud"); }), "dir.v2/cloud: unknown format");
  EXPECT_CONTAINS(io_error([] { format_from_extension("x.auto"); }), "unknown format");
}

// ---------------------------------------------------------------------------
// PLY

TEST(ReadPly, AsciiWithNormalsColorsAndFaces) {
  ReadInfo info;
  const PointCloud c = read_point_cloud(data("ascii.ply"), {}, &info);
  ASSERT_EQ(c.size(), 4u);
  expect_row(c.points, 0, 0, 0, 0);
  expect_row(c.points, 2, 1, 1, 0);
  expect_row(c.points, 3, 0, 1, 0.5);
  ASSERT_TRUE(c.has_normals());
  expect_row(c.normals, 0, 0, 0, 1);
  expect_row(c.normals, 2, 0, 0.6, 0.8);  // ascii values keep their decimal digits
  expect_row(c.normals, 3, 0, -1, 0);
  EXPECT_EQ(info.ignored_elements, 2u);
  EXPECT_EQ(info.dropped_invalid, 0u);
}

TEST(ReadPly, AsciiElementBeforeVertexAndListInVertex) {
  ReadInfo info;
  const PointCloud c = read_point_cloud(data("ascii_mixed.ply"), {}, &info);
  ASSERT_EQ(c.size(), 3u);
  expect_row(c.points, 0, 1, 2.5, -3);
  expect_row(c.points, 1, -2, 1000, 7);
  expect_row(c.points, 2, 4, -0.125, 12);
  EXPECT_FALSE(c.has_normals());
  EXPECT_EQ(c.normals.rows(), 0);
  EXPECT_EQ(info.ignored_elements, 2u);
}

TEST(ReadPly, AsciiCrlfAndUpperCaseExtension) {
  TempDir dir;
  const std::string path =
      dir.write("CLOUD.PLY",
                "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty double x\r\nproperty double y\r\n"
                "property double z\r\nend_header\r\n1 2 3\r\n-1e-3 0.5 7\r\n");
  const PointCloud c = read_point_cloud(path);
  ASSERT_EQ(c.size(), 2u);
  expect_row(c.points, 0, 1, 2, 3);
  expect_row(c.points, 1, -1e-3, 0.5, 7);
}

TEST(ReadPly, BinaryLittleEndianFloatWithNormals) {
  TempDir dir;
  Bytes b(false);
  const float v[3][6] = {
      {0.5f, -1.25f, 2.f, 0.f, 0.f, 1.f}, {3.f, 4.f, 5.f, 1.f, 0.f, 0.f}, {-7.f, 0.f, 1e-3f, 0.f, 1.f, 0.f}};
  for (const auto& row : v) {
    for (float x : row) b.put(x);
  }
  const std::string path = dir.write(
      "le.ply", ply_header("binary_little_endian", "element vertex 3\n" + kXyzFloat + kNormalsFloat) + b.str());
  const PointCloud c = read_point_cloud(path);
  ASSERT_EQ(c.size(), 3u);
  ASSERT_TRUE(c.has_normals());
  for (int i = 0; i < 3; ++i) {
    expect_row(c.points, i, v[i][0], v[i][1], v[i][2]);
    expect_row(c.normals, i, v[i][3], v[i][4], v[i][5]);
  }
}

TEST(ReadPly, BinaryBigEndianDouble) {
  TempDir dir;
  Bytes b(true);
  b.put(0.1).put(-2.5).put(1e10).put(3.0).put(4.0).put(-5.0);
  const std::string path = dir.write(
      "be.ply",
      ply_header("binary_big_endian", "element vertex 2\nproperty double x\nproperty double y\nproperty double z\n") +
          b.str());
  const PointCloud c = read_point_cloud(path);
  ASSERT_EQ(c.size(), 2u);
  expect_row(c.points, 0, 0.1, -2.5, 1e10);
  expect_row(c.points, 1, 3, 4, -5);
  EXPECT_FALSE(c.has_normals());
}

/// Both byte orders: extra uchar colors between the coordinates and a face
/// element with a list property after the vertices.
TEST(ReadPly, BinaryExtraPropertiesAndFaces) {
  for (const bool big : {false, true}) {
    TempDir dir;
    Bytes b(big);
    b.put(1.f)
        .put(std::uint8_t{255})
        .put(2.f)
        .put(std::uint8_t{1})
        .put(std::uint8_t{2})
        .put(3.f)
        .put(0.f)
        .put(0.f)
        .put(1.f);
    b.put(4.f)
        .put(std::uint8_t{0})
        .put(5.f)
        .put(std::uint8_t{3})
        .put(std::uint8_t{4})
        .put(6.f)
        .put(0.f)
        .put(1.f)
        .put(0.f);
    b.put(std::uint8_t{3}).put(std::int32_t{0}).put(std::int32_t{1}).put(std::int32_t{0});
    const std::string header = ply_header(
        big ? "binary_big_endian" : "binary_little_endian",
        "comment colors in between\nelement vertex 2\nproperty float x\nproperty uchar red\nproperty float y\n"
        "property uchar green\nproperty uchar blue\nproperty float z\n" +
            kNormalsFloat + "element face 1\nproperty list uchar int vertex_indices\n");
    ReadInfo info;
    const PointCloud c = read_point_cloud(dir.write("colors.ply", header + b.str()), {}, &info);
    ASSERT_EQ(c.size(), 2u) << "big endian " << big;
    expect_row(c.points, 0, 1, 2, 3);
    expect_row(c.points, 1, 4, 5, 6);
    ASSERT_TRUE(c.has_normals());
    expect_row(c.normals, 0, 0, 0, 1);
    expect_row(c.normals, 1, 0, 1, 0);
    EXPECT_EQ(info.ignored_elements, 1u);
  }
}

/// Every scalar type name, an element with a list before the vertices and a
/// list inside the vertex element, in both byte orders.
TEST(ReadPly, BinaryEveryScalarTypeAndLists) {
  for (const bool big : {false, true}) {
    TempDir dir;
    const std::string header =
        ply_header(big ? "binary_big_endian" : "binary_little_endian",
                   "element material 2\nproperty list ushort float params\nproperty int8 id\n"
                   "element vertex 2\nproperty char x\nproperty ushort y\nproperty uint z\n"
                   "property uint8 a\nproperty int16 b\nproperty uint16 c\nproperty int32 d\nproperty uint32 e\n"
                   "property float32 f\nproperty float64 g\nproperty uchar h\nproperty short i\nproperty int j\n"
                   "property list int uint32 tags\nproperty float k\nproperty double l\n"
                   "element face 1\nproperty list uchar int vertex_indices\n");
    Bytes b(big);
    b.put(std::uint16_t{2}).put(1.f).put(2.f).put(std::int8_t{-1});
    b.put(std::uint16_t{0}).put(std::int8_t{2});
    auto vertex = [&](std::int8_t x, std::uint16_t y, std::uint32_t z, std::int32_t ntags) {
      b.put(x).put(y).put(z);
      b.put(std::uint8_t{1}).put(std::int16_t{-2}).put(std::uint16_t{3}).put(std::int32_t{-4}).put(std::uint32_t{5});
      b.put(6.f).put(7.0).put(std::uint8_t{8}).put(std::int16_t{9}).put(std::int32_t{10});
      b.put(ntags);
      for (std::int32_t t = 0; t < ntags; ++t) b.put(static_cast<std::uint32_t>(t));
      b.put(11.f).put(12.0);
    };
    vertex(-5, 60000, 4000000000u, 3);
    vertex(127, 0, 1, 0);
    b.put(std::uint8_t{3}).put(std::int32_t{0}).put(std::int32_t{1}).put(std::int32_t{1});
    ReadInfo info;
    const PointCloud c = read_point_cloud(dir.write("types.ply", header + b.str()), {}, &info);
    ASSERT_EQ(c.size(), 2u) << "big endian " << big;
    expect_row(c.points, 0, -5, 60000, 4000000000.0);
    expect_row(c.points, 1, 127, 0, 1);
    EXPECT_EQ(info.ignored_elements, 3u);
  }
}

TEST(ReadPly, BinaryMixedCoordinateTypes) {
  TempDir dir;
  Bytes b(false);
  b.put(1.5f).put(-2.25).put(std::int16_t{-300}).put(std::uint8_t{1}).put(0.f).put(0.0);
  const std::string path =
      dir.write("mixed.ply", ply_header("binary_little_endian",
                                        "element vertex 1\nproperty float x\nproperty double y\nproperty short z\n"
                                        "property uchar nx\nproperty float ny\nproperty double nz\n") +
                                 b.str());
  const PointCloud c = read_point_cloud(path);
  ASSERT_EQ(c.size(), 1u);
  expect_row(c.points, 0, 1.5, -2.25, -300);
  ASSERT_TRUE(c.has_normals());
  expect_row(c.normals, 0, 1, 0, 0);
}

TEST(ReadPly, BinaryTruncatedNamesTheVertex) {
  TempDir dir;
  Bytes b(false);
  for (int i = 0; i < 7; ++i) b.put(static_cast<float>(i));  // 2 vertices and a third of one
  const std::string path =
      dir.write("trunc.ply", ply_header("binary_little_endian", "element vertex 5\n" + kXyzFloat) + b.str());
  const std::string msg = read_error(path);
  EXPECT_CONTAINS(msg, path + ": vertex 2: unexpected end of data");
  EXPECT_CONTAINS(msg, "5");
}

TEST(ReadPly, BinaryTruncatedInsideAList) {
  TempDir dir;
  Bytes b(true);
  b.put(1.f).put(2.f).put(3.f).put(std::uint8_t{2}).put(std::int32_t{7}).put(std::int32_t{8});
  b.put(4.f).put(5.f).put(6.f).put(std::uint8_t{3}).put(std::int32_t{7});
  const std::string path = dir.write(
      "trunc_list.ply",
      ply_header("binary_big_endian", "element vertex 2\n" + kXyzFloat + "property list uchar int tags\n") + b.str());
  EXPECT_CONTAINS(read_error(path), path + ": vertex 1: unexpected end of data");
}

TEST(ReadPly, BinaryTruncatedElementBeforeVertices) {
  TempDir dir;
  Bytes b(false);
  b.put(std::uint8_t{3}).put(std::int32_t{0}).put(std::int32_t{1}).put(std::int32_t{2});
  b.put(std::uint8_t{3}).put(std::int32_t{0});
  const std::string path =
      dir.write("trunc_face.ply",
                ply_header("binary_little_endian",
                           "element face 2\nproperty list uchar int vertex_indices\nelement vertex 1\n" + kXyzFloat) +
                    b.str());
  EXPECT_CONTAINS(read_error(path), path + ": face 1: unexpected end of data");

  Bytes fixed(false);
  fixed.put(1.0).put(2.0).put(3.0);
  const std::string path2 = dir.write(
      "trunc_fixed.ply",
      ply_header("binary_little_endian", "element extra 4\nproperty double w\nelement vertex 1\n" + kXyzFloat) +
          fixed.str());
  EXPECT_CONTAINS(read_error(path2), path2 + ": extra 3: unexpected end of data");
}

TEST(ReadPly, BinaryEmptyBodyAndHugeCount) {
  TempDir dir;
  const std::string path =
      dir.write("nobody.ply", ply_header("binary_little_endian", "element vertex 1000000000000\n" + kXyzFloat));
  EXPECT_CONTAINS(read_error(path), path + ": vertex 0: unexpected end of data");
}

// Counts from a header never size an allocation before the data is there:
// absurd counts and element sizes fail with a clear error (the fuzzers'
// memory limit watches the allocations).
TEST(ReadPly, AbsurdHeaderCountsFailFast) {
  TempDir dir;
  struct Case {
    std::string name, format, body, data, want;
  };
  const std::vector<Case> cases = {
      {"ascii_huge.ply", "ascii", "element vertex 1000000000000\n" + kXyzFloat, "1 2 3\n",
       ":9: unexpected end of file at vertex 1"},
      {"max_count.ply", "binary_little_endian", "element vertex 18446744073709551615\n" + kXyzFloat, "",
       ": vertex 0: unexpected end of data"},
      // 2^62 faces of 16 bytes: the element's byte size overflows 64 bits.
      {"overflow.ply", "binary_little_endian",
       "element face 4611686018427387904\nproperty double a\nproperty double b\nelement vertex 3\n" + kXyzFloat,
       std::string(64, '\0'), ": face 4: unexpected end of data"},
      // A list of 2^31 - 1 ints before the vertices.
      {"huge_list.ply", "binary_little_endian",
       "element face 1\nproperty list uint int vertex_indices\nelement vertex 1\n" + kXyzFloat,
       std::string("\xff\xff\xff\x7f", 4) + std::string(12, '\0'), ": face 0: unexpected end of data"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.write(c.name, ply_header(c.format, c.body) + c.data);
    EXPECT_CONTAINS(read_error(path), path + c.want);
  }
}

TEST(ReadPly, BinaryNonFinite) {
  TempDir dir;
  Bytes b(false);
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  b.put(0.f).put(0.f).put(0.f).put(0.f).put(0.f).put(1.f);
  b.put(inf).put(0.f).put(0.f).put(0.f).put(0.f).put(1.f);
  b.put(1.f).put(1.f).put(1.f).put(0.f).put(nan).put(1.f);
  b.put(2.f).put(2.f).put(2.f).put(0.f).put(0.f).put(1.f);
  const std::string path = dir.write(
      "inf.ply", ply_header("binary_little_endian", "element vertex 4\n" + kXyzFloat + kNormalsFloat) + b.str());
  EXPECT_CONTAINS(read_error(path), path + ": vertex 1: non-finite coordinate");

  ReadOptions opt;
  opt.drop_invalid = true;
  ReadInfo info;
  const PointCloud c = read_point_cloud(path, opt, &info);
  EXPECT_EQ(info.dropped_invalid, 2u);
  ASSERT_EQ(c.size(), 2u);
  ASSERT_TRUE(c.has_normals());
  expect_row(c.points, 0, 0, 0, 0);
  expect_row(c.points, 1, 2, 2, 2);
}

TEST(ReadPly, BrokenHeaders) {
  EXPECT_CONTAINS(read_error(data("bad_magic.ply")), "bad_magic.ply:1: not a PLY file");
  EXPECT_CONTAINS(read_error(data("bad_format.ply")), "bad_format.ply:2: bad format line");
  EXPECT_CONTAINS(read_error(data("bad_type.ply")), "bad_type.ply:4: unknown property type 'flaot'");
  EXPECT_CONTAINS(read_error(data("no_vertex.ply")), "no_vertex.ply: header: no vertex element");
  EXPECT_CONTAINS(read_error(data("no_z.ply")), "no_z.ply: header: the vertex element has no property 'z'");
  EXPECT_CONTAINS(read_error(data("no_end_header.ply")), "no_end_header.ply: header: no end_header");
  TempDir dir;
  EXPECT_CONTAINS(read_error(dir.write("noformat.ply", "ply\nelement vertex 1\n")),
                  "noformat.ply:2: missing format line");
  EXPECT_CONTAINS(read_error(dir.write("list_x.ply", ply_header("ascii",
                                                                "element vertex 1\nproperty list uchar float x\n"
                                                                "property float y\nproperty float z\n"))),
                  "list_x.ply: header: vertex property 'x' is a list");
  EXPECT_CONTAINS(
      read_error(dir.write("float_count.ply", ply_header("ascii", "element face 1\nproperty list float int v\n"))),
      "float_count.ply:4: list count type");
  EXPECT_CONTAINS(read_error(dir.write("bad_element.ply", ply_header("ascii", "element vertex many\n"))),
                  "bad_element.ply:3: bad element line");
  EXPECT_CONTAINS(read_error(dir.write("keyword.ply", ply_header("ascii", "elephant vertex 1\n"))),
                  "keyword.ply:3: unknown header keyword 'elephant'");
  EXPECT_CONTAINS(read_error(dir.write("empty.ply", "")), "empty.ply:1: empty file");
}

TEST(ReadPly, AsciiCountsDoNotMatchTheData) {
  EXPECT_CONTAINS(read_error(data("short.ply")), "short.ply:11: unexpected end of file at vertex 3");
  EXPECT_CONTAINS(read_error(data("short_faces.ply")), "short_faces.ply:13: too many values for vertex 3");
  EXPECT_CONTAINS(read_error(data("few_values.ply")), "few_values.ply:9: too few values for vertex 1");
  EXPECT_CONTAINS(read_error(data("bad_token.ply")), "bad_token.ply:9: non-numeric token 'zero'");
}

// ---------------------------------------------------------------------------
// OFF

TEST(ReadOff, CubeWithCommentsAndFaces) {
  ReadInfo info;
  const PointCloud c = read_point_cloud(data("cube.off"), {}, &info);
  ASSERT_EQ(c.size(), 8u);
  expect_row(c.points, 0, 0, 0, 0);
  expect_row(c.points, 4, 0, 0, 1);
  expect_row(c.points, 6, 1, 1, 1);
  EXPECT_FALSE(c.has_normals());
  EXPECT_EQ(info.ignored_elements, 6u);
}

TEST(ReadOff, NormalsAndColors) {
  const PointCloud n = read_point_cloud(data("noff.off"));
  ASSERT_EQ(n.size(), 3u);
  ASSERT_TRUE(n.has_normals());
  expect_row(n.normals, 1, 0, 0, 1);

  // Counts on the keyword line, normals before the colors.
  const PointCloud cn = read_point_cloud(data("cnoff.off"));
  ASSERT_EQ(cn.size(), 2u);
  expect_row(cn.points, 1, 4, 5, 6);
  ASSERT_TRUE(cn.has_normals());
  expect_row(cn.normals, 1, 0, 1, 0);

  TempDir dir;
  const PointCloud col = read_point_cloud(dir.write("c.off", "COFF\n1 0 0\n1 2 3 255 0 0 255\n"));
  ASSERT_EQ(col.size(), 1u);
  expect_row(col.points, 0, 1, 2, 3);
  EXPECT_FALSE(col.has_normals());
}

TEST(ReadOff, Broken) {
  EXPECT_CONTAINS(read_error(data("short.off")),
                  "short.off:6: unexpected end of file: the header declares 4 vertices, found 3");
  EXPECT_CONTAINS(read_error(data("short_faces.off")), "short_faces.off:8: unexpected end of file");
  EXPECT_CONTAINS(read_error(data("no_counts.off")), "no_counts.off:2: bad counts line '0.5 0.5 0.5'");
  EXPECT_CONTAINS(read_error(data("missing_counts.off")),
                  "missing_counts.off:2: unexpected end of file: missing counts line");
  EXPECT_CONTAINS(read_error(data("bad_header.off")), "bad_header.off:1: not an OFF file");
  EXPECT_CONTAINS(read_error(data("bad_token.off")), "bad_token.off:4: non-numeric token 'x'");
  EXPECT_CONTAINS(read_error(data("extra_lines.off")), "extra_lines.off:4: more lines than the header declares");
  TempDir dir;
  EXPECT_CONTAINS(read_error(dir.write("nfew.off", "NOFF\n1 0 0\n0 0 0 1\n")),
                  "nfew.off:3: too few values for vertex 0");
  EXPECT_CONTAINS(read_error(dir.write("bin.off", "OFF BINARY\n")), "bin.off:1: binary OFF is not supported");
  EXPECT_CONTAINS(read_error(dir.write("4d.off", "4OFF\n1 0 0\n0 0 0 0\n")), "4d.off:1: unsupported OFF variant");
  EXPECT_CONTAINS(read_error(dir.write("comments.off", "# only a comment\n")), "comments.off:1: empty file");
}

// ---------------------------------------------------------------------------
// OBJ

TEST(ReadObj, VerticesAndNormals) {
  const PointCloud c = read_point_cloud(data("mesh.obj"));
  ASSERT_EQ(c.size(), 4u);
  expect_row(c.points, 1, 1, 0, 0);  // w ignored
  expect_row(c.points, 3, 0, 1, 0);
  ASSERT_TRUE(c.has_normals());
  expect_row(c.normals, 0, 0, 0, 1);
  expect_row(c.normals, 3, 0, 0, -1);
}

TEST(ReadObj, NormalsOnlyWhenOnePerVertex) {
  const PointCloud c = read_point_cloud(data("vn_mismatch.obj"));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_FALSE(c.has_normals());
  EXPECT_EQ(c.normals.rows(), 0);
}

TEST(ReadObj, Broken) {
  EXPECT_CONTAINS(read_error(data("few_values.obj")), "few_values.obj:3: expected x y z after 'v', found 2 values");
  EXPECT_CONTAINS(read_error(data("bad_token.obj")), "bad_token.obj:2: non-numeric token 'one'");
  EXPECT_CONTAINS(read_error(data("nan.obj")), "nan.obj:2: non-finite coordinate");
}

TEST(ReadObj, DropInvalidKeepsNormalsAligned) {
  ReadOptions opt;
  opt.drop_invalid = true;
  ReadInfo info;
  const PointCloud c = read_point_cloud(data("nan.obj"), opt, &info);
  EXPECT_EQ(info.dropped_invalid, 1u);
  ASSERT_EQ(c.size(), 2u);
  expect_row(c.points, 1, 1, 1, 1);
  EXPECT_TRUE(c.has_normals());
}

// ---------------------------------------------------------------------------
// XYZ / PTS / TXT

TEST(ReadXyz, CommentsBlankLinesAndNormals) {
  const PointCloud c = read_point_cloud(data("points.xyz"));
  ASSERT_EQ(c.size(), 3u);
  expect_row(c.points, 1, 1.5, -2, 0.3);
  expect_row(c.points, 2, -4, 5, 6);
  ASSERT_TRUE(c.has_normals());
  expect_row(c.normals, 1, 0, 1, 0);
}

TEST(ReadXyz, PtsCountLine) {
  const PointCloud c = read_point_cloud(data("count.pts"));
  ASSERT_EQ(c.size(), 3u);
  expect_row(c.points, 0, 1, 2, 3);
  expect_row(c.points, 2, 7, 8, 9.25);
  EXPECT_FALSE(c.has_normals());
  EXPECT_CONTAINS(read_error(data("short_count.pts")), "short_count.pts:5: unexpected end of file");
  EXPECT_CONTAINS(read_error(data("long_count.pts")), "long_count.pts:4: more points than the count line declares (2)");
}

TEST(ReadXyz, FormatOptionOverridesExtension) {
  TempDir dir;
  const std::string path = dir.write("cloud.dat", "1 2 3\r\n+4 .5 -6e2\r\n");
  EXPECT_CONTAINS(read_error(path), "unknown format");
  ReadOptions opt;
  opt.format = Format::Xyz;
  const PointCloud c = read_point_cloud(path, opt);
  ASSERT_EQ(c.size(), 2u);
  expect_row(c.points, 1, 4, 0.5, -600);
}

TEST(ReadXyz, NormalsOnlyWhenEveryLineHasThem) {
  TempDir dir;
  const PointCloud c = read_point_cloud(dir.write("mixed.xyz", "0 0 0 0 0 1\n1 1 1\n2 2 2 1 0 0\n"));
  ASSERT_EQ(c.size(), 3u);
  EXPECT_FALSE(c.has_normals());
}

TEST(ReadXyz, Broken) {
  EXPECT_CONTAINS(read_error(data("bad_token.xyz")), "bad_token.xyz:3: non-numeric token 'abc'");
  EXPECT_CONTAINS(read_error(data("few_values.xyz")), "few_values.xyz:2: expected 3 or 6 values");
  EXPECT_CONTAINS(read_error(data("nan.xyz")), "nan.xyz:3: non-finite coordinate");
  EXPECT_CONTAINS(read_error(data("nan_normal.xyz")), "nan_normal.xyz:2: non-finite normal");
  EXPECT_CONTAINS(read_error(data("empty.xyz")), "empty.xyz:1: empty file");
  TempDir dir;
  EXPECT_CONTAINS(read_error(dir.write("comma.txt", "1 2 3\n1,5 2 3\n")), "comma.txt:2: non-numeric token '1,5'");
  EXPECT_CONTAINS(read_error(dir.write("blank.xyz", "\n  \n\t\n")), "blank.xyz:1: empty file");
  EXPECT_CONTAINS(read_error(dir.write("huge.xyz", "1 2 1e999\n")), "huge.xyz:1: non-finite coordinate");
  const PointCloud tiny = read_point_cloud(dir.write("tiny.xyz", "1 2 1e-999\n"));
  expect_row(tiny.points, 0, 1, 2, 0);
}

TEST(ReadXyz, DropInvalid) {
  ReadOptions opt;
  opt.drop_invalid = true;
  ReadInfo info;
  const PointCloud c = read_point_cloud(data("nan.xyz"), opt, &info);
  EXPECT_EQ(info.dropped_invalid, 2u);
  ASSERT_EQ(c.size(), 3u);
  expect_row(c.points, 0, 0, 0, 0);
  expect_row(c.points, 1, 1, 1, 1);
  expect_row(c.points, 2, 2, 2, 2);

  const PointCloud n = read_point_cloud(data("nan_normal.xyz"), opt, &info);
  EXPECT_EQ(info.dropped_invalid, 1u);  // ReadInfo is reset by each call
  ASSERT_EQ(n.size(), 1u);
  EXPECT_TRUE(n.has_normals());
}

TEST(ReadXyz, LongFileAcrossBufferChunks) {
  TempDir dir;
  std::string text = "# many points\n";
  const int n = 120000;  // about 2.6 MB, more than one read chunk
  for (int i = 0; i < n; ++i) text += std::to_string(i) + " " + std::to_string(-i) + " 0.125 0 0 1\n";
  const std::string path = dir.write("long.xyz", text + "1 2 x\n");
  EXPECT_CONTAINS(read_error(path), "long.xyz:" + std::to_string(n + 2) + ": non-numeric token 'x'");
  const PointCloud c = read_point_cloud(dir.write("long2.xyz", text));
  ASSERT_EQ(c.size(), static_cast<std::size_t>(n));
  expect_row(c.points, n - 1, n - 1, -(n - 1), 0.125);
  EXPECT_TRUE(c.has_normals());
}

TEST(ReadPointCloud, MissingFile) {
  const std::string path = data("does_not_exist.xyz");
  const std::string msg = read_error(path);
  EXPECT_CONTAINS(msg, path + ": cannot open: ");
  EXPECT_CONTAINS(msg, "No such file");
  EXPECT_CONTAINS(read_error(std::string(FEATLINE_TEST_DATA) + "/../data.xyz"), "cannot open");
}

TEST(ReadPointCloud, Fandisk) {
  ReadInfo info;
  const PointCloud c = read_point_cloud(std::string(FEATLINE_DATA) + "/fandisk.off", {}, &info);
  ASSERT_EQ(c.size(), 6475u);
  expect_row(c.points, 0, 0.1696, 0.04095, -0.0471);
  EXPECT_FALSE(c.has_normals());
  EXPECT_EQ(info.ignored_elements, 12946u);
}

// ---------------------------------------------------------------------------
// Triangle meshes

TEST(ReadTriangleMesh, Fandisk) {
  const TriangleMesh m = read_triangle_mesh(std::string(FEATLINE_DATA) + "/fandisk.off");
  EXPECT_EQ(m.vertices.rows(), 6475);
  EXPECT_EQ(m.faces.rows(), 12946);
  EXPECT_NEAR(m.vertices(0, 0), 0.1696, 1e-7);  // OpenMesh parses OFF in single precision
  EXPECT_GE(m.faces.minCoeff(), 0);
  EXPECT_LT(m.faces.maxCoeff(), 6475);
}

TEST(ReadTriangleMesh, QuadsAreSplitAndCommentsSkipped) {
  const TriangleMesh m = read_triangle_mesh(data("cube.off"));
  ASSERT_EQ(m.vertices.rows(), 8);
  EXPECT_EQ(m.faces.rows(), 12);
  EXPECT_DOUBLE_EQ(m.vertices(6, 0), 1.0);
  EXPECT_DOUBLE_EQ(m.vertices(6, 2), 1.0);
}

TEST(ReadTriangleMesh, Ply) {
  const TriangleMesh m = read_triangle_mesh(data("ascii.ply"));
  EXPECT_EQ(m.vertices.rows(), 4);
  ASSERT_EQ(m.faces.rows(), 2);
  EXPECT_EQ(m.faces(1, 0) + m.faces(1, 1) + m.faces(1, 2), 0 + 2 + 3);
}

TEST(ReadTriangleMesh, Failures) {
  const std::string missing = data("no_such_mesh.off");
  EXPECT_CONTAINS(io_error([&] { read_triangle_mesh(missing); }), missing + ": cannot open: ");
  const std::string broken = data("bad_magic.ply");
  EXPECT_CONTAINS(io_error([&] { read_triangle_mesh(broken); }), broken + ":1: not a PLY file");
  const std::string unknown = data("points.xyz");
  EXPECT_CONTAINS(io_error([&] { read_triangle_mesh(unknown); }), unknown + ": cannot read mesh");
  const std::string empty = data("missing_counts.off");
  // Checked before OpenMesh sees it: its OFF reader runs on uninitialized
  // counts here (it hung now and then).
  EXPECT_CONTAINS(io_error([&] { read_triangle_mesh(empty); }), empty + ":2: unexpected end of file: missing counts");
}

// OBJ faces are checked against the elements read before them: OpenMesh's
// reader aborts on an index out of range (a fuzz_mesh_reader finding).
TEST(ReadTriangleMesh, ObjFaceIndicesOutOfRangeAreRejected) {
  const TempDir dir;
  const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
  const std::string good = dir.write("good.obj", head + "f 1/1/1 2//1 -1/1\n");
  EXPECT_EQ(read_triangle_mesh(good).faces.rows(), 1);
  const struct {
    const char* face;
    const char* token;
  } bad[] = {{"f 1 2 4", "'4'"},   {"f 1 2 -4", "'-4'"}, {"f 0 1 2", "'0'"},        {"f /1/ 1 2", "'/1/'"},
             {"f 1/2 2 3", "'1/2'"}, {"f 1//2 2 3", "'1//2'"}, {"f 1/1/1/1 2 3", "'1/1/1/1'"}, {"f a 2 3", "'a'"}};
  for (const auto& b : bad) {
    const std::string path = dir.write("bad.obj", head + "# a comment\n" + b.face + "\n");
    EXPECT_CONTAINS(io_error([&] { read_triangle_mesh(path); }),
                    path + ":7: face vertex " + b.token + " names no element read before it")
        << b.face;
  }
  // OpenMesh's OFF reader reserved gigabytes for the counts it failed to read here.
  const std::string none = dir.write("none.off", "OFF 0\n");
  EXPECT_CONTAINS(io_error([&] { read_triangle_mesh(none); }), none + ": cannot read mesh: no vertices");
  const std::string two = dir.write("two.obj", head + "f 1 2\n");
  EXPECT_CONTAINS(io_error([&] { read_triangle_mesh(two); }), two + ":6: a face needs at least 3 vertices");
}

// ---------------------------------------------------------------------------
// Atomic output

TEST(WriteFileAtomically, WritesAndReplaces) {
  TempDir dir;
  const std::string path = dir.file("out.txt");
  write_file_atomically(path, [](std::ostream& os) { os << "first"; });
  EXPECT_EQ(slurp(path), "first");
  write_file_atomically(path, [](std::ostream& os) { os << "second"; });
  EXPECT_EQ(slurp(path), "second");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.txt"});
}

TEST(WriteFileAtomically, ThrowingWriterLeavesTheOldFile) {
  TempDir dir;
  const std::string path = dir.write("out.txt", "old");
  try {
    write_file_atomically(path, [](std::ostream& os) {
      os << "partial";
      throw std::runtime_error("writer failed");
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "writer failed");
  }
  EXPECT_EQ(slurp(path), "old");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.txt"});
}

TEST(WriteFileAtomically, StreamErrorLeavesTheOldFile) {
  TempDir dir;
  const std::string path = dir.write("out.txt", "old");
  const std::string msg = io_error([&] {
    write_file_atomically(path, [](std::ostream& os) {
      os << "partial";
      os.setstate(std::ios::badbit);
    });
  });
  EXPECT_CONTAINS(msg, path + ": cannot write");
  EXPECT_EQ(slurp(path), "old");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.txt"});
}

TEST(WriteFileAtomically, MissingDirectory) {
  TempDir dir;
  const std::string path = dir.file("no/such/dir/out.txt");
  const std::string msg = io_error([&] { write_file_atomically(path, [](std::ostream& os) { os << "x"; }); });
  EXPECT_CONTAINS(msg, path + ": cannot write: ");
  EXPECT_TRUE(dir.entries().empty());
}

TEST(OutputBatch, CommitsAllOrNothing) {
  TempDir dir;
  const std::string a = dir.write("a.txt", "old a"), b = dir.file("b.txt");
  {
    OutputBatch batch;
    write_file_atomically(a, [](std::ostream& os) { os << "new a"; });
    write_file_atomically(b, [](std::ostream& os) { os << "new b"; });
    EXPECT_EQ(slurp(a), "old a");  // not yet
    EXPECT_FALSE(fs::exists(b));
    batch.commit();
  }
  EXPECT_EQ(slurp(a), "new a");
  EXPECT_EQ(slurp(b), "new b");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.txt", "b.txt"}));
  // A failure on the second output: the first is not replaced either.
  try {
    OutputBatch batch;
    write_file_atomically(a, [](std::ostream& os) { os << "newer a"; });
    write_file_atomically(dir.file("no/such/dir/c.txt"), [](std::ostream& os) { os << "c"; });
    batch.commit();
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "c.txt: cannot write");
  }
  EXPECT_EQ(slurp(a), "new a");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.txt", "b.txt"}));
  // After the batch, writes rename at once again.
  write_file_atomically(b, [](std::ostream& os) { os << "direct"; });
  EXPECT_EQ(slurp(b), "direct");
}

TEST(OutputBatch, NestedBatchesCommitInnermostFirst) {
  TempDir dir;
  const std::string a = dir.file("a.txt"), b = dir.file("b.txt");
  OutputBatch outer;
  write_file_atomically(a, [](std::ostream& os) { os << "a"; });
  {
    OutputBatch inner;
    write_file_atomically(b, [](std::ostream& os) { os << "b"; });
    EXPECT_THROW(outer.commit(), std::invalid_argument);
    inner.commit();
  }
  EXPECT_EQ(slurp(b), "b");
  EXPECT_FALSE(fs::exists(a));
  outer.commit();
  EXPECT_EQ(slurp(a), "a");
}

TEST(WriteFileAtomically, RenameOntoADirectoryFails) {
  TempDir dir;
  fs::create_directories(dir.file("target"));
  const std::string path = dir.file("target");
  EXPECT_CONTAINS(io_error([&] { write_file_atomically(path, [](std::ostream& os) { os << "x"; }); }),
                  path + ": cannot write: ");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"target"});
}

// ---------------------------------------------------------------------------
// LABELS.ply

/// A result with distinct, float-exact values for n points.
FeatureResult labels_result(const PointCloud& cloud) {
  const auto n = static_cast<Eigen::Index>(cloud.size());
  FeatureResult r;
  r.normals.resize(n, 3);
  r.curvature.resize(n);
  r.crease_penalty.resize(n);
  r.border_penalty.resize(n);
  r.corner_penalty.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    r.normals.row(i) << (i % 3 == 0), (i % 3 == 1), (i % 3 == 2);
    r.curvature[i] = 0.25 * static_cast<double>(i);
    r.crease_penalty[i] = 0.5;
    r.border_penalty[i] = 0.125 * static_cast<double>(i);
    r.corner_penalty[i] = -1.0;
    r.labels.push_back(static_cast<std::uint8_t>(i % 16));
  }
  return r;
}

TEST(WriteLabelsPly, HeaderSizeAndRoundTrip) {
  TempDir dir;
  PointCloud cloud;
  cloud.points.resize(5, 3);
  for (Eigen::Index i = 0; i < 5; ++i)
    cloud.points.row(i) << 0.5 * static_cast<double>(i), -1.0, 2.0 + static_cast<double>(i);
  const FeatureResult r = labels_result(cloud);
  const std::string path = dir.file("LABELS.ply");
  write_labels_ply(path, cloud, r);

  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment featline labels\nelement vertex 5\n"
      "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty float curvature\nproperty float crease_penalty\n"
      "property float border_penalty\nproperty float corner_penalty\nproperty uchar label\nend_header\n";
  const std::string bytes = slurp(path);
  ASSERT_EQ(bytes.size(), header.size() + 41 * 5);
  EXPECT_EQ(bytes.substr(0, header.size()), header);

  // The last record: label byte and curvature at their offsets.
  const char* last = bytes.data() + header.size() + 41 * 4;
  float curvature = 0;
  std::memcpy(&curvature, last + 24, 4);  // the test host is little endian, like the file
  EXPECT_EQ(curvature, 1.0f);
  EXPECT_EQ(static_cast<unsigned char>(last[40]), 4u);

  ReadInfo info;
  const PointCloud back = read_point_cloud(path, {}, &info);
  ASSERT_EQ(back.size(), 5u);
  ASSERT_TRUE(back.has_normals());
  EXPECT_EQ(back.points, cloud.points);
  EXPECT_EQ(back.normals, r.normals);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"LABELS.ply"});
}

TEST(WriteLabelsPly, RecoveredPositionsAndSides) {
  TempDir dir;
  PointCloud cloud;
  cloud.points.resize(4, 3);
  for (Eigen::Index i = 0; i < 4; ++i) cloud.points.row(i) << static_cast<double>(i), 0.0, 1.0;
  FeatureResult r = labels_result(cloud);
  r.recovered = true;
  r.recovery.positions = cloud.points;
  r.recovery.positions(2, 1) = 0.5;  // point 2 moved
  r.recovery.side = {-1, 0, 3, 7};
  const std::string path = dir.file("LABELS.ply");
  write_labels_ply(path, cloud, r);
  const std::string bytes = slurp(path);
  const std::size_t header = bytes.find("end_header\n") + 11;
  EXPECT_NE(bytes.find("property float rx\nproperty float ry\nproperty float rz\nproperty int side\n"),
            std::string::npos);
  ASSERT_EQ(bytes.size(), header + 57 * 4);
  const char* rec2 = bytes.data() + header + 57 * 2;
  float ry = 0;
  std::int32_t side = 0;
  std::memcpy(&ry, rec2 + 45, 4);
  std::memcpy(&side, rec2 + 53, 4);
  EXPECT_EQ(ry, 0.5f);
  EXPECT_EQ(side, 3);
  std::memcpy(&side, bytes.data() + header + 53, 4);
  EXPECT_EQ(side, -1);
  r.recovery.side.pop_back();
  EXPECT_THROW(write_labels_ply(dir.file("B.ply"), cloud, r), std::invalid_argument);
}

TEST(WriteTriangleMesh, OrientsConsistentlyAndRoundTrips) {
  TempDir dir;
  Points v(4, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  // A tetrahedron with two faces turned the wrong way.
  const std::vector<std::array<std::int32_t, 3>> tris = {{0, 2, 1}, {0, 1, 3}, {1, 3, 2}, {0, 2, 3}};
  for (const std::string ext : {".off", ".obj", ".ply", ".stl"}) {
    SCOPED_TRACE(ext);
    const std::string path = dir.file("m" + ext);
    const MeshWriteInfo info = write_triangle_mesh(path, v, tris);
    EXPECT_EQ(info.faces, 4u);
    EXPECT_EQ(info.dropped_faces, 0u);
    const TriangleMesh back = read_triangle_mesh(path);
    ASSERT_EQ(back.faces.rows(), 4);
    if (ext == ".stl") continue;  // STL repeats vertices per face
    ASSERT_EQ(back.vertices.rows(), 4);
    // Consistent orientation: every directed edge appears exactly once.
    std::set<std::pair<int, int>> directed;
    for (Eigen::Index f = 0; f < back.faces.rows(); ++f)
      for (int e = 0; e < 3; ++e) EXPECT_TRUE(directed.insert({back.faces(f, e), back.faces(f, (e + 1) % 3)}).second);
    EXPECT_EQ(directed.size(), 12u);
  }
  EXPECT_THROW(write_triangle_mesh(dir.file("m.xyz"), v, tris), IoError);
  EXPECT_THROW(write_triangle_mesh(dir.file("m2.off"), v, {{0, 1, 7}}), std::invalid_argument);
}

TEST(WritePolylines, ObjAndPlyLayouts) {
  TempDir dir;
  Points a(3, 3), b(4, 3);
  a << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  b << 0, 1, 0, 1, 1, 0, 1, 2, 0, 0, 2, 0;
  const std::vector<Points> lines = {a, b};
  write_polylines(dir.file("L.obj"), lines, {false, true}, {FeatureKind::Crease, FeatureKind::Border});
  const std::string obj = slurp(dir.file("L.obj"));
  EXPECT_NE(obj.find("o crease_0\nl 1 2 3\n"), std::string::npos);
  EXPECT_NE(obj.find("o border_0\nl 4 5 6 7 4\n"), std::string::npos);
  write_polylines(dir.file("L.ply"), lines, {false, true}, {FeatureKind::Crease, FeatureKind::Border});
  const std::string ply = slurp(dir.file("L.ply"));
  EXPECT_NE(ply.find("element vertex 7\n"), std::string::npos);
  EXPECT_NE(ply.find("element edge 6\n"), std::string::npos);  // 2 + 4 (closed)
  const std::size_t header = ply.find("end_header\n") + 11;
  EXPECT_EQ(ply.size(), header + 12 * 7 + 9 * 6);
  EXPECT_THROW(write_polylines(dir.file("L.txt"), lines, {false, true}, {FeatureKind::Crease, FeatureKind::Border}),
               IoError);
  EXPECT_THROW(write_polylines(dir.file("M.obj"), lines, {false}, {FeatureKind::Crease}), std::invalid_argument);
}

TEST(WriteLabelsPly, SizeMismatchIsAnInvalidCall) {
  TempDir dir;
  PointCloud cloud;
  cloud.points = Points::Zero(3, 3);
  FeatureResult r = labels_result(cloud);
  r.labels.pop_back();
  EXPECT_THROW(write_labels_ply(dir.file("LABELS.ply"), cloud, r), std::invalid_argument);
  EXPECT_TRUE(dir.entries().empty());
}

// ---------------------------------------------------------------------------
// LINES.ply / LINES.obj

/// 10 points; creases 1-2-4 and 8-9, a border loop 3-5-6; 0 and 7 unused.
struct LinesFixture {
  PointCloud cloud;
  FeatureResult result;
  LinesFixture() {
    cloud.points.resize(10, 3);
    for (Eigen::Index i = 0; i < 10; ++i)
      cloud.points.row(i) << 0.1 * static_cast<double>(i), static_cast<double>(i), -0.5;
    result.crease_edges = {{1, 2}, {2, 4}, {8, 9}};
    result.border_edges = {{3, 5}, {5, 6}, {3, 6}};
    result.strips.push_back({FeatureKind::Crease, false, {1, 2, 4}});
    result.strips.push_back({FeatureKind::Crease, false, {8, 9}});
    result.strips.push_back({FeatureKind::Border, true, {3, 5, 6}});
  }
};

TEST(WriteLines, Ply) {
  TempDir dir;
  const LinesFixture f;
  const std::string path = dir.file("LINES.ply");
  write_lines(path, f.cloud, f.result);

  ReadInfo info;
  const PointCloud back = read_point_cloud(path, {}, &info);
  const std::vector<int> used = {1, 2, 3, 4, 5, 6, 8, 9};
  ASSERT_EQ(back.size(), used.size());
  EXPECT_EQ(info.ignored_elements, 6u);
  for (std::size_t k = 0; k < used.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(back.points(static_cast<Eigen::Index>(k), c),
                static_cast<double>(static_cast<float>(f.cloud.points(used[k], c))));
    }
  }

  const std::string bytes = slurp(path);
  const std::string end = "end_header\n";
  const std::size_t body = bytes.find(end) + end.size();
  const std::string header = bytes.substr(0, body);
  EXPECT_CONTAINS(header, "format binary_little_endian 1.0\n");
  EXPECT_CONTAINS(header, "element vertex 8\nproperty float x\nproperty float y\nproperty float z\n");
  EXPECT_CONTAINS(header, "element edge 6\nproperty int vertex1\nproperty int vertex2\nproperty uchar kind\n");
  ASSERT_EQ(bytes.size(), body + 12 * 8 + 9 * 6);
  const int expected[6][3] = {{0, 1, 1}, {1, 3, 1}, {6, 7, 1}, {2, 4, 2}, {4, 5, 2}, {2, 5, 2}};
  for (int e = 0; e < 6; ++e) {
    const char* p = bytes.data() + body + 12 * 8 + 9 * e;
    std::int32_t a = 0, b = 0;
    std::memcpy(&a, p, 4);
    std::memcpy(&b, p + 4, 4);
    EXPECT_EQ(a, expected[e][0]) << "edge " << e;
    EXPECT_EQ(b, expected[e][1]) << "edge " << e;
    EXPECT_EQ(static_cast<int>(static_cast<unsigned char>(p[8])), expected[e][2]) << "edge " << e;
  }
}

TEST(WriteLines, Obj) {
  TempDir dir;
  const LinesFixture f;
  const std::string path = dir.file("LINES.OBJ");
  write_lines(path, f.cloud, f.result);
  const std::string expected =
      "# featline lines\n"
      "v 0.1 1 -0.5\n"
      "v 0.2 2 -0.5\n"
      "v 0.300000000 3 -0.5\n"
      "v 0.4 4 -0.5\n"
      "v 0.5 5 -0.5\n"
      "v 0.600000000 6 -0.5\n"
      "v 0.8 8 -0.5\n"
      "v 0.9 9 -0.5\n"
      "o crease_0\n"
      "l 1 2 4\n"
      "o crease_1\n"
      "l 7 8\n"
      "o border_0\n"
      "l 3 5 6 3\n";
  const std::string text = slurp(path);
  // %.9g of 0.1 * 3 and 0.1 * 6 (not exactly 0.3 and 0.6 in binary).
  char p3[32], p6[32];
  std::snprintf(p3, sizeof p3, "%.9g", 0.1 * 3);
  std::snprintf(p6, sizeof p6, "%.9g", 0.1 * 6);
  std::string want = expected;
  want.replace(want.find("0.300000000"), 11, p3);
  want.replace(want.find("0.600000000"), 11, p6);
  EXPECT_EQ(text, want);

  ReadOptions opt;
  opt.format = Format::Obj;
  const PointCloud back = read_point_cloud(path, opt);
  EXPECT_EQ(back.size(), 8u);
}

TEST(WriteLines, DeterministicAndEmpty) {
  TempDir dir;
  const LinesFixture f;
  write_lines(dir.file("a.ply"), f.cloud, f.result);
  write_lines(dir.file("b.ply"), f.cloud, f.result);
  EXPECT_EQ(slurp(dir.file("a.ply")), slurp(dir.file("b.ply")));

  const FeatureResult none;
  write_lines(dir.file("none.obj"), f.cloud, none);
  EXPECT_EQ(slurp(dir.file("none.obj")), "# featline lines\n");
  write_lines(dir.file("none.ply"), f.cloud, none);
  EXPECT_CONTAINS(slurp(dir.file("none.ply")), "element vertex 0\n");
}

TEST(WriteLines, UnknownExtension) {
  TempDir dir;
  const LinesFixture f;
  const std::string path = dir.file("LINES.svg");
  EXPECT_CONTAINS(io_error([&] { write_lines(path, f.cloud, f.result); }), path + ": unknown lines format");
  EXPECT_TRUE(dir.entries().empty());
}

}  // namespace
}  // namespace featline
