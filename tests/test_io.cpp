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
#include <iterator>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <thread>
#include <chrono>
#include <fcntl.h>
#include <unistd.h>
#include <filesystem>
#include <utility>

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

// An underflow is a number: 1e-320 reads as the subnormal it is (strtod's ERANGE used to make
// it "not a finite number"), 1e-400 as zero; an overflow is not.
TEST(Csv, SubnormalAndUnderflowingCellsAreNumbersAndOverflowIsNot) {
  const std::string path = temp_path("subnormal.csv");
  std::ofstream(path) << "t,x\n0,1e-320\n0.01,1e-400\n";
  const CsvTable table = read_csv(path);
  EXPECT_EQ(table.rows[0][1], 1e-320);
  EXPECT_EQ(table.rows[1][1], 0.0);
  std::ofstream(path) << "t,x\n0,1e400\n";
  EXPECT_NE(error_of([&] { read_csv(path); }).find("column 'x': expected a finite number, got '1e400'"), std::string::npos);
}

// A payload change at an instant: two rows at one time with different payloads and the same
// state (the loads step, the motion does not); a repeated time elsewhere, or with the state
// changed, is named at its line.
TEST(Csv, ATrajectoryFileMayRepeatATimeOnlyAtAPayloadChangeThatKeepsTheState) {
  TrajectorySample s;
  s.q = s.dq = s.ddq = s.tau_joints = Eigen::VectorXd::Zero(1);
  s.thrust = 20.0;
  s.p_WB = {0.3, 0.2, 1.0};
  std::vector<TrajectorySample> samples;
  for (double t : {0.0, 0.005, 0.01, 0.01, 0.0175, 0.025, 0.0325}) {
    s.t = t;
    if (samples.size() == 3) s.payload = 0.4, s.thrust = 24.0, s.a_W.z() = -0.1;
    samples.push_back(s);
  }
  const std::string path = temp_path("traj_instant.csv");
  write_trajectory_csv(path, samples);
  const std::vector<TrajectorySample> back = read_trajectory_csv(path, 1);
  ASSERT_EQ(back.size(), 7u);
  EXPECT_EQ(back[3].t, back[2].t);
  EXPECT_EQ(back[3].payload, 0.4);
  std::vector<TrajectorySample> moved = samples;
  moved[3].q[0] = 0.01;
  write_trajectory_csv(path, moved);
  EXPECT_NE(error_of([&] { read_trajectory_csv(path, 1); })
                .find(path + ":5: column 't': a time repeats at a payload change, which must keep the state, but the "
                             "joint angles differ"),
            std::string::npos)
      << error_of([&] { read_trajectory_csv(path, 1); });
  // The instant needs rows on both sides, and happens once: not on the first two rows, not on
  // the last two, not three rows at one time.
  std::vector<TrajectorySample> at_start = samples;
  at_start[1].t = 0.0;
  at_start[1].payload = 0.4;
  write_trajectory_csv(path, at_start);
  EXPECT_NE(error_of([&] { read_trajectory_csv(path, 1); }).find(":3: column 't': a payload change at an instant needs rows"),
            std::string::npos)
      << error_of([&] { read_trajectory_csv(path, 1); });
  std::vector<TrajectorySample> at_end = samples;
  at_end.push_back(at_end.back());
  at_end.back().payload = 0.0;
  write_trajectory_csv(path, at_end);
  EXPECT_NE(error_of([&] { read_trajectory_csv(path, 1); }).find(":9: column 't': a payload change at an instant needs rows"),
            std::string::npos)
      << error_of([&] { read_trajectory_csv(path, 1); });
  std::vector<TrajectorySample> triple = samples;
  triple.insert(triple.begin() + 4, triple[3]);
  triple[4].payload = 0.8;
  for (std::size_t i = 5; i < triple.size(); ++i) triple[i].payload = 0.8;
  write_trajectory_csv(path, triple);
  EXPECT_NE(error_of([&] { read_trajectory_csv(path, 1); }).find("a payload change at an instant needs rows"),
            std::string::npos)
      << error_of([&] { read_trajectory_csv(path, 1); });
  // Angles are the same modulo 2 pi: a yaw of pi after one of -pi keeps the state.
  std::vector<TrajectorySample> wrapped = samples;
  for (std::size_t i = 0; i < wrapped.size(); ++i) wrapped[i].rpy.z() = i < 3 ? -M_PI : M_PI;
  write_trajectory_csv(path, wrapped);
  EXPECT_EQ(error_of([&] { read_trajectory_csv(path, 1); }).find("attitude"), std::string::npos);
  std::vector<TrajectorySample> unchanged = samples;
  unchanged[3].payload = 0.0;
  for (std::size_t i = 4; i < unchanged.size(); ++i) unchanged[i].payload = 0.0;
  write_trajectory_csv(path, unchanged);
  EXPECT_NE(error_of([&] { read_trajectory_csv(path, 1); }).find(path + ":5: column 't': times must increase"),
            std::string::npos)
      << error_of([&] { read_trajectory_csv(path, 1); });
}

// The trajectory file's rule: uniform times to the end. A shorter last interval (the grid of
// multiples of dt that earlier versions wrote) is named at its line.
TEST(Csv, ATrajectoryFileWithAShorterLastIntervalIsRejected) {
  TrajectorySample s;
  s.q = s.dq = s.ddq = s.tau_joints = Eigen::VectorXd::Zero(1);
  s.thrust = 20.0;
  std::vector<TrajectorySample> samples;
  for (double t : {0.0, 0.005, 0.01, 0.015, 0.0175}) {
    s.t = t;
    samples.push_back(s);
  }
  const std::string path = temp_path("traj_short_end.csv");
  write_trajectory_csv(path, samples);
  EXPECT_NE(error_of([&] { read_trajectory_csv(path, 1); }).find(path + ":6: column 't'"), std::string::npos)
      << error_of([&] { read_trajectory_csv(path, 1); });
  samples.back().t = 0.02;
  write_trajectory_csv(path, samples);
  EXPECT_EQ(read_trajectory_csv(path, 1).size(), 5u);
  EXPECT_EQ(uniform_steps(0.0175, 0.005), 4);  // 4 intervals of 4.375 ms
  EXPECT_EQ(uniform_steps(0.02 * (1 + 1e-15), 0.005), 4);
  EXPECT_EQ(uniform_steps(0.0, 0.005), 1);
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

// Files as other tools write them: a UTF-8 byte order mark before the header (spreadsheet
// exports; once "missing column 't'"), lines ended by a lone CR (once "column '0' twice": the
// whole file one line), CR LF; and bytes of a binary header shown escaped, not echoed.
TEST(Csv, ByteOrderMarksCrLineEndsAndBinaryBytesInAHeader) {
  const std::string path = temp_path("foreign.csv");
  for (const std::string& text : {std::string("\xEF\xBB\xBFt,x\n0,1\n0.005,2\n"), std::string("t,x\r0,1\r0.005,2\r"),
                                  std::string("t,x\r\n0,1\r\n0.005,2\r\n"), std::string("t,x\r0,1\r\n0.005,2")}) {
    write_text(path, text);
    const CsvTable table = read_csv(path);
    ASSERT_EQ(table.header, (std::vector<std::string>{"t", "x"}));
    ASSERT_EQ(table.rows.size(), 2u);
    EXPECT_EQ(table.rows[1][1], 2.0);
    EXPECT_EQ(table.row_line[1], 3);
  }
  write_text(path, "t,x\xFF\x01\n0,abc\n");
  const std::string error = error_of([&] { read_csv(path); });
  EXPECT_NE(error.find(path + ":2: column 'x\\xFF\\x01': expected a finite number, got 'abc'"), std::string::npos) << error;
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

// The permission bits of PATH.
unsigned mode_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The umask of the process for one scope.
class ScopedUmask {
 public:
  explicit ScopedUmask(mode_t mask) : old_(::umask(mask)) {}
  ~ScopedUmask() { ::umask(old_); }

 private:
  mode_t old_;
};

TEST(AtomicFile, TheFileHasTheContentAndTheModeTheUmaskGivesAndNoTemporaryFileRemains) {
  const std::string path = temp_path("atomic.txt");
  std::remove(path.c_str());
  const std::string content = std::string("first line\n") + std::string(200000, 'x') + "\nlast";
  for (const auto& [mask, mode] : {std::pair{022u, 0644u}, std::pair{077u, 0600u}, std::pair{002u, 0664u}}) {
    ScopedUmask scoped(mask);
    write_text_file(path, content);
    EXPECT_EQ(mode_of(path), mode) << "umask " << std::oct << mask;
    EXPECT_EQ(::umask(mask), mask) << "the umask is the caller's after the write";
    EXPECT_EQ(read_all(path), content);
    EXPECT_EQ(testing::temporary_files_of(path), "");
  }
}

TEST(AtomicFile, AFailedCommitLeavesTheTargetAsItWasAndNoTemporaryFile) {
  const std::string dir = temp_path("atomic_dir");
  std::filesystem::remove_all(dir);
  std::string error;
  try {
    AtomicFile file(dir);
    std::filesystem::create_directories(dir + "/kept");  // the target becomes a folder: the rename fails
    file.write("text");
    file.commit();
  } catch (const FileWriteError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, dir + ": cannot move the finished file into place (Is a directory)");
  EXPECT_TRUE(std::filesystem::is_directory(dir + "/kept"));
  EXPECT_EQ(testing::temporary_files_of(dir), "");
}

TEST(AtomicFile, ADirectoryTargetIsRefusedBeforeAnyTemporaryFile) {
  const std::string dir = temp_path("atomic_dir_refused");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/kept");
  std::string error;
  try {
    write_text_file(dir, "text");
  } catch (const FileWriteError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, dir + ": is a directory; amflat writes only regular files, character devices and FIFOs");
  EXPECT_TRUE(std::filesystem::is_directory(dir + "/kept"));
  EXPECT_EQ(testing::temporary_files_of(dir), "");
}

// A character device of our own (the numbers of /dev/null, 1:3) in a scratch folder: written in
// place, it stays a device. The real /dev/null is never a target of a test.
TEST(AtomicFile, ACharacterDeviceIsWrittenInPlaceAndStaysADevice) {
  const std::string folder = temp_path("atomic_device");
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const std::string node = folder + "/null";
  if (::mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) GTEST_SKIP() << "mknod needs root";
  write_text_file(node, std::string(100000, 'x'));
  struct stat st {};
  ASSERT_EQ(::lstat(node.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device became another kind of file";
  EXPECT_EQ(major(st.st_rdev), 1u);
  EXPECT_EQ(minor(st.st_rdev), 3u);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder), std::filesystem::directory_iterator{}), 1)
      << "a temporary file was left beside the device";
}

TEST(AtomicFile, AFifoIsWrittenInPlaceAndItsReaderGetsTheWholeText) {
  const std::string folder = temp_path("atomic_fifo");
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const std::string fifo = folder + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string content = std::string(300000, 'y') + "\nend";
  // The reader's end is open first (non-blocking), so that the writer's open never waits; it reads
  // for at most 10 s, so that a writer that never opens the FIFO fails the test instead of hanging it.
  const int in = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(in, 0);
  std::string received;
  std::thread reader([&] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    char buffer[65536];
    while (received.size() < content.size() && std::chrono::steady_clock::now() < deadline) {
      const ssize_t n = ::read(in, buffer, sizeof buffer);
      if (n > 0) received.append(buffer, static_cast<std::size_t>(n));
      else std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  write_text_file(fifo, content);
  reader.join();
  ::close(in);
  EXPECT_EQ(received, content);
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST(AtomicFile, ASymbolicLinkStaysALinkAndItsTargetIsReplaced) {
  const std::string folder = temp_path("atomic_link");
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder + "/real");
  write_text_file(folder + "/real/file.txt", "old");
  std::filesystem::create_symlink("real/file.txt", folder + "/link.txt");
  write_text_file(folder + "/link.txt", "new");
  EXPECT_TRUE(std::filesystem::is_symlink(folder + "/link.txt"));
  EXPECT_EQ(read_all(folder + "/real/file.txt"), "new");
  EXPECT_EQ(testing::temporary_files_of(folder + "/real/file.txt"), "");
  std::filesystem::create_symlink("nowhere/file.txt", folder + "/dangling.txt");
  std::string error;
  try {
    write_text_file(folder + "/dangling.txt", "text");
  } catch (const FileWriteError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, folder + "/dangling.txt: a symbolic link to nothing (No such file or directory)");
}

TEST(AtomicFile, WithoutCommitNothingIsWrittenAndAnOldFileStays) {
  const std::string path = temp_path("atomic_old.txt");
  write_text_file(path, "old");
  {
    AtomicFile file(path);
    file.write("new and unfinished");
    EXPECT_NE(testing::temporary_files_of(path), "");
  }
  EXPECT_EQ(read_all(path), "old");
  EXPECT_EQ(testing::temporary_files_of(path), "");
}

// A table of times as a file of one column "t" would read (row r on line r + 2).
CsvTable times_table(const std::vector<double>& t) {
  CsvTable table;
  table.source = "times.csv";
  table.header = {"t"};
  for (std::size_t r = 0; r < t.size(); ++r) table.rows.push_back({t[r]}), table.row_line.push_back(static_cast<int>(r) + 2);
  return table;
}

std::vector<double> grid(double t0, double dt, int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(t0 + i * dt);
  return t;
}

std::string uniform_error(const std::vector<double>& t, LastInterval last = LastInterval::Uniform) {
  return error_of([&] { check_uniform_times(times_table(t), "t", 0.01, last); });
}

TEST(UniformTimes, AGridOfASampleEveryDtPassesFarFromZeroAndForLong) {
  EXPECT_EQ(uniform_error(grid(0.0, 0.005, 100000)), "");
  EXPECT_EQ(uniform_error(grid(0.0, 0.001, 100000)), "");
  EXPECT_EQ(uniform_error(grid(1e6, 0.005, 1000)), "");
  EXPECT_EQ(uniform_error(grid(1e9, 0.005, 1000)), "");
  std::vector<double> summed = {0.0};  // times summed step by step: rounding accumulates
  for (int i = 1; i < 100000; ++i) summed.push_back(summed.back() + 0.005);
  EXPECT_EQ(uniform_error(summed), "");
}

TEST(UniformTimes, AOnePercentUnevenGridFailsEvenFarFromZero) {
  for (double t0 : {0.0, 1e5, 1e6}) {
    std::vector<double> t = {t0};
    for (int i = 1; i < 100; ++i) t.push_back(t.back() + (i % 2 ? 0.00505 : 0.00495));
    const std::string e = uniform_error(t);
    EXPECT_EQ(e.rfind("times.csv:4: column 't': samples must be uniformly spaced (this one by 0.0049", 0), 0u)
        << t0 << ": " << e;
    EXPECT_NE(e.find("the grid by 0.0050"), std::string::npos) << e;
  }
}

TEST(UniformTimes, TheLastIntervalMayBeShorterOnlyWhereAllowedAndNeverLonger) {
  std::vector<double> shorter = grid(0.0, 0.005, 101);
  shorter.back() = shorter[99] + 0.002;
  EXPECT_EQ(uniform_error(shorter, LastInterval::MayBeShorter), "");
  EXPECT_EQ(uniform_error(shorter), "times.csv:102: column 't': samples must be uniformly spaced (this one by 0.002 s, "
                                    "the grid by 0.005 s)");
  std::vector<double> longer = grid(0.0, 0.005, 101);
  longer.back() = longer[99] + 0.007;
  EXPECT_EQ(uniform_error(longer, LastInterval::MayBeShorter),
            "times.csv:102: column 't': samples must be uniformly spaced (this one by 0.007 s, the grid by 0.005 s)");
  std::vector<double> wide = grid(0.0, 0.005, 101);
  wide.back() = wide[99] + 0.0101;
  EXPECT_EQ(uniform_error(wide, LastInterval::MayBeShorter),
            "times.csv:102: column 't': samples must be spaced by more than 0 and at most 0.01 s (this one by 0.0101 s)");
}

// One odd time among the first ones is reported at its own line (line 3: t = 0.006 instead of
// 0.005), not at the next one, which the first interval made look odd.
TEST(UniformTimes, AnOddFirstIntervalIsReportedAtItsLine) {
  std::vector<double> t = grid(0.0, 0.005, 50);
  t[1] = 0.006;
  EXPECT_EQ(uniform_error(t),
            "times.csv:3: column 't': samples must be uniformly spaced (this one by 0.006 s, the grid by 0.005 s)");
  EXPECT_EQ(uniform_error({0.0, 0.005, 0.011}),
            "times.csv:4: column 't': samples must be uniformly spaced (this one by 0.006 s, the grid by 0.005 s)");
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
