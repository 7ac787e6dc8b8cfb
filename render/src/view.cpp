// Views, options, the camera, and the lines of a feature result.

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "featline/render.h"

namespace featline {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// A whole finite number, or false.
bool parse_number(const std::string& text, double* value) {
  const std::string s = trim(text);
  if (s.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(*value);
}

}  // namespace

View parse_view(const std::string& text) {
  std::string name = trim(text);
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name == "front") return {0, 0};
  if (name == "back") return {180, 0};
  if (name == "right") return {90, 0};
  if (name == "left") return {270, 0};
  if (name == "top") return {0, 90};
  if (name == "bottom") return {0, -90};
  if (name == "iso") return View{};
  const std::size_t sep = name.find_first_of("/,");
  View v;
  if (sep != std::string::npos && name.find_first_of("/,", sep + 1) == std::string::npos &&
      parse_number(name.substr(0, sep), &v.azimuth_deg) && parse_number(name.substr(sep + 1), &v.elevation_deg)) {
    if (v.elevation_deg < -90 || v.elevation_deg > 90)
      throw std::invalid_argument("view '" + text + "': elevation must be within [-90, 90] degrees");
    return v;
  }
  throw std::invalid_argument(
      "unknown view '" + text +
      "' (expected front, back, left, right, top, bottom, iso or AZ/EL in degrees, e.g. 30/20)");
}

void RenderOptions::validate() const {
  FEATLINE_CHECK(std::isfinite(view.azimuth_deg) && std::isfinite(view.elevation_deg) && view.elevation_deg >= -90 &&
                     view.elevation_deg <= 90,
                 "RenderOptions: view elevation must be within [-90, 90] degrees");
  FEATLINE_CHECK(width >= 1 && width <= 16384 && height >= 1 && height <= 16384,
                 "RenderOptions: width and height must be within 1 .. 16384 pixels");
  FEATLINE_CHECK(margin >= 0 && margin <= 0.45, "RenderOptions: margin must be within [0, 0.45]");
  FEATLINE_CHECK(supersample >= 1 && supersample <= 4, "RenderOptions: supersample must be within 1 .. 4");
  FEATLINE_CHECK(std::isfinite(spacing) && spacing >= 0, "RenderOptions: spacing must be >= 0");
  FEATLINE_CHECK(std::isfinite(splat_radius) && splat_radius > 0, "RenderOptions: splat_radius must be > 0");
  FEATLINE_CHECK(std::isfinite(line_width) && line_width > 0 && line_width <= 64,
                 "RenderOptions: line_width must be within (0, 64] pixels");
  FEATLINE_CHECK(std::isfinite(junction_radius) && junction_radius >= 0 && junction_radius <= 64,
                 "RenderOptions: junction_radius must be within [0, 64] pixels");
  FEATLINE_CHECK(std::isfinite(depth_bias) && depth_bias >= 0, "RenderOptions: depth_bias must be >= 0");
  FEATLINE_CHECK(smooth_angle >= 0 && smooth_angle <= 180, "RenderOptions: smooth_angle must be within [0, 180]");
  FEATLINE_CHECK(ambient >= 0 && ambient <= 1, "RenderOptions: ambient must be within [0, 1]");
  FEATLINE_CHECK(threads >= 0, "RenderOptions: threads must be >= 0");
}

Camera frame_camera(const Points& geometry, const RenderOptions& opt) {
  opt.validate();
  FEATLINE_CHECK(geometry.allFinite(), "frame_camera: the points must be finite");
  Camera cam;
  cam.width = opt.width;
  cam.height = opt.height;
  const double az = opt.view.azimuth_deg * kPi / 180, el = opt.view.elevation_deg * kPi / 180;
  cam.toward = Eigen::Vector3d(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el));
  cam.right = Eigen::Vector3d(std::cos(az), std::sin(az), 0);
  cam.up = cam.toward.cross(cam.right).normalized();
  double radius = 0;
  if (geometry.rows() > 0) {
    cam.center = 0.5 * (geometry.colwise().minCoeff() + geometry.colwise().maxCoeff()).transpose();
    radius = std::sqrt((geometry.rowwise() - cam.center.transpose()).rowwise().squaredNorm().maxCoeff());
  }
  if (!(radius > 0)) radius = 1;
  cam.scale = std::min(opt.width, opt.height) * (1 - 2 * opt.margin) / (2 * radius);
  return cam;
}

FeatureLines feature_lines(const PointCloud& cloud, const FeatureResult& result) {
  const std::size_t n = cloud.size();
  FeatureLines out;
  const bool recovered = result.recovered && result.recovery.lines.size() == result.strips.size();
  for (std::size_t s = 0; s < result.strips.size(); ++s) {
    const Strip& strip = result.strips[s];
    FeatureLines::Line line;
    line.closed = strip.closed;
    line.kind = strip.kind;
    if (recovered) {
      line.vertices = result.recovery.lines[s];
    } else {
      line.vertices.resize(static_cast<Eigen::Index>(strip.vertices.size()), 3);
      for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
        const std::int32_t p = strip.vertices[i];
        FEATLINE_CHECK(p >= 0 && static_cast<std::size_t>(p) < n, "feature_lines: strip vertex out of range");
        line.vertices.row(static_cast<Eigen::Index>(i)) = cloud.points.row(p);
      }
    }
    out.lines.push_back(std::move(line));
  }
  if (result.recovered) {
    out.junctions.resize(static_cast<Eigen::Index>(result.recovery.corners.size()), 3);
    for (std::size_t j = 0; j < result.recovery.corners.size(); ++j)
      out.junctions.row(static_cast<Eigen::Index>(j)) = result.recovery.corners[j].transpose();
  } else {
    FEATLINE_CHECK(result.labels.size() == n, "feature_lines: result.labels must have one entry per point");
    std::vector<Eigen::Index> ids;
    for (std::size_t i = 0; i < n; ++i)
      if (result.labels[i] & kLabelJunction) ids.push_back(static_cast<Eigen::Index>(i));
    out.junctions.resize(static_cast<Eigen::Index>(ids.size()), 3);
    for (std::size_t j = 0; j < ids.size(); ++j)
      out.junctions.row(static_cast<Eigen::Index>(j)) = cloud.points.row(ids[j]);
  }
  return out;
}

}  // namespace featline
