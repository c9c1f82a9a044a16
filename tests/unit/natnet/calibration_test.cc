// Calibration: Motive Y-up preset, the theta convention, the inverse used by
// the simulator, the float round trip through RigidBody, and the config format.
#include "natnet/calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "natnet/rigid_body_pose.h"

namespace rockex::natnet {
namespace {

constexpr double kTight = 1e-12;

TEST(Calibration, MotiveYUpMapsMocapAxesToWorld) {
  const Calibration c = Calibration::MotiveYUp();
  const Eigen::Vector3d w = c.PointToWorld(Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_NEAR(w.x(), 1.0, kTight);   // world x = mocap x
  EXPECT_NEAR(w.y(), -3.0, kTight);  // world y = -mocap z
  EXPECT_NEAR(w.z(), 2.0, kTight);   // world z = mocap y (up)
}

TEST(Calibration, ThetaIsPositiveWhenXTurnsTowardUp) {
  const Calibration c = Calibration::MotiveYUp();
  MocapPose pose;
  pose.position_m = Eigen::Vector3d(0.3, 0.1, -0.2);
  // Motive: rotate 30 deg about +z, which turns mocap x toward mocap y (= world z, up).
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 6.0, Eigen::Vector3d::UnitZ()));
  const PlanarPose p = c.ProjectToPlane(pose);
  EXPECT_NEAR(p.x_m, 0.3, kTight);
  EXPECT_NEAR(p.z_m, 0.1, kTight);
  EXPECT_NEAR(p.theta_rad, M_PI / 6.0, kTight);
  // Identity orientation: theta 0; half turn: pi.
  pose.orientation = Eigen::Quaterniond::Identity();
  EXPECT_NEAR(c.ProjectToPlane(pose).theta_rad, 0.0, kTight);
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(std::abs(c.ProjectToPlane(pose).theta_rad), M_PI, kTight);
  // A spin about the world vertical (mocap y) leaves the x-z heading angle 0
  // when it is small enough not to flip x: atan2(0, cos) = 0.
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(c.ProjectToPlane(pose).theta_rad, 0.0, kTight);
}

TEST(Calibration, WorldQuaternionOfThetaMatchesTheDocumentedFormula) {
  const Calibration identity;
  const MocapPose m = identity.PlanarToMocap(PlanarPose{0.0, 0.0, 0.8});
  EXPECT_NEAR(m.orientation.w(), std::cos(0.4), kTight);
  EXPECT_NEAR(m.orientation.y(), -std::sin(0.4), kTight);
  const Eigen::Vector3d body_x = m.orientation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(body_x.x(), std::cos(0.8), kTight);
  EXPECT_NEAR(body_x.z(), std::sin(0.8), kTight);  // +x turned toward +z
}

TEST(Calibration, PlanarToMocapInvertsProjectForAnyCalibration) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Calibration c(q, Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const PlanarPose in{2.0 * u(rng), 2.0 * u(rng), 3.1 * u(rng)};
    const PlanarPose out = c.ProjectToPlane(c.PlanarToMocap(in, 0.5 * u(rng)));
    EXPECT_NEAR(out.x_m, in.x_m, 1e-12);
    EXPECT_NEAR(out.z_m, in.z_m, 1e-12);
    EXPECT_NEAR(out.theta_rad, in.theta_rad, 1e-12);
  }
}

TEST(Calibration, RigidBodyFloatRoundTripIsWithinFloatPrecision) {
  const Calibration c(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                      Eigen::Vector3d(0.5, -0.25, 1.0));
  for (double theta : {-3.1, -1.0, 0.0, 0.2, 1.5707963, 3.0}) {
    const PlanarPose in{1.234, -0.567, theta};
    const RigidBody b = ToRigidBody(12, in, c, true, 0.001f);
    EXPECT_EQ(b.id, 12);
    EXPECT_TRUE(b.tracking_valid());
    EXPECT_EQ(b.mean_error_m, 0.001f);
    const PlanarPose out = ToPlanarPose(b, c);
    EXPECT_NEAR(out.x_m, in.x_m, 1e-6);
    EXPECT_NEAR(out.z_m, in.z_m, 1e-6);
    EXPECT_NEAR(out.theta_rad, in.theta_rad, 1e-6);
  }
  EXPECT_FALSE(ToRigidBody(1, PlanarPose{}, c, false).tracking_valid());
}

TEST(Calibration, ConstructorRejectsBadRotation) {
  EXPECT_THROW(Calibration(Eigen::Quaterniond(2, 0, 0, 0), Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(Calibration(Eigen::Quaterniond(NAN, 0, 0, 0), Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(Calibration(Eigen::Quaterniond(1, 0, 0, 0), Eigen::Vector3d(INFINITY, 0, 0)), std::invalid_argument);
}

TEST(CalibrationConfig, ParsesPresetQuaternionMatrixAndTranslation) {
  Calibration c = ParseCalibration("# comment\npreset = motive_y_up\ntranslation_m = 0.5, 0, -0.2  # trailing\n");
  EXPECT_NEAR(c.rotation().angularDistance(Calibration::MotiveYUp().rotation()), 0.0, kTight);
  EXPECT_NEAR(c.translation_m().x(), 0.5, kTight);
  EXPECT_NEAR(c.translation_m().z(), -0.2, kTight);
  EXPECT_NEAR(c.PointToWorld(Eigen::Vector3d(0, 1, 0)).z(), 1.0 - 0.2, kTight);

  c = ParseCalibration("rotation_wxyz = 0.70710678118654752 0.70710678118654752 0 0\n");
  EXPECT_NEAR(c.rotation().angularDistance(Calibration::MotiveYUp().rotation()), 0.0, 1e-12);

  c = ParseCalibration("rotation_matrix = 1 0 0  0 0 -1  0 1 0\r\n");
  EXPECT_NEAR(c.rotation().angularDistance(Calibration::MotiveYUp().rotation()), 0.0, 1e-12);

  c = ParseCalibration("");
  EXPECT_NEAR(c.rotation().angularDistance(Eigen::Quaterniond::Identity()), 0.0, kTight);
}

TEST(CalibrationConfig, RejectsMalformedInput) {
  for (const char* bad : {"rotation = 1 0 0 0", "translation_m = 1 2", "translation_m = 1 2 x",
                          "translation_m 1 2 3", "translation_m = 1 2 3\ntranslation_m = 1 2 3",
                          "rotation_wxyz = 1 0 0 0\nrotation_matrix = 1 0 0 0 1 0 0 0 1",
                          "rotation_wxyz = 1.1 0 0 0", "rotation_matrix = 1 0 0 0 1 0 0 0 -1",
                          "rotation_matrix = 2 0 0 0 1 0 0 0 1", "preset = z_up_please",
                          "translation_m = nan 0 0"}) {
    EXPECT_THROW(ParseCalibration(bad), std::invalid_argument) << bad;
  }
  try {
    ParseCalibration("\n\nbogus = 1\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

TEST(CalibrationConfig, FormatParsesBackAndFilesLoad) {
  const Calibration c(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 1, 1).normalized())),
                      Eigen::Vector3d(0.1, 0.2, 0.3));
  const std::string text = FormatCalibration(c);
  const Calibration back = ParseCalibration(text);
  EXPECT_NEAR(back.rotation().angularDistance(c.rotation()), 0.0, 1e-15);
  EXPECT_NEAR((back.translation_m() - c.translation_m()).norm(), 0.0, 1e-16);

  const std::string path = ::testing::TempDir() + "/rockex_natnet_calibration.cfg";
  {
    std::ofstream file(path);
    file << text;
  }
  EXPECT_NEAR(LoadCalibrationFile(path).translation_m().z(), 0.3, 1e-16);
  std::remove(path.c_str());
  EXPECT_THROW(LoadCalibrationFile(path), std::invalid_argument);
}

// A directory is refused by name, not read as an empty file (the identity).
TEST(CalibrationConfig, ADirectoryIsRefused) {
  try {
    LoadCalibrationFile(::testing::TempDir());
    FAIL() << "a directory loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

// A key read from the file is quoted short and escaped: no control byte reaches the terminal.
TEST(CalibrationConfig, AnUnknownKeyIsQuotedShortAndEscaped) {
  const std::string key = "\x1b[2J" + std::string(10000, 'k');
  try {
    ParseCalibration(key + " = 1\n");
    FAIL() << "parsed";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_LT(what.size(), 200u) << what.substr(0, 300);
    EXPECT_NE(what.find("unknown key '\\x1b[2Jkkk"), std::string::npos) << what;
    EXPECT_NE(what.find("(10004 bytes)"), std::string::npos) << what;
    for (const char c : what) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << static_cast<int>(c);
  }
}

}  // namespace
}  // namespace rockex::natnet
