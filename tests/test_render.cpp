/// @file test_render.cpp
/// Pictures (render.h): the cube of Fig. 1 seen from the iso view, as points
/// and as a mesh, with its visible edges drawn and its hidden ones not;
/// views, PNG output and determinism.

#include <gtest/gtest.h>
#include <omp.h>
#include <png.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <vector>

#include "featline/extract.h"
#include "featline/render.h"
#include "shapes.h"
#include "temp_dir.h"

namespace featline {
namespace {

namespace fs = std::filesystem;
using testing::Segment;

bool is_crease(const Rgb& c) { return c.b > 90 && c.b > c.r + 60 && c.b > c.g + 50; }
bool is_border(const Rgb& c) { return c.r > 150 && c.r > c.g + 80 && c.r > c.b + 80; }
bool is_junction(const Rgb& c) { return c.r > 200 && c.g > 120 && c.g < 220 && c.b < 90; }
bool is_background(const Rgb& c) { return c == Rgb{255, 255, 255}; }

// Whether some pixel within `radius` pixels of p passes `test`.
template <class Test>
bool near(const Image& img, const Eigen::Vector2d& p, int radius, Test test) {
  const int cx = static_cast<int>(std::floor(p.x())), cy = static_cast<int>(std::floor(p.y()));
  for (int y = cy - radius; y <= cy + radius; ++y)
    for (int x = cx - radius; x <= cx + radius; ++x)
      if (x >= 0 && y >= 0 && x < img.width && y < img.height &&
          (x - cx) * (x - cx) + (y - cy) * (y - cy) <= radius * radius && test(img.at(x, y)))
        return true;
  return false;
}

// Share of the points at t in [t0, t1] along the projected segment with a
// pixel passing `test` within `radius` pixels.
template <class Test>
double share_along(const Image& img, const Camera& cam, const Segment& s, double t0, double t1, int radius, Test test) {
  const int n = 33;
  int hits = 0;
  for (int k = 0; k < n; ++k) {
    const double t = t0 + (t1 - t0) * k / (n - 1);
    hits += near(img, cam.project(s.a + t * (s.b - s.a)), radius, test) ? 1 : 0;
  }
  return static_cast<double>(hits) / n;
}

// The 12 edges of the cube [-1, 1]^3: the iso camera looks from (1, -1, 1),
// so the 3 edges at (-1, 1, -1) are hidden and the other 9 visible.
struct CubeEdges {
  std::vector<Segment> visible, hidden;
};

CubeEdges cube_edges() {
  CubeEdges e;
  const Eigen::Vector3d back(-1, 1, -1);
  for (int a = 0; a < 8; ++a)
    for (int axis = 0; axis < 3; ++axis) {
      if (a & (1 << axis)) continue;
      const int b = a | (1 << axis);
      auto corner = [](int c) { return Eigen::Vector3d(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1); };
      const Segment s{corner(a), corner(b)};
      (s.a == back || s.b == back ? e.hidden : e.visible).push_back(s);
    }
  return e;
}

// The centers of the 3 faces toward the iso camera.
const std::array<Eigen::Vector3d, 3> kFrontFaces = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0),
                                                    Eigen::Vector3d(0, 0, 1)};

// The iso picture of a cube: crease colour along the 9 visible edges, none
// on the 3 hidden ones or about the face centers, grey faces without holes.
// `radius`: how far off the true edges the lines may be, pixels.
void expect_cube_picture(const Image& img, const Camera& cam, double face_grey, double grey_tol, int radius = 2) {
  const CubeEdges e = cube_edges();
  ASSERT_EQ(e.visible.size(), 9u);
  ASSERT_EQ(e.hidden.size(), 3u);
  for (const Segment& s : e.visible) {
    SCOPED_TRACE(::testing::Message() << "visible edge " << s.a.transpose() << " - " << s.b.transpose());
    EXPECT_GE(share_along(img, cam, s, 0.08, 0.92, radius, is_crease), 0.95);
  }
  for (const Segment& s : e.hidden) {
    SCOPED_TRACE(::testing::Message() << "hidden edge " << s.a.transpose() << " - " << s.b.transpose());
    EXPECT_EQ(share_along(img, cam, s, 0.15, 0.85, 2, is_crease), 0.0);
  }
  for (const Eigen::Vector3d& c : kFrontFaces) {
    SCOPED_TRACE(::testing::Message() << "face center " << c.transpose());
    const Eigen::Vector2d p = cam.project(c);
    EXPECT_FALSE(near(img, p, 15, is_crease));
    EXPECT_FALSE(near(img, p, 30, is_background));  // no holes between the splats
    const Rgb g = img.at(static_cast<int>(p.x()), static_cast<int>(p.y()));
    EXPECT_NEAR(g.r, face_grey, grey_tol);
    EXPECT_EQ(g.r, g.g);
    EXPECT_EQ(g.g, g.b);
  }
  EXPECT_TRUE(is_background(img.at(0, 0)));
  EXPECT_TRUE(is_background(img.at(img.width - 1, img.height - 1)));
}

// Lambert under the headlight at 1/sqrt(3) (every face of the iso view),
// with the default surface grey and ambient term.
double iso_face_grey() {
  const RenderOptions o;
  return o.surface.r * (o.ambient + (1 - o.ambient) / std::sqrt(3.0));
}

TEST(Render, IsoCubePointsShowVisibleEdgesOnly) {
  const testing::Shape s = testing::sample_cube_surface(20000, 3);
  const FeatureResult r = extract_features(s.cloud);
  ASSERT_EQ(r.strips.size(), 12u);
  const FeatureLines lines = feature_lines(s.cloud, r);
  ASSERT_EQ(lines.lines.size(), 12u);
  EXPECT_EQ(lines.junctions.rows(), 8);
  RenderOptions o;
  o.spacing = r.mean_density;
  const Image img = render_points(s.cloud.points, shading_normals(s.cloud, r), lines, o);
  ASSERT_EQ(img.width, 1024);
  ASSERT_EQ(img.height, 768);
  ASSERT_EQ(img.rgb.size(), 3u * 1024 * 768);
  expect_cube_picture(img, frame_camera(s.cloud.points, o), iso_face_grey(), 6);
  // A junction dot at a visible corner, none at the hidden one's place
  // away from the front corner (both project to the center).
  const Camera cam = frame_camera(s.cloud.points, o);
  EXPECT_TRUE(near(img, cam.project(Eigen::Vector3d(1, 1, 1)), 2, is_junction));
  EXPECT_TRUE(near(img, cam.project(Eigen::Vector3d(1, -1, 1)), 2, is_junction));
}

// Near an edge of the cube the normals of Sec. 3.1 lean toward the other
// face; shading_normals puts them back on the faces.
TEST(Render, ShadingNormalsKeepFacesFlatToTheCreases) {
  const testing::Shape s = testing::sample_cube_surface(20000, 8);
  const FeatureResult r = extract_features(s.cloud);
  ASSERT_TRUE(r.recovered);
  const Points sn = shading_normals(s.cloud, r);
  ASSERT_EQ(sn.rows(), s.cloud.points.rows());
  const double band = 3 * r.mean_density;
  std::size_t near_edges = 0, off_before = 0, off_after = 0, changed_far = 0;
  for (Eigen::Index i = 0; i < sn.rows(); ++i) {
    const Eigen::Vector3d p = s.cloud.points.row(i);
    // The faces this point is within `band` of, by their normals.
    double best_before = 180, best_after = 180;
    int faces = 0;
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(p[axis]) < 1 - band) continue;
      ++faces;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = 1;
      auto angle = [&](const Eigen::Vector3d& v) {
        return std::acos(std::min(1.0, std::abs(v.dot(n)))) * 180 / 3.14159265358979;
      };
      best_before = std::min(best_before, angle(r.normals.row(i).transpose()));
      best_after = std::min(best_after, angle(sn.row(i).transpose()));
    }
    EXPECT_NEAR(sn.row(i).norm(), 1, 1e-9);
    if (faces == 1 && (sn.row(i) - r.normals.row(i)).norm() > 1e-12) ++changed_far;
    if (faces < 2) continue;
    ++near_edges;
    off_before += best_before > 5 ? 1 : 0;
    off_after += best_after > 5 ? 1 : 0;
  }
  std::cout << near_edges << " points within 3 mu of an edge; normals over 5 degrees off every face: " << off_before
            << " (Sec. 3.1), " << off_after << " (shading_normals)\n";
  EXPECT_GT(off_before, near_edges / 4);
  EXPECT_LT(off_after, near_edges / 50);
  // Points far from the edges keep their normals (bar a few in the side groups).
  EXPECT_LT(changed_far, static_cast<std::size_t>(sn.rows() / 20));
  // In the picture: no light band along the edges, about 2 mu off them.
  RenderOptions o;
  o.spacing = r.mean_density;
  const Image img = render_points(s.cloud.points, sn, feature_lines(s.cloud, r), o);
  const Camera cam = frame_camera(s.cloud.points, o);
  const double off = 2 * r.mean_density;
  int checked = 0, flat = 0;
  for (double t = -0.8; t <= 0.8; t += 0.05)
    for (const Eigen::Vector3d& q :
         {Eigen::Vector3d(1 - off, -1, t), Eigen::Vector3d(1, -1 + off, t), Eigen::Vector3d(t, -1, 1 - off),
          Eigen::Vector3d(t, -1 + off, 1), Eigen::Vector3d(1 - off, t, 1), Eigen::Vector3d(1, t, 1 - off)}) {
      const Eigen::Vector2d px = cam.project(q);
      const Rgb c = img.at(static_cast<int>(px.x()), static_cast<int>(px.y()));
      ++checked;
      flat += std::abs(c.r - iso_face_grey()) <= 8 ? 1 : 0;
    }
  EXPECT_GE(flat, 0.95 * checked) << flat << " of " << checked;
}

TEST(Render, SpacingIsEstimatedWhenNotGiven) {
  const testing::Shape s = testing::sample_cube_surface(20000, 4);
  const FeatureResult r = extract_features(s.cloud);
  const FeatureLines lines = feature_lines(s.cloud, r);
  const Image img = render_points(s.cloud.points, r.normals, lines);
  expect_cube_picture(img, frame_camera(s.cloud.points), iso_face_grey(), 6);
}

// The 12 triangles of the cube [-1, 1]^3 (mixed orientations: shading is
// two-sided), its edges as lines and its corners as junctions.
struct CubeMesh {
  Points vertices;
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces;
  FeatureLines lines;
};

CubeMesh cube_mesh() {
  CubeMesh m;
  m.vertices.resize(8, 3);
  for (int c = 0; c < 8; ++c) m.vertices.row(c) << (c & 1 ? 1 : -1), (c & 2 ? 1 : -1), (c & 4 ? 1 : -1);
  m.faces.resize(12, 3);
  m.faces << 0, 1, 3, 0, 3, 2, 4, 5, 7, 4, 7, 6,  // z = -1, z = +1
      0, 1, 5, 0, 5, 4, 2, 3, 7, 2, 7, 6,         // y = -1, y = +1
      0, 2, 6, 0, 6, 4, 1, 3, 7, 1, 7, 5;         // x = -1, x = +1
  for (int a = 0; a < 8; ++a)
    for (int axis = 0; axis < 3; ++axis)
      if (!(a & (1 << axis))) {
        FeatureLines::Line l;
        l.vertices.resize(2, 3);
        l.vertices.row(0) = m.vertices.row(a);
        l.vertices.row(1) = m.vertices.row(a | (1 << axis));
        m.lines.lines.push_back(l);
      }
  m.lines.junctions = m.vertices;
  return m;
}

TEST(Render, IsoCubeMeshShowsVisibleEdgesOnly) {
  const CubeMesh m = cube_mesh();
  const Image img = render_mesh(m.vertices, m.faces, m.lines);
  const Camera cam = frame_camera(m.vertices);
  // The exact faces: every one at 1/sqrt(3) to the view, one grey level.
  expect_cube_picture(img, cam, iso_face_grey(), 0.5);
  EXPECT_TRUE(near(img, cam.project(Eigen::Vector3d(1, 1, 1)), 2, is_junction));
  // Without lines, no crease colour anywhere.
  const Image bare = render_mesh(m.vertices, m.faces, {});
  for (int y = 0; y < bare.height; ++y)
    for (int x = 0; x < bare.width; ++x) ASSERT_FALSE(is_crease(bare.at(x, y)) || is_junction(bare.at(x, y)));
}

TEST(Render, OtherViewsOfTheCubeMesh) {
  const CubeMesh m = cube_mesh();
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  // Front: the face y = -1 fills a square, lit fully; its 4 edges drawn,
  // nothing at its center.
  o.view = parse_view("front");
  const Camera cam = frame_camera(m.vertices, o);
  const Image img = render_mesh(m.vertices, m.faces, m.lines, o);
  const Eigen::Vector2d c = cam.project(Eigen::Vector3d(0, -1, 0));
  EXPECT_NEAR(c.x(), 200, 1e-9);
  EXPECT_NEAR(c.y(), 150, 1e-9);
  EXPECT_EQ(img.at(200, 150), RenderOptions{}.surface);
  EXPECT_FALSE(near(img, c, 30, is_crease));
  for (const Eigen::Vector3d& mid :
       {Eigen::Vector3d(0, -1, 1), Eigen::Vector3d(0, -1, -1), Eigen::Vector3d(1, -1, 0), Eigen::Vector3d(-1, -1, 0)})
    EXPECT_TRUE(near(img, cam.project(mid), 2, is_crease)) << mid.transpose();
  // z is up: the top edge is above the bottom one on screen.
  EXPECT_LT(cam.project(Eigen::Vector3d(0, -1, 1)).y(), cam.project(Eigen::Vector3d(0, -1, -1)).y());
  // Right: the camera on +x, screen right toward +y.
  o.view = parse_view("right");
  const Camera right = frame_camera(m.vertices, o);
  EXPECT_LT(right.project(Eigen::Vector3d(0, -1, 0)).x(), right.project(Eigen::Vector3d(0, 1, 0)).x());
  EXPECT_NEAR(right.depth(Eigen::Vector3d(1, 0, 0)), -1, 1e-12);
}

TEST(Render, OpenBoxBordersAreRed) {
  const testing::Shape s = testing::sample_open_box(20000, 5);
  const FeatureResult r = extract_features(s.cloud);
  const FeatureLines lines = feature_lines(s.cloud, r);
  RenderOptions o;
  o.spacing = r.mean_density;
  const Image img = render_points(s.cloud.points, shading_normals(s.cloud, r), lines, o);
  const Camera cam = frame_camera(s.cloud.points, o);
  // The rim (z = 1) is in view all round: its drawn loop is red along its
  // whole length (sampled at its own vertices: the recovered border wanders
  // up to a few mu from the true rim).
  std::size_t borders = 0;
  for (const FeatureLines::Line& l : lines.lines) {
    if (l.kind != FeatureKind::Border) continue;
    ++borders;
    int red = 0;
    for (Eigen::Index i = 0; i < l.vertices.rows(); ++i)
      red += near(img, cam.project(l.vertices.row(i)), 1, is_border) ? 1 : 0;
    EXPECT_GE(red, 0.95 * static_cast<double>(l.vertices.rows()));
  }
  EXPECT_EQ(borders, 1u);
  // The bottom edge at the front is visible and blue, not red.
  const Segment front{Eigen::Vector3d(1, -1, -1), Eigen::Vector3d(1, 1, -1)};
  EXPECT_GE(share_along(img, cam, front, 0.1, 0.9, 2, is_crease), 0.9);
  EXPECT_EQ(share_along(img, cam, front, 0.1, 0.9, 2, is_border), 0.0);
}

TEST(Render, DetectedLinesWithoutRecovery) {
  const testing::Shape s = testing::sample_cube_surface(20000, 6);
  ExtractOptions eo;
  eo.recover = false;
  const FeatureResult r = extract_features(s.cloud, eo);
  const FeatureLines lines = feature_lines(s.cloud, r);
  ASSERT_EQ(lines.lines.size(), r.strips.size());
  EXPECT_EQ(lines.junctions.rows(), 8);
  for (std::size_t k = 0; k < lines.lines.size(); ++k) {
    ASSERT_EQ(static_cast<std::size_t>(lines.lines[k].vertices.rows()), r.strips[k].vertices.size());
    EXPECT_EQ(lines.lines[k].vertices.row(0), s.cloud.points.row(r.strips[k].vertices[0]));
  }
  RenderOptions o;
  o.spacing = r.mean_density;
  // The detected points lie up to about 0.7 mu off the edges (README).
  const Camera cam = frame_camera(s.cloud.points, o);
  expect_cube_picture(render_points(s.cloud.points, r.normals, lines, o), cam, iso_face_grey(), 6,
                      static_cast<int>(std::ceil(r.mean_density * cam.scale)) + 2);
}

TEST(Render, ParseView) {
  auto same = [](const View& v, double az, double el) {
    EXPECT_DOUBLE_EQ(v.azimuth_deg, az);
    EXPECT_DOUBLE_EQ(v.elevation_deg, el);
  };
  same(parse_view("front"), 0, 0);
  same(parse_view("back"), 180, 0);
  same(parse_view("right"), 90, 0);
  same(parse_view("left"), 270, 0);
  same(parse_view("top"), 0, 90);
  same(parse_view("bottom"), 0, -90);
  same(parse_view("ISO"), 45, std::atan(1 / std::sqrt(2.0)) * 180 / 3.14159265358979323846);
  same(parse_view("30/20"), 30, 20);
  same(parse_view("-45,10.5"), -45, 10.5);
  same(parse_view(" 400 / -90 "), 400, -90);
  for (const char* bad : {"", "isometric", "30", "30/", "/20", "30/20/10", "30,20,", "a/b", "0/95", "0/-90.5", "nan/0",
                          "30/inf", "30x20"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(parse_view(bad), std::invalid_argument);
  }
  try {
    parse_view("sideways");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'sideways'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("AZ/EL"), std::string::npos);
  }
  // The iso camera looks from (1, -1, 1).
  const Camera cam = frame_camera(Points::Zero(1, 3));
  EXPECT_LT((cam.toward - Eigen::Vector3d(1, -1, 1).normalized()).norm(), 1e-9);
  RenderOptions o;
  o.view = parse_view("top");
  const Camera top = frame_camera(Points::Zero(1, 3), o);
  EXPECT_LT((top.toward - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_LT((top.up - Eigen::Vector3d::UnitY()).norm(), 1e-9);
}

TEST(Render, BadArgumentsThrow) {
  const CubeMesh m = cube_mesh();
  RenderOptions o;
  o.width = 0;
  EXPECT_THROW(render_mesh(m.vertices, m.faces, m.lines, o), std::invalid_argument);
  o = RenderOptions{};
  o.supersample = 5;
  EXPECT_THROW(render_mesh(m.vertices, m.faces, m.lines, o), std::invalid_argument);
  o = RenderOptions{};
  o.view.elevation_deg = 91;
  EXPECT_THROW(frame_camera(m.vertices, o), std::invalid_argument);
  EXPECT_THROW(render_points(m.vertices, Points::Zero(3, 3), {}), std::invalid_argument);
  auto faces = m.faces;
  faces(0, 0) = 8;
  EXPECT_THROW(render_mesh(m.vertices, faces, {}), std::invalid_argument);
  Points bad = m.vertices;
  bad(2, 1) = std::nan("");
  EXPECT_THROW(render_points(bad, {}, {}), std::invalid_argument);
  Points bad_normals = Points::Zero(8, 3);
  bad_normals(1, 0) = std::nan("");
  EXPECT_THROW(render_points(m.vertices, bad_normals, {}), std::invalid_argument);
  FeatureLines bad_lines = m.lines;
  bad_lines.lines[3].vertices(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(render_mesh(m.vertices, m.faces, bad_lines), std::invalid_argument);
  // Nothing to draw is fine: the background only.
  const Image empty = render_points(Points(0, 3), Points(0, 3), {});
  for (std::size_t i = 0; i < empty.rgb.size(); ++i) ASSERT_EQ(empty.rgb[i], 255);
}

// The pixels of a PNG file, read back with libpng.
Image read_png_file(const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) throw std::runtime_error(png.message);
  png.format = PNG_FORMAT_RGB;
  Image img;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr)) throw std::runtime_error(png.message);
  return img;
}

// A new unique folder (mkdtemp), removed when the test program ends.
fs::path fresh_dir(const std::string& name) {
  static std::vector<std::unique_ptr<testing::TempDir>> dirs;
  dirs.push_back(std::make_unique<testing::TempDir>("featline_test_render_" + name + "_"));
  return dirs.back()->path();
}

TEST(Render, PngRoundTrip) {
  Image img;
  img.width = 37;
  img.height = 23;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) img.rgb.push_back(static_cast<std::uint8_t>((x * 7 + y * 13 + c * 101) % 256));
  const fs::path dir = fresh_dir("png");
  const std::string path = (dir / "a.png").string();
  write_png(path, img);
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const Image back = read_png_file(path);
  EXPECT_EQ(back.width, img.width);
  EXPECT_EQ(back.height, img.height);
  EXPECT_EQ(back.rgb, img.rgb);
  // A rendered picture too.
  const CubeMesh m = cube_mesh();
  RenderOptions o;
  o.width = 160;
  o.height = 120;
  const Image pic = render_mesh(m.vertices, m.faces, m.lines, o);
  write_png(path, pic);
  EXPECT_EQ(read_png_file(path).rgb, pic.rgb);
  fs::remove_all(dir);
}

TEST(Render, FailedPngWriteThrowsAndLeavesNothing) {
  Image img;
  img.width = 4;
  img.height = 3;
  img.rgb.assign(36, 128);
  const fs::path dir = fresh_dir("fail");
  const std::string missing = (dir / "no_such_dir" / "a.png").string();
  try {
    write_png(missing, img);
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing + ": cannot write", 0), 0u) << e.what();
  }
  // The target is a directory: the temporary file goes again.
  fs::create_directories(dir / "sub.png");
  EXPECT_THROW(write_png((dir / "sub.png").string(), img), IoError);
  std::size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "sub.png");
  }
  EXPECT_EQ(entries, 1u);
  // An existing picture survives a failed write of a bad image.
  write_png((dir / "keep.png").string(), img);
  const Image keep = read_png_file((dir / "keep.png").string());
  Image bad = img;
  bad.rgb.pop_back();
  EXPECT_THROW(write_png((dir / "keep.png").string(), bad), std::invalid_argument);
  EXPECT_EQ(read_png_file((dir / "keep.png").string()).rgb, keep.rgb);
  fs::remove_all(dir);
}

TEST(Render, SameBytesForAnyThreadCount) {
  const testing::Shape s = testing::sample_cube_surface(20000, 7, 0.1);
  const FeatureResult r = extract_features(s.cloud);
  const FeatureLines lines = feature_lines(s.cloud, r);
  const CubeMesh m = cube_mesh();
  const int before = omp_get_max_threads();
  std::vector<std::vector<std::uint8_t>> points, meshes;
  for (const int t : {1, 2, 3}) {
    omp_set_num_threads(t);
    points.push_back(render_points(s.cloud.points, r.normals, lines).rgb);  // spacing estimated too
    meshes.push_back(render_mesh(m.vertices, m.faces, m.lines).rgb);
  }
  omp_set_num_threads(before);
  RenderOptions o;
  o.threads = 2;
  points.push_back(render_points(s.cloud.points, r.normals, lines, o).rgb);
  for (std::size_t k = 1; k < points.size(); ++k) {
    EXPECT_TRUE(points[k] == points[0]) << k;
    if (k < meshes.size()) {
      EXPECT_TRUE(meshes[k] == meshes[0]) << k;
    }
  }
}

}  // namespace
}  // namespace featline
