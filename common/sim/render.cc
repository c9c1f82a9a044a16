// A small software rasteriser for the scene: convex polygons, discs and thick
// polylines, sampled at pixel centres.
#include "sim/render.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rockex::sim {
namespace {

constexpr double kMarginX_m = 0.06;
constexpr double kMarginBelow_m = 0.06;
constexpr double kMarginAbove_m = 0.12;

struct View {
  double x0, z1, scale;  // world left edge, world top edge, pixels per metre
  int width, height;

  Point2 ToPixel(const Point2& p) const { return {(p[0] - x0) * scale, (z1 - p[1]) * scale}; }
  Point2 ToWorld(double col, double row) const { return {x0 + col / scale, z1 - row / scale}; }
};

View MakeView(const PitConfig& pit, int width_px) {
  if (width_px < 100 || width_px > 8000) throw std::invalid_argument("Render: width_px must be in [100, 8000]");
  View v;
  v.x0 = -kMarginX_m;
  v.z1 = pit.wall_height_m + kMarginAbove_m;
  const double w_m = pit.length_m + 2 * kMarginX_m;
  const double h_m = pit.wall_height_m + kMarginAbove_m + kMarginBelow_m;
  v.scale = width_px / w_m;
  v.width = width_px;
  v.height = std::max(1, static_cast<int>(std::lround(h_m * v.scale)));
  return v;
}

class Canvas {
 public:
  explicit Canvas(const View& view) : view_(view) {
    image_.width = view.width;
    image_.height = view.height;
    image_.rgb.resize(static_cast<std::size_t>(view.width) * view.height * 3);
    for (std::size_t i = 0; i < image_.rgb.size(); i += 3) {
      std::copy(kBackgroundRgb, kBackgroundRgb + 3, image_.rgb.begin() + static_cast<std::ptrdiff_t>(i));
    }
  }

  void Put(int col, int row, const std::uint8_t rgb[3]) {
    if (col < 0 || row < 0 || col >= image_.width || row >= image_.height) return;
    std::uint8_t* p = &image_.rgb[(static_cast<std::size_t>(row) * image_.width + col) * 3];
    p[0] = rgb[0];
    p[1] = rgb[1];
    p[2] = rgb[2];
  }

  // Convex polygon in world coordinates.
  void FillPolygon(const Polygon2& poly, const std::uint8_t rgb[3]) {
    if (poly.size() < 3) return;
    double c0 = 1e18, c1 = -1e18, r0 = 1e18, r1 = -1e18;
    for (const Point2& p : poly) {
      const Point2 q = view_.ToPixel(p);
      c0 = std::min(c0, q[0]);
      c1 = std::max(c1, q[0]);
      r0 = std::min(r0, q[1]);
      r1 = std::max(r1, q[1]);
    }
    for (int row = std::max(0, static_cast<int>(r0) - 1); row <= std::min(image_.height - 1, static_cast<int>(r1) + 1); ++row) {
      for (int col = std::max(0, static_cast<int>(c0) - 1); col <= std::min(image_.width - 1, static_cast<int>(c1) + 1); ++col) {
        if (InsideConvex(poly, view_.ToWorld(col + 0.5, row + 0.5))) Put(col, row, rgb);
      }
    }
  }

  // Disc with centre in world metres and radius in pixels (at least half a pixel).
  void FillDiscPx(const Point2& centre_px, double radius_px, const std::uint8_t rgb[3]) {
    radius_px = std::max(radius_px, 0.5);
    const int r0 = static_cast<int>(std::floor(centre_px[1] - radius_px)), r1 = static_cast<int>(std::ceil(centre_px[1] + radius_px));
    const int c0 = static_cast<int>(std::floor(centre_px[0] - radius_px)), c1 = static_cast<int>(std::ceil(centre_px[0] + radius_px));
    for (int row = r0; row <= r1; ++row) {
      for (int col = c0; col <= c1; ++col) {
        const double dx = col + 0.5 - centre_px[0], dy = row + 0.5 - centre_px[1];
        if (dx * dx + dy * dy <= radius_px * radius_px) Put(col, row, rgb);
      }
    }
  }

  void Polyline(const std::vector<Point2>& pts, double width_px, const std::uint8_t rgb[3], bool closed = false) {
    const std::size_t n = pts.size();
    if (n == 0) return;
    const std::size_t segments = closed ? n : n - 1;
    if (segments == 0) FillDiscPx(view_.ToPixel(pts[0]), width_px, rgb);
    for (std::size_t i = 0; i < segments; ++i) {
      const Point2 a = view_.ToPixel(pts[i]), b = view_.ToPixel(pts[(i + 1) % n]);
      const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
      const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.5)));
      for (int k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) / steps;
        FillDiscPx({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])}, 0.5 * width_px, rgb);
      }
    }
  }

  const View& view() const { return view_; }
  Image Take() { return std::move(image_); }

 private:
  View view_;
  Image image_;
};

}  // namespace

std::array<double, 2> WorldToPixel(const PitConfig& pit, const RenderOptions& options, const Point2& p) {
  return MakeView(pit, options.width_px).ToPixel(p);
}

Image Render(const World& world, const RenderOptions& options) {
  const WorldConfig& config = world.Config();
  const View view = MakeView(config.pit, options.width_px);
  if (world.RockPolygon().empty()) throw std::logic_error("Render: world has not been Reset");
  Canvas canvas(view);

  constexpr std::uint8_t kWall[3] = {110, 100, 90};
  constexpr std::uint8_t kGrainA[3] = {196, 160, 110};
  constexpr std::uint8_t kGrainB[3] = {176, 140, 92};
  constexpr std::uint8_t kInterior[3] = {150, 170, 200};
  constexpr std::uint8_t kCapture[3] = {220, 30, 30};
  constexpr std::uint8_t kRockPath[3] = {240, 130, 20};
  constexpr std::uint8_t kBucketPath[3] = {30, 110, 230};

  const double L = config.pit.length_m, H = config.pit.wall_height_m, t = 0.05;
  canvas.FillPolygon({{-t, -t}, {L + t, -t}, {L + t, 0.0}, {-t, 0.0}}, kWall);
  canvas.FillPolygon({{-t, 0.0}, {0.0, 0.0}, {0.0, H}, {-t, H}}, kWall);
  canvas.FillPolygon({{L, 0.0}, {L + t, 0.0}, {L + t, H}, {L, H}}, kWall);

  std::size_t i = 0;
  for (const GrainView& g : world.Grains()) {
    canvas.FillDiscPx(view.ToPixel({g.x_m, g.z_m}), g.radius_m * view.scale, (i++ % 3 == 0) ? kGrainB : kGrainA);
  }
  canvas.FillPolygon(world.RockPolygon(), kRockRgb);
  for (const Polygon2& plate : world.BucketPlates()) canvas.FillPolygon(plate, kBucketRgb);
  if (options.draw_interior) canvas.Polyline(world.BucketInterior(), 1.0, kInterior, true);
  canvas.Polyline(options.rock_trajectory_m, 2.0, kRockPath);
  canvas.Polyline(options.bucket_trajectory_m, 2.0, kBucketPath);
  if (options.draw_capture_point) {
    const GroundTruthState s = world.State();
    canvas.FillDiscPx(view.ToPixel({s.bucket.x_m, s.bucket.z_m}), 3.0, kCapture);
  }
  return canvas.Take();
}

void RenderPng(const World& world, const RenderOptions& options, const std::string& path) {
  WritePng(Render(world, options), path);
}

}  // namespace rockex::sim
