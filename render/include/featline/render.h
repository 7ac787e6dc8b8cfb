#pragma once
/// @file render.h
/// Pictures of a cloud or a mesh with its feature lines (paper Sec. 5.3), in
/// the manner of its Figure 1: the surface shaded in light grey (points as
/// splats, or the triangles), crease lines in dark blue, border lines in
/// red, junctions as dots. A software renderer: orthographic camera, depth buffer, no
/// display and no GPU. The pictures do not depend on the thread count.
/// Nothing here prints; only write_png touches a file.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"

namespace featline {

/// An 8-bit RGB colour.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb& x, const Rgb& y) { return x.r == y.r && x.g == y.g && x.b == y.b; }
};

/// An 8-bit RGB picture.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3 * width * height bytes, row-major, top row first

  /// The colour at column x, row y (0 <= x < width, 0 <= y < height; unchecked).
  Rgb at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

/// Direction the camera looks from, z up. Azimuth turns about +z from the
/// front (camera on -y) toward the right (camera on +x); elevation lifts the
/// camera toward +z. Screen right is (cos az, sin az, 0).
struct View {
  double azimuth_deg = 45.0;                  ///< degrees; 0 front, 90 right, 180 back, 270 left
  double elevation_deg = 35.264389682754654;  ///< degrees in [-90, 90]; 90 top; default atan(1/sqrt 2): iso
};

/// Parses a view: front, back, left, right, top, bottom, iso (from +x, -y,
/// +z), or "AZ/EL" or "AZ,EL" in degrees (e.g. "30/20", "-45,10"; elevation
/// within [-90, 90]).
/// @throws std::invalid_argument naming the accepted forms otherwise.
View parse_view(const std::string& text);

/// Options of render_points and render_mesh.
struct RenderOptions {
  View view;                     ///< camera direction (default iso)
  int width = 1024;              ///< pixels, 1 .. 16384
  int height = 768;              ///< pixels, 1 .. 16384
  double margin = 0.05;          ///< free border on each side, share of the shorter side, [0, 0.45]
  int supersample = 2;           ///< rendered at this many samples per pixel and axis, then averaged (1 .. 4)
  double spacing = 0.0;          ///< sample spacing mu (Sec. 2.2), length units; 0: render_points estimates it
                                 ///< (kNN on a sample), render_mesh goes without
  double splat_radius = 1.25;    ///< radius of a point's splat, in units of spacing
  double line_width = 2.0;       ///< feature lines, pixels
  double junction_radius = 4.0;  ///< junction dots, pixels (0: none)
  /// Lines and dots stay visible up to this far behind the surface, in units
  /// of spacing (about 1.5 splat radii: splats poke out of a concave crease),
  /// plus two pixels' worth for the slope of the surface.
  double depth_bias = 1.5;
  double smooth_angle = 30;  ///< render_mesh: normals averaged over faces within this angle, degrees; 0: flat
  double ambient = 0.3;      ///< shade = ambient + (1 - ambient) |n . v| (Lambert, headlight), [0, 1]
  Rgb background{255, 255, 255};
  Rgb surface{228, 228, 228};  ///< fully lit surface (light grey)
  Rgb crease{20, 40, 150};     ///< dark blue
  Rgb border{215, 25, 25};     ///< red
  Rgb junction{255, 176, 0};   ///< orange dot ...
  Rgb outline{35, 35, 35};     ///< ... with a dark ring
  int threads = 0;             ///< 0: OpenMP's default; the picture does not depend on it
  /// @throws std::invalid_argument (FEATLINE_CHECK) for a value out of range.
  void validate() const;
};

/// Feature lines to draw, in world coordinates.
struct FeatureLines {
  /// One polyline.
  struct Line {
    Points vertices;                         ///< M x 3, in order along the line
    bool closed = false;                     ///< the last vertex joins the first
    FeatureKind kind = FeatureKind::Crease;  ///< crease (dark blue) or border (red)
  };
  std::vector<Line> lines;
  Points junctions;  ///< J x 3: corner dots
};

/// The lines of a feature result: every strip's recovered polyline
/// (result.recovery.lines, Sec. 4) when result.recovered, else its points in
/// cloud.points; kind and closed flag from result.strips; junctions at the
/// recovered corners (result.recovery.corners), else at the points labelled
/// kLabelJunction (in id order).
/// @throws std::invalid_argument when result does not belong to cloud.
FeatureLines feature_lines(const PointCloud& cloud, const FeatureResult& result);

/// Normals for shading a cloud with features: result.normals, except at
/// the points the recovery assigned to a side of a crease or a sector of a
/// junction (result.recovery.side >= 0, Sec. 4.1, 4.2), which get the normal
/// of the plane through their nearest points of the same side (k = 16 among
/// the points with a side and the crease points, at least 5 of them on its
/// side); a crease or junction point without a side, or a point with too
/// few neighbors on its side, takes the new normal of its nearest neighbor
/// that got one. The normals of Sec. 3.1 average over the faces on both
/// sides of a crease, which shows as a light or dark band along every
/// crease; these keep the faces flat up to the line. Signs follow
/// result.normals. Without a recovery, result.normals.
/// @return N x 3 unit normals; the result does not depend on `threads`.
/// @throws std::invalid_argument when result does not belong to cloud.
Points shading_normals(const PointCloud& cloud, const FeatureResult& result, int threads = 0);

/// The orthographic camera of a picture.
struct Camera {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    ///< of the bounding sphere
  Eigen::Vector3d right = Eigen::Vector3d::UnitX();    ///< screen x
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();       ///< screen -y
  Eigen::Vector3d toward = -Eigen::Vector3d::UnitY();  ///< from the scene to the camera
  double scale = 1.0;                                  ///< pixels per length unit
  int width = 0, height = 0;

  /// Pixel coordinates of p: x to the right, y down; pixel (i, j) covers
  /// [i, i + 1) x [j, j + 1).
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = p - center;
    return {0.5 * width + scale * q.dot(right), 0.5 * height - scale * q.dot(up)};
  }
  /// Distance of p behind the center along the view: smaller is nearer.
  double depth(const Eigen::Vector3d& p) const { return -(p - center).dot(toward); }
};

/// The camera that frames `geometry` (the points, or the mesh vertices):
/// the bounding sphere (center: the middle of the bounding box) fills the
/// shorter side of the picture less the margins. Every view of the same
/// geometry has the same scale.
/// @throws std::invalid_argument for invalid options or non-finite points.
Camera frame_camera(const Points& geometry, const RenderOptions& opt = {});

/// Draws a point cloud as shaded splats, then the lines and junctions. A
/// splat is the disc of radius opt.splat_radius * spacing on the point's
/// tangent plane, seen as an ellipse (depth slope clamped at 4), so that the
/// nearer face wins where two overlap. A disc within its radius of a line is
/// clipped at the line's projection (it would show beyond a convex crease
/// and stick out of a silhouette), and one within 0.35 radii is left out;
/// pinholes between the discs are filled from their neighbors. Lines and
/// dots are hidden where the surface about them is nearer by more than the
/// depth bias.
/// @param[in] points  N x 3
/// @param[in] normals N x 3 (either sign: shading is two-sided), or 0 x 3
///                    for flat grey discs
/// @param[in] lines   what to draw over the surface (may be empty)
/// @throws std::invalid_argument for invalid options, mismatched sizes or
/// non-finite points.
Image render_points(const Points& points, const Points& normals, const FeatureLines& lines,
                    const RenderOptions& opt = {});

/// Draws a triangle mesh, shaded two-sided (normals averaged over the faces
/// at a vertex within opt.smooth_angle of each other), then the lines and
/// junctions. Degenerate triangles are skipped.
/// @param[in] vertices V x 3
/// @param[in] faces    F x 3 vertex ids in [0, V)
/// @throws std::invalid_argument for invalid options, bad ids or non-finite
/// vertices.
Image render_mesh(const Points& vertices, const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces,
                  const FeatureLines& lines, const RenderOptions& opt = {});

/// Writes an image as an 8-bit RGB PNG (libpng), atomically
/// (write_file_atomically). The bytes depend on the pixels only.
/// @throws IoError `path: cannot write: ...` when encoding or writing fails
/// (nothing is left behind); std::invalid_argument for an empty or
/// inconsistent image.
void write_png(const std::string& path, const Image& image);

}  // namespace featline
