#pragma once
// Helpers for the tf tests: rigid transforms from numbers, comparisons with tolerances.

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace vantage::tf::testing {

/// Translation (metres) and roll, pitch, yaw (radians, applied as Rz(yaw) Ry(pitch) Rx(roll)).
inline Eigen::Isometry3d make_iso(double x, double y, double z, double roll = 0.0,
                                  double pitch = 0.0, double yaw = 0.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

inline ::testing::AssertionResult isometry_near(const Eigen::Isometry3d& actual,
                                                const Eigen::Isometry3d& expected,
                                                double tolerance = 1e-9) {
  const double error = (actual.matrix() - expected.matrix()).cwiseAbs().maxCoeff();
  if (error <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |difference| " << error << "\nactual:\n"
                                       << actual.matrix() << "\nexpected:\n"
                                       << expected.matrix();
}

inline ::testing::AssertionResult vector_near(const Eigen::Vector3d& actual,
                                              const Eigen::Vector3d& expected,
                                              double tolerance = 1e-9) {
  const double error = (actual - expected).cwiseAbs().maxCoeff();
  if (error <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual (" << actual.transpose() << ") expected (" << expected.transpose() << ")";
}

}  // namespace vantage::tf::testing
