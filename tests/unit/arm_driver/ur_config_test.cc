// The UR backend's config file, its checks against the driver, the frames
// between the bucket plane and the controller's base frame, and the program
// rendering.
#include "services/arm_driver/ur_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

#include "services/arm_driver/ur_rtde_backend.h"

namespace rockex::arm_driver {
namespace {

std::string Config(const std::string& replace_key = "", const std::string& replace_with = "") {
  std::string j = R"({
    "host": "10.0.0.2", "send_program": true, "program": "rockex_servo.script",
    "output_frequency_hz": 125, "register_offset": 24, "watchdog_cycles": 25,
    "lost_connection_s": 0.2, "reconnect_period_s": 1.0,
    "world_in_base": {"position_m": [0.8, -0.3, 0.1], "rotation_vector": [0, 0, 1.5707963267948966]},
    "tcp_offset": [0, 0, 0.3, 0, 0, 0], "tool_rotation_at_zero": [1.5707963267948966, 0, 0],
    "plane_tolerance_m": 0.01, "plane_tolerance_rad": 0.05,
    "workspace": {"x_m": [-0.5, 1.5], "z_m": [-0.5, 1.0], "theta_rad": [-1.5, 1.5]},
    "max_tcp_speed_mps": 0.5, "max_tcp_accel_mps2": 2.0
  })";
  if (!replace_key.empty()) {
    const std::size_t at = j.find("\"" + replace_key + "\"");
    const std::size_t colon = j.find(':', at);
    std::size_t end = colon + 1;
    int depth = 0;
    for (; end < j.size(); ++end) {
      const char c = j[end];
      if (c == '[' || c == '{') ++depth;
      if (c == ']' || c == '}') {
        if (depth == 0) break;
        --depth;
      }
      if (c == ',' && depth == 0) break;
    }
    j = j.substr(0, colon + 1) + " " + replace_with + j.substr(end);
  }
  return j;
}

TEST(UrConfig, ParsesAndResolvesTheProgramNextToTheFile) {
  const UrConfig c = ParseUrConfig(Config(), "/etc/rockex");
  EXPECT_EQ(c.host, "10.0.0.2");
  EXPECT_EQ(c.rtde_port, 30004);
  EXPECT_EQ(c.script_port, 30002);
  EXPECT_EQ(c.program_path, "/etc/rockex/rockex_servo.script");
  EXPECT_NEAR(c.base_from_world.translation().x(), 0.8, 1e-15);
  EXPECT_EQ(c.workspace.x_max_m, 1.5);
}

TEST(UrConfig, RefusesBadValuesNamingTheKey) {
  const std::pair<std::string, std::string> bad[] = {
      {"host", "\"\""},
      {"output_frequency_hz", "1000"},
      {"register_offset", "43"},
      {"watchdog_cycles", "1"},
      {"lost_connection_s", "0"},
      {"tcp_offset", "[0, 0, 3, 0, 0, 0]"},
      {"tcp_offset", "[0, 0, 0.3]"},
      {"workspace", R"({"x_m": [1, 0], "z_m": [0, 1], "theta_rad": [-1, 1]})"},
      {"send_program", "1"},
  };
  for (const auto& [key, value] : bad) {
    try {
      ParseUrConfig(Config(key, value));
      ADD_FAILURE() << key << " = " << value << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ParseUrConfig("{\"host\": \"a\", \"speed\": 1}"), std::invalid_argument);  // unknown key
  EXPECT_THROW(ParseUrConfig("not json"), std::invalid_argument);
}

TEST(UrConfig, TheDriverMustFitInsideTheArmsLimits) {
  const UrConfig ur = ParseUrConfig(Config());
  DriverConfig d;
  d.servo_dt_s = 0.008;
  d.workspace = Workspace{0.0, 1.0, 0.0, 0.8, -1.0, 1.0};
  d.limits.v_max_mps = 0.25;  // sqrt(2) * 0.25 = 0.354 <= 0.5
  d.limits.a_max_mps2 = 1.0;
  EXPECT_NO_THROW(CheckAgainstDriver(ur, d));
  DriverConfig fast = d;
  fast.limits.v_max_mps = 0.4;
  EXPECT_THROW(CheckAgainstDriver(ur, fast), std::invalid_argument);
  DriverConfig wide = d;
  wide.workspace.z_max_m = 1.2;
  EXPECT_THROW(CheckAgainstDriver(ur, wide), std::invalid_argument);
  DriverConfig rate = d;
  rate.servo_dt_s = 0.002;
  EXPECT_THROW(CheckAgainstDriver(ur, rate), std::invalid_argument);
}

TEST(UrFrames, WorkedExampleAndRoundTrip) {
  const UrConfig ur = ParseUrConfig(Config());
  const UrFrames f(ur);
  // world_in_base: turned 90 deg about base z, at (0.8, -0.3, 0.1): world x = base y.
  const auto b = f.ToBase(ArmPose{0.2, 0.4, 0.0});
  EXPECT_NEAR(b[0], 0.8, 1e-12);        // base x = 0.8 - world y (0)
  EXPECT_NEAR(b[1], -0.3 + 0.2, 1e-12); // base y = -0.3 + world x
  EXPECT_NEAR(b[2], 0.1 + 0.4, 1e-12);  // base z = 0.1 + world z
  for (double theta : {-1.2, -0.3, 0.0, 0.7, 1.4}) {
    const ArmPose p{0.35, -0.1, theta};
    const PlanarProjection back = f.ToPlane(f.ToBase(p));
    EXPECT_NEAR(back.pose.x_m, p.x_m, 1e-12);
    EXPECT_NEAR(back.pose.z_m, p.z_m, 1e-12);
    EXPECT_NEAR(back.pose.theta_rad, p.theta_rad, 1e-12);
    EXPECT_NEAR(back.off_plane_m, 0.0, 1e-12);
    EXPECT_NEAR(back.off_plane_rad, 0.0, 1e-7);
  }
}

TEST(UrFrames, ThetaTurnsXTowardUpAndOffPlaneIsMeasured) {
  UrConfig ur;  // identity frames
  const UrFrames f(ur);
  const auto b = f.ToBase(ArmPose{0.0, 0.0, 0.5});
  // R_y(-0.5): rotation vector (0, -0.5, 0).
  EXPECT_NEAR(b[3], 0.0, 1e-12);
  EXPECT_NEAR(b[4], -0.5, 1e-12);
  EXPECT_NEAR(b[5], 0.0, 1e-12);
  const PlanarProjection off = f.ToPlane({0.1, 0.02, 0.3, 0.1, 0.0, 0.0});  // 2 cm out, tilted 0.1 rad about x
  EXPECT_NEAR(off.off_plane_m, 0.02, 1e-12);
  EXPECT_NEAR(off.off_plane_rad, 0.1, 1e-9);
}

TEST(UrProgram, RendersEveryPlaceholderAndRefusesAnUnknownOne) {
  const char* src = std::getenv("ROCKEX_SOURCE");
  std::ifstream in(std::string(src ? src : ".") + "/services/arm_driver/ur/rockex_servo.script");
  ASSERT_TRUE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const UrConfig ur = ParseUrConfig(Config());
  const std::string p = RenderProgram(ss.str(), ur);
  EXPECT_NE(p.find("REG = 24\n"), std::string::npos);
  EXPECT_NE(p.find("WATCHDOG_CYCLES = 25\n"), std::string::npos);
  EXPECT_NE(p.find("DT = 0.008\n"), std::string::npos);
  EXPECT_NE(p.find("set_tcp(p[0, 0, 0.3, 0, 0, 0])"), std::string::npos);
  EXPECT_THROW(RenderProgram("def f():\n  x = $NOPE$\nend\n", ur), std::invalid_argument);
  EXPECT_NO_THROW(RenderProgram("# mentions $NOPE$ in a comment\n", ur));
}

}  // namespace
}  // namespace rockex::arm_driver
