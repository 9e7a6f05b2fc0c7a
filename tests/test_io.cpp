// CSV and trajectory files: full precision, atomic writes, precise errors.
#include "amflat/io/csv.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/sim/input_schedule.hpp"
#include "temp_files.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <fstream>
#include <random>

namespace amflat {
namespace {

std::string temp_path(const std::string& name) { return std::string(AMFLAT_BINARY_DIR) + "/test_io_" + name; }

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

bool exists(const std::string& path) { return std::ifstream(path).good(); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const CsvError& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, DoublesRoundTripBitExactly) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int i = 0; i < 10000; ++i) {
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    EXPECT_EQ(std::strtod(format_double(x).c_str(), nullptr), x);
  }
  EXPECT_EQ(format_double(0.1), "0.10000000000000001");  // 17 significant digits
}

TEST(Csv, TrajectoryFileRoundTrips) {
  TrajectorySample s;
  s.t = 0.01;
  s.p_WB = {1.0 / 3.0, -2.0, M_PI};
  s.rpy = {0.1, -0.2, 0.3};
  s.q = Eigen::Vector2d(std::sqrt(2.0), -1e-17);
  s.dq = Eigen::Vector2d(1, 2);
  s.ddq = Eigen::Vector2d(3, 4);
  s.tau_joints = Eigen::Vector2d(5, 6);
  s.thrust = 26.487;
  s.payload = 0.5;
  const std::string path = temp_path("traj.csv");
  TrajectorySample later = s;
  later.t = 0.02;
  write_trajectory_csv(path, {s, later});
  const auto back = read_trajectory_csv(path, 2);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].p_WB, s.p_WB);
  EXPECT_EQ(back[1].q, s.q);
  EXPECT_EQ(back[1].thrust, s.thrust);
  EXPECT_EQ(back[1].payload, s.payload);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "t,x,y,z,roll,pitch,yaw,q1,q2,vx,vy,vz,wx,wy,wz,dq1,dq2,ax,ay,az,dwx,dwy,dwz,ddq1,ddq2,thrust,tau_x,"
            "tau_y,tau_z,tau1,tau2,payload");
}

TEST(Csv, ANonFiniteValueIsNeverWrittenAndNoPartialFileRemains) {
  TrajectorySample s;
  s.thrust = std::nan("");
  const std::string path = temp_path("nan.csv");
  std::remove(path.c_str());
  EXPECT_NE(error_of([&] { write_trajectory_csv(path, {s}); }).find("non-finite"), std::string::npos);
  EXPECT_FALSE(exists(path));
  EXPECT_EQ(amflat::testing::temporary_files_of(path), "");
}

TEST(Csv, ReadErrorsNameFileLineAndColumn) {
  const std::string path = temp_path("bad.csv");
  write_text(path, "t,thrust,tau_x,tau_y,tau_z\n0,26,0,0,0\n0.1,abc,0,0,0\n");
  const std::string e1 = error_of([&] { read_input_schedule(path, 0); });
  EXPECT_NE(e1.find(path + ":3: column 'thrust': expected a finite number, got 'abc'"), std::string::npos) << e1;

  write_text(path, "t,thrust,tau_x,tau_y,tau_z\n0,26,0,0,0\n0.1,nan,0,0,0\n");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 0); }).find("got 'nan'"), std::string::npos);

  write_text(path, "t,thrust,tau_x,tau_y\n0,26,0,0\n");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 0); }).find("missing column 'tau_z'"), std::string::npos);

  write_text(path, "t,thrust,tau_x,tau_y,tau_z\n0,26,0,0,0\n");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 2); }).find("missing column 'tau1'"), std::string::npos);

  write_text(path, "t,thrust,tau_x,tau_y,tau_z\n0,26,0,0,0\n0,26,0,0,0\n");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 0); }).find("times must increase by at least 1e-9 s"), std::string::npos);

  write_text(path, "t,thrust,tau_x,tau_y,tau_z\n0.5,26,0,0,0\n");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 0); }).find("first row must be at t = 0"), std::string::npos);

  write_text(path, "t,thrust,tau_x,tau_y,tau_z\n0,26,0,0\n");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 0); }).find("row has 4 cells, header has 5"), std::string::npos);

  write_text(path, "");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 0); }).find("empty file"), std::string::npos);

  write_text(path, "t,thrust,tau_x,tau_y,tau_z,thrust\n0,26,0,0,0,27\n");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 0); }).find("column 'thrust' appears twice"), std::string::npos);

  write_text(path, "t,thrust,tau_x,tau_y,tau_z\n0,26,0,0,0\n1e-13,26,0,0,0\n");
  EXPECT_NE(error_of([&] { read_input_schedule(path, 0); }).find("at least 1e-9 s"), std::string::npos);

  EXPECT_NE(error_of([&] { read_input_schedule(temp_path("does_not_exist.csv"), 0); }).find("cannot open"),
            std::string::npos);
}

TEST(InputSchedule, ZeroOrderHoldLookup) {
  const std::string path = temp_path("inputs.csv");
  write_text(path, "# comment\nt,thrust,tau_x,tau_y,tau_z,tau1,payload\n0,26,0,0,0,0.5,0\n0.25,30,0.1,0,0,0.4,0.5\n");
  const InputSchedule s = read_input_schedule(path, 1);
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_EQ(s.row_at(0.0), 0u);
  EXPECT_EQ(s.row_at(0.2499), 0u);
  EXPECT_EQ(s.row_at(0.25), 1u);
  EXPECT_EQ(s.row_at(9.0), 1u);
  EXPECT_EQ(s.next_change_after(0), 0.25);
  EXPECT_EQ(s.rows[1].u.tau_joints[0], 0.4);
  EXPECT_EQ(*s.rows[1].payload, 0.5);
}

}  // namespace
}  // namespace amflat
