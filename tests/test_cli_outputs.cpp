// The featline command's JSON and mesh outputs read back and checked by
// value: the command runs on a generated cube cloud (std::system), its
// REPORT.json and SPLINES.json are parsed, its mesh in every format is read
// back and compared with the others.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "featline/io.h"
#include "metrics.h"
#include "shapes.h"

namespace {

using featline::TriangleMesh;
using featline::testing::Segment;
using featline::testing::Shape;
using nlohmann::json;

// A unique temporary folder, removed with the fixture.
class CliOutputs : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string templ = (std::filesystem::temp_directory_path() / "featline_cli_XXXXXX").string();
    ASSERT_NE(mkdtemp(templ.data()), nullptr);
    dir_ = templ;
    // A closed cube (12 creases, 8 corners): 20000 points, no noise.
    shape_ = featline::testing::sample_cube_surface(20000, 11);
    std::ofstream out(path("cube.xyz"));
    out << std::setprecision(17);
    for (Eigen::Index i = 0; i < shape_.cloud.points.rows(); ++i)
      out << shape_.cloud.points(i, 0) << ' ' << shape_.cloud.points(i, 1) << ' ' << shape_.cloud.points(i, 2) << '\n';
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Runs `featline ARGS` (quiet, one thread) and returns its exit code.
  // $FEATLINE_EXE, when set, replaces the built command (to check that the
  // test catches a broken one).
  int featline(const std::string& args) const {
    const char* exe = std::getenv("FEATLINE_EXE");
    const std::string cmd = std::string("'") + (exe != nullptr ? exe : FEATLINE_EXE) + "' " + args + " -q --threads 1 2>'" + path("err") + "'";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  static json read_json(const std::string& file) {
    std::ifstream in(file);
    EXPECT_TRUE(in.good()) << file;
    return json::parse(in);  // throws (fails the test) when the file is no JSON
  }

  double crease_distance(const Eigen::Vector3d& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : shape_.creases) best = std::min(best, featline::testing::point_segment_distance(p, s));
    return best;
  }

  std::filesystem::path dir_;
  Shape shape_;
};

TEST_F(CliOutputs, ReportAndSplinesHoldTheCubesFeatures) {
  ASSERT_EQ(featline("extract '" + path("cube.xyz") + "' -o '" + path("l.ply") + "' --report '" + path("r.json") +
                     "' --splines '" + path("s.json") + "'"),
            0);
  const json r = read_json(path("r.json"));
  EXPECT_EQ(r.at("status"), "ok");
  EXPECT_EQ(r.at("input"), path("cube.xyz"));
  const json& c = r.at("counts");
  EXPECT_EQ(c.at("points").get<long>(), 20000);
  EXPECT_EQ(c.at("dropped_invalid").get<long>(), 0);
  EXPECT_EQ(c.at("border_points").get<long>(), 0);  // closed surface
  EXPECT_EQ(c.at("junctions").get<long>(), 8);      // the cube's corners
  EXPECT_EQ(c.at("crease_strips").get<long>(), 12);  // its edges, cut at the corners
  // Crease points lie in a band a few points wide along the 12 edges of
  // length 2: more than one per spacing, far fewer than a quarter of all.
  const long crease = c.at("crease_points").get<long>();
  EXPECT_GT(crease, 12 * 2 / shape_.spacing);
  EXPECT_LT(crease, 20000 / 4);
  EXPECT_GT(c.at("graph_edges").get<long>(), 20000);
  EXPECT_GT(r.at("mean_density").get<double>(), 0.0);
  EXPECT_EQ(r.at("options").at("graph"), "knn");
  EXPECT_TRUE(r.at("options").at("recover").get<bool>());
  EXPECT_GE(r.at("parameters").at("rings").get<int>(), 1);
  EXPECT_GE(r.at("noise").at("estimate").get<double>(), 0.0);
  const json& rec = r.at("recovery");
  EXPECT_EQ(rec.at("corners").get<long>(), 8);
  EXPECT_GT(rec.at("wedges").get<long>(), 0);
  EXPECT_LT(rec.at("wedges_failed").get<long>(), rec.at("wedges").get<long>() / 4);
  // The final guard's counts (recover/guard.cpp) are reported.
  ASSERT_TRUE(rec.contains("rejected"));
  EXPECT_LE(rec.at("corners_rejected").get<long>(), rec.at("corners").get<long>());
  EXPECT_LT(rec.at("spline_rms").get<double>(), 0.5 * shape_.spacing);

  const json s = read_json(path("s.json"));
  EXPECT_EQ(s.at("format"), "featline splines 1");
  const json& splines = s.at("splines");
  ASSERT_EQ(splines.size(), rec.at("splines").get<std::size_t>());
  ASSERT_EQ(splines.size(), 12u);
  const double mu = r.at("mean_density").get<double>();
  double worst = 0.0, sum2 = 0.0;
  std::size_t count = 0;
  for (const json& sp : splines) {
    EXPECT_EQ(sp.at("kind"), "crease");
    EXPECT_FALSE(sp.at("closed").get<bool>());
    const int degree = sp.at("degree").get<int>();
    EXPECT_GE(degree, 1);
    const json& control = sp.at("control");
    ASSERT_GE(control.size(), static_cast<std::size_t>(degree + 1));
    EXPECT_LT(sp.at("t_begin").get<double>(), sp.at("t_end").get<double>());
    const json& knots = sp.at("knots");
    for (std::size_t k = 1; k < knots.size(); ++k) EXPECT_LE(knots[k - 1].get<double>(), knots[k].get<double>());
    for (const json& p : control) {
      ASSERT_EQ(p.size(), 3u);
      const Eigen::Vector3d q(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      const double d = crease_distance(q);
      worst = std::max(worst, d);
      sum2 += d * d;
      ++count;
    }
  }
  // The splines smooth the detected crease points (Sec. 4), which lie in a
  // band about the edge: their control points stay within that band
  // (seeds 1-8 and 11: RMS 0.55-0.63 mu, farthest 1.5-2.3 mu).
  const double rms = std::sqrt(sum2 / static_cast<double>(count));
  std::cout << "spline control points: RMS distance " << rms / mu << " mu, farthest " << worst / mu
            << " mu from a true edge\n";
  EXPECT_LT(rms, 0.8 * mu);
  EXPECT_LT(worst, 3.0 * mu);
}

// The same mesh written as PLY, OFF, OBJ and STL reads back the same.
TEST_F(CliOutputs, MeshReadsBackTheSameInEveryFormat) {
  ASSERT_EQ(featline("mesh '" + path("cube.xyz") + "' -o '" + path("m.ply") + "' --report '" + path("m.json") + "'"),
            0);
  for (const char* ext : {"off", "obj", "stl"})
    ASSERT_EQ(featline("mesh '" + path("cube.xyz") + "' -o '" + path(std::string("m.") + ext) + "'"), 0) << ext;
  const json r = read_json(path("m.json"));
  const json& c = r.at("counts");
  EXPECT_TRUE(r.at("valid").get<bool>());
  EXPECT_EQ(c.at("points").get<long>(), 20000);
  EXPECT_EQ(c.at("dropped_triangles").get<long>(), 0);
  EXPECT_EQ(c.at("written_triangles").get<long>(), c.at("triangles").get<long>());
  EXPECT_EQ(c.at("crease_edges").get<long>() + c.at("border_edges").get<long>(), c.at("feature_edges").get<long>());
  EXPECT_EQ(r.at("check").at("euler").get<long>(), 2);  // a closed sphere

  const TriangleMesh ply = featline::read_triangle_mesh(path("m.ply"));
  const long vertices = c.at("vertices").get<long>() - c.at("unused_vertices").get<long>();
  EXPECT_EQ(ply.faces.rows(), c.at("triangles").get<long>());
  EXPECT_EQ(ply.vertices.rows(), vertices);
  // Every vertex on the cube's surface (within float rounding of |x| <= 1).
  for (Eigen::Index v = 0; v < ply.vertices.rows(); ++v)
    EXPECT_NEAR(ply.vertices.row(v).cwiseAbs().maxCoeff(), 1.0, 1e-5) << v;

  const double tol = 1e-5;  // float rounding of coordinates of size 1
  for (const char* ext : {"off", "obj"}) {
    const TriangleMesh m = featline::read_triangle_mesh(path(std::string("m.") + ext));
    ASSERT_EQ(m.vertices.rows(), ply.vertices.rows()) << ext;
    ASSERT_EQ(m.faces.rows(), ply.faces.rows()) << ext;
    EXPECT_EQ(m.faces, ply.faces) << ext;
    EXPECT_LE((m.vertices - ply.vertices).cwiseAbs().maxCoeff(), tol) << ext;
  }
  // STL stores each triangle's corners: compare them corner by corner.
  const TriangleMesh stl = featline::read_triangle_mesh(path("m.stl"));
  ASSERT_EQ(stl.faces.rows(), ply.faces.rows());
  double worst = 0.0;
  for (Eigen::Index f = 0; f < ply.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, (stl.vertices.row(stl.faces(f, k)) - ply.vertices.row(ply.faces(f, k))).norm());
  EXPECT_LE(worst, tol);
}

// `featline triangulate` writes the cloud's points as the mesh's vertices:
// every format reads back with them, in order, and with the same triangles.
TEST_F(CliOutputs, TriangulationReadsBackWithTheCloudsPoints) {
  for (const char* ext : {"ply", "off", "obj", "stl"})
    ASSERT_EQ(featline("triangulate '" + path("cube.xyz") + "' -o '" + path(std::string("t.") + ext) + "'"), 0) << ext;
  const TriangleMesh ply = featline::read_triangle_mesh(path("t.ply"));
  const featline::Points& cloud = shape_.cloud.points;
  ASSERT_EQ(ply.vertices.rows(), cloud.rows());
  ASSERT_GT(ply.faces.rows(), cloud.rows());  // a closed surface: about 2 triangles per point
  const double tol = 1e-6;  // float rounding of coordinates of size 1
  EXPECT_LE((ply.vertices - cloud).cwiseAbs().maxCoeff(), tol);
  for (const char* ext : {"off", "obj"}) {
    const TriangleMesh m = featline::read_triangle_mesh(path(std::string("t.") + ext));
    ASSERT_EQ(m.vertices.rows(), cloud.rows()) << ext;
    EXPECT_EQ(m.faces, ply.faces) << ext;
    EXPECT_LE((m.vertices - cloud).cwiseAbs().maxCoeff(), tol) << ext;
  }
  const TriangleMesh stl = featline::read_triangle_mesh(path("t.stl"));
  ASSERT_EQ(stl.faces.rows(), ply.faces.rows());
  double worst = 0.0;
  for (Eigen::Index f = 0; f < ply.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, (stl.vertices.row(stl.faces(f, k)) - cloud.row(ply.faces(f, k))).norm());
  EXPECT_LE(worst, tol);
}

}  // namespace
