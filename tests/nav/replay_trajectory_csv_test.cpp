// Trajectory CSV: accepted forms, speeds, and errors with line numbers.

#include "support/error_text.hpp"

#include <navee/core/error.hpp>
#include <navee/nav/trajectory.hpp>

#include <gtest/gtest.h>

namespace {

using navee::nav::parse_trajectory_csv;

std::string trajectory_error(const std::string& text) {
  return navee::test::error_of([&] { parse_trajectory_csv(text, "drive.csv"); });
}

TEST(ReplayTrajectoryCsv, ParsesWithAndWithoutSpeed) {
  const auto a = parse_trajectory_csv("# a comment\nt,x,y,yaw\n0,1,2,0.5\r\n\n1.5, 4, 6 ,0.5\n", "a.csv");
  ASSERT_EQ(a.size(), 2U);
  EXPECT_DOUBLE_EQ(a[1].t_s, 1.5);
  EXPECT_DOUBLE_EQ(a[1].x, 4.0);
  EXPECT_DOUBLE_EQ(a[1].y, 6.0);
  EXPECT_FALSE(a[1].speed_mps.has_value());
  // Derived: 5 m in 1.5 s; the first point looks forward.
  const auto v = navee::nav::trajectory_speeds(a);
  EXPECT_NEAR(v[0], 5.0 / 1.5, 1e-12);
  EXPECT_NEAR(v[1], 5.0 / 1.5, 1e-12);

  const auto b = parse_trajectory_csv("T,X,Y,Yaw,Speed\n0,0,0,0,3.5\n", "b.csv");
  ASSERT_EQ(b.size(), 1U);
  ASSERT_TRUE(b[0].speed_mps.has_value());
  EXPECT_DOUBLE_EQ(*b[0].speed_mps, 3.5);
  EXPECT_DOUBLE_EQ(navee::nav::trajectory_speeds(b)[0], 3.5);
}

TEST(ReplayTrajectoryCsv, BadRowsNameTheLine) {
  EXPECT_NE(trajectory_error("t,x,y,yaw\n0,0,0,0\n1,0,north,0\n").find("drive.csv:3: column 'y': expected a finite number, got 'north'"),
            std::string::npos);
  EXPECT_NE(trajectory_error("t,x,y,yaw\n0,0,0\n").find("drive.csv:2: expected 4 comma-separated values"), std::string::npos);
  EXPECT_NE(trajectory_error("t,x,y,yaw\n0,0,0,0,1\n").find("drive.csv:2:"), std::string::npos);
  EXPECT_NE(trajectory_error("t,x,y,yaw\n2,0,0,0\n1,0,0,0\n").find("drive.csv:3: t=1 is before the previous row's t=2"),
            std::string::npos);
  EXPECT_NE(trajectory_error("t,x,y,yaw,speed\n0,0,0,0,-1\n").find("drive.csv:2: column 'speed'"), std::string::npos);
  EXPECT_NE(trajectory_error("t,x,y,yaw\n0,0,0,nan\n").find("drive.csv:2: column 'yaw'"), std::string::npos);
  EXPECT_NE(trajectory_error("time,x,y\n").find("drive.csv:1: expected the header row"), std::string::npos);
  EXPECT_NE(trajectory_error("0,0,0,0\n").find("drive.csv:1: expected the header row"), std::string::npos);
  EXPECT_NE(trajectory_error("").find("empty trajectory"), std::string::npos);
  EXPECT_NE(trajectory_error("t,x,y,yaw\n").find("no poses"), std::string::npos);
  EXPECT_NE(trajectory_error("t,x,y,yaw\n0,,0,0\n").find("drive.csv:2: column 'x'"), std::string::npos);
  EXPECT_THROW(navee::nav::load_trajectory_csv("/nonexistent/drive.csv"), navee::Error);
}

}  // namespace
