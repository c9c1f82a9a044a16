// Renderer: image size from the view, rock and bucket drawn where they are,
// PNG written with its signature.
#include "sim/render.h"

#include <gtest/gtest.h>

#include <filesystem>

#include <unistd.h>
#include <fstream>

namespace rockex::sim {
namespace {

Scenario TestScenario() {
  Scenario s;
  s.rock_id = "train_small";
  s.rock_x_m = 0.40;
  return s;
}

bool PixelIs(const Image& im, const std::array<double, 2>& px, const std::uint8_t rgb[3]) {
  const int col = static_cast<int>(px[0]), row = static_cast<int>(px[1]);
  const std::uint8_t* p = &im.rgb[(static_cast<std::size_t>(row) * im.width + col) * 3];
  return p[0] == rgb[0] && p[1] == rgb[1] && p[2] == rgb[2];
}

TEST(Render, DrawsRockAndBucketWhereTheWorldHasThem) {
  World w(SmallTestConfig());
  w.Reset(TestScenario());
  RenderOptions o;
  o.width_px = 600;
  o.draw_capture_point = false;
  const Image im = Render(w, o);
  EXPECT_EQ(im.width, 600);
  // View: 0.6 + 2 x 0.06 m wide, 0.30 + 0.12 + 0.06 m high -> 400 px.
  EXPECT_EQ(im.height, 400);
  const GroundTruthState s = w.State();
  EXPECT_TRUE(PixelIs(im, WorldToPixel(w.Config().pit, o, {s.rock.x_m, s.rock.z_m}), kRockRgb));
  const Point2 plate_centre = PolygonCentroid(w.BucketPlates()[0]);
  EXPECT_TRUE(PixelIs(im, WorldToPixel(w.Config().pit, o, plate_centre), kBucketRgb));
  EXPECT_TRUE(PixelIs(im, {5.0, 5.0}, kBackgroundRgb));
}

TEST(Render, WritesAPngFile) {
  World w(SmallTestConfig());
  w.Reset(TestScenario());
  RenderOptions o;
  o.width_px = 300;
  o.rock_trajectory_m = {{0.3, 0.1}, {0.4, 0.12}};
  const auto path = std::filesystem::temp_directory_path() / ("rockex_render_" + std::to_string(::getpid()) + ".png");
  RenderPng(w, o, path.string());
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  std::filesystem::remove(path);
}

TEST(Render, BadInputThrows) {
  World w(SmallTestConfig());
  EXPECT_THROW(Render(w, RenderOptions{}), std::logic_error);
  w.Reset(TestScenario());
  RenderOptions o;
  o.width_px = 10;
  EXPECT_THROW(Render(w, o), std::invalid_argument);
  o.width_px = 200;
  EXPECT_THROW(RenderPng(w, o, "/nonexistent_dir/x.png"), std::runtime_error);
}

}  // namespace
}  // namespace rockex::sim
