// Draws the simulated scene (pit, grains, rock, bucket, optional trajectory
// polylines) into an RGB image or a PNG file, so a person sees what the
// simulator does.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/pose2.h"
#include "sim/world.h"

namespace rockex::sim {

struct RenderOptions {
  int width_px = 1200;                    // 100 <= width_px <= 8000; height follows the view's aspect
  std::vector<Point2> rock_trajectory_m;  // polyline (world, m), drawn orange
  std::vector<Point2> bucket_trajectory_m;  // polyline (world, m), drawn blue
  bool draw_interior = true;              // the bucket interior outline (rock_in_bucket test)
  bool draw_capture_point = true;         // bucket_ref, a red dot
};

// 8-bit RGB, row-major from the top row, 3 bytes per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

// Colours used (tests look for them).
inline constexpr std::uint8_t kRockRgb[3] = {80, 80, 92};
inline constexpr std::uint8_t kBucketRgb[3] = {52, 86, 140};
inline constexpr std::uint8_t kBackgroundRgb[3] = {236, 241, 246};

// The view is the pit plus 0.06 m on each side and 0.12 m above the walls;
// world (x, z) maps to pixel column (x - x0) * s and row (z1 - z) * s with
// s = width_px / view width. Throws std::invalid_argument for width_px out
// of range, std::logic_error if the world has not been Reset.
Image Render(const World& world, const RenderOptions& options);

// Pixel (column, row) of world point p in an image rendered with `options`
// from a world with `pit` (for overlays and tests).
std::array<double, 2> WorldToPixel(const PitConfig& pit, const RenderOptions& options, const Point2& p);

// Render, then write a PNG to `path`. Throws as Render, and
// std::runtime_error when the file cannot be written.
void RenderPng(const World& world, const RenderOptions& options, const std::string& path);

// Writes an Image as an 8-bit RGB PNG. Throws std::runtime_error on failure.
void WritePng(const Image& image, const std::string& path);

}  // namespace rockex::sim
