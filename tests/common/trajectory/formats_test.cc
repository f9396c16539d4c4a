#include "common/trajectory/formats.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/text/decimal_stamp.h"
#include "common/trajectory/trajectory.h"
#include "tests/support/test_data.h"

namespace gtbench {
namespace {

constexpr int64_t kInt64Max = std::numeric_limits<int64_t>::max();
constexpr int64_t kInt64Min = std::numeric_limits<int64_t>::min();

::testing::AssertionResult Contains(const std::string& text, std::string_view part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << '"' << text << "\" lacks \"" << part << '"';
}

::testing::AssertionResult BeginsWith(const std::string& text, std::string_view prefix) {
  if (text.compare(0, prefix.size(), prefix) == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << '"' << text << "\" does not begin with \"" << prefix << '"';
}

std::string MessageOf(const absl::Status& status) { return std::string(status.message()); }

template <typename T>
std::string MessageOf(const absl::StatusOr<T>& result) {
  return MessageOf(result.status());
}

absl::StatusOr<Trajectory> Parse(std::string_view content, TrajectoryFormat format) {
  return ParseTrajectory(content, format, "traj.txt");
}

// A line "t 0 0 0 0 0 0 1" with the identity rotation.
std::string TumLine(std::string_view stamp) { return std::string(stamp) + " 0 0 0 0 0 0 1\n"; }

Eigen::Matrix3d RotZ90() {
  Eigen::Matrix3d R;
  R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  return R;
}

double MaxAbsDiff(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// Random but reproducible: stamps near 1.3e9 s, 1 ns .. 50 ms apart;
// positions over many magnitudes; rotations of random quaternions, computed in
// long double so each is as close to orthonormal as doubles allow. (A matrix
// that is itself 1e-15 off cannot come back from a quaternion closer than that.)
Trajectory RandomTrajectory(size_t n, bool with_stamps, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int64_t> step_ns(1, 50'000'000);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-20, 7);
  std::normal_distribution<double> gauss;
  Trajectory trajectory;
  int64_t stamp_ns = 1'305'031'102'175'304'123;
  for (size_t i = 0; i < n; ++i) {
    if (with_stamps) {
      stamp_ns += step_ns(rng);
      trajectory.stamps_ns.push_back(stamp_ns);
    }
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = unit(rng) * std::pow(10.0, exponent(rng));
    trajectory.positions.push_back(p);
    const Eigen::Quaternion<long double> q =
        Eigen::Quaternion<long double>(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
    trajectory.rotations.push_back(q.toRotationMatrix().cast<double>());
  }
  return trajectory;
}

std::string TempPath(std::string_view name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

// ---------------------------------------------------------------------------
// Exact decimal stamps

TEST(DecimalStampTest, ParsesPlainDecimalStampExactly) {
  EXPECT_EQ(*ParseDecimalSecondsToNs("1305031102.1753"), 1'305'031'102'175'300'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("1305031102.175304"), 1'305'031'102'175'304'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("0"), 0);
}

TEST(DecimalStampTest, ParsesScientificStampExactly) {
  // A double holds 1.403715529112143517e9 only as ...112143518.
  EXPECT_EQ(*ParseDecimalSecondsToNs("1.403715529112143517e+09"), 1'403'715'529'112'143'517);
  EXPECT_EQ(*ParseDecimalSecondsToNs("1.5E9"), 1'500'000'000'000'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("1305031102175304E-9"), 1'305'031'102'175'304);
  EXPECT_EQ(*ParseDecimalSecondsToNs("25e-1"), 2'500'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("0.000001e3"), 1'000'000);
}

TEST(DecimalStampTest, ParsesStampsMissingIntegerOrFractionDigits) {
  EXPECT_EQ(*ParseDecimalSecondsToNs("7"), 7'000'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs(".5"), 500'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("5."), 5'000'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("+2"), 2'000'000'000);
}

TEST(DecimalStampTest, ParsesNegativeStamps) {
  EXPECT_EQ(*ParseDecimalSecondsToNs("-0.5"), -500'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("-1e-9"), -1);
  EXPECT_EQ(*ParseDecimalSecondsToNs("-0"), 0);
}

TEST(DecimalStampTest, RoundsHalfAwayFromZeroBeyondNineDecimals) {
  EXPECT_EQ(*ParseDecimalSecondsToNs("0.0000000005"), 1);
  EXPECT_EQ(*ParseDecimalSecondsToNs("-0.0000000005"), -1);
  EXPECT_EQ(*ParseDecimalSecondsToNs("0.00000000049999999"), 0);
  EXPECT_EQ(*ParseDecimalSecondsToNs("0.0000000014999"), 1);
  EXPECT_EQ(*ParseDecimalSecondsToNs("1.9999999995"), 2'000'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("-1.9999999995"), -2'000'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("5e-10"), 1);
  EXPECT_EQ(*ParseDecimalSecondsToNs("4e-10"), 0);
  EXPECT_EQ(*ParseDecimalSecondsToNs("12345E-18"), 0);
}

TEST(DecimalStampTest, IgnoresZeroPaddingAndHugeExponentsOfZero) {
  EXPECT_EQ(*ParseDecimalSecondsToNs(std::string(100'000, '0') + "1.5"), 1'500'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("1." + std::string(100'000, '0')), 1'000'000'000);
  EXPECT_EQ(*ParseDecimalSecondsToNs("0e999999999999999999999"), 0);
  EXPECT_EQ(*ParseDecimalSecondsToNs("1e-999999999999999999999"), 0);
  EXPECT_EQ(*ParseDecimalSecondsToNs("0.000000000000000000001e21"), 1'000'000'000);
}

TEST(DecimalStampTest, ParsesTheInt64Limits) {
  EXPECT_EQ(*ParseDecimalSecondsToNs("9223372036.854775807"), kInt64Max);
  EXPECT_EQ(*ParseDecimalSecondsToNs("9223372036.8547758074"), kInt64Max);
  EXPECT_EQ(*ParseDecimalSecondsToNs("-9223372036.854775808"), kInt64Min);
}

TEST(DecimalStampTest, RejectsStampsOverflowingInt64) {
  for (const char* text : {"9223372036.854775808", "9223372036.8547758075", "-9223372036.854775809",
                           "1e10", "1e999999999", "99999999999999999999999"}) {
    EXPECT_EQ(ParseDecimalSecondsToNs(text).status().code(), absl::StatusCode::kOutOfRange) << text;
  }
}

TEST(DecimalStampTest, RejectsMalformedStampText) {
  for (const char* text :
       {"",   "+",  "-",   ".",   "-.",   "e5",  "1e",  "1e+", "1.2.3", "0x10",
        " 1", "1 ", "nan", "inf", "-inf", "1,5", "--1", "+-1", "1e5.0", "1..2"}) {
    EXPECT_EQ(ParseDecimalSecondsToNs(text).status().code(), absl::StatusCode::kInvalidArgument)
        << '"' << text << '"';
  }
}

TEST(DecimalStampTest, FormatsStampsAsExactDecimalSeconds) {
  EXPECT_EQ(FormatDecimalSeconds(1'305'031'102'175'304'000), "1305031102.175304000");
  EXPECT_EQ(FormatDecimalSeconds(0), "0.000000000");
  EXPECT_EQ(FormatDecimalSeconds(1), "0.000000001");
  EXPECT_EQ(FormatDecimalSeconds(-1), "-0.000000001");
  EXPECT_EQ(FormatDecimalSeconds(-1'500'000'000), "-1.500000000");
  EXPECT_EQ(FormatDecimalSeconds(kInt64Max), "9223372036.854775807");
  EXPECT_EQ(FormatDecimalSeconds(kInt64Min), "-9223372036.854775808");
}

TEST(DecimalStampTest, FormattedStampsParseBackExactly) {
  for (const int64_t stamp_ns : {int64_t{0}, int64_t{1}, int64_t{-1}, int64_t{999'999'999},
                                 int64_t{1'403'715'529'112'143'517}, kInt64Max, kInt64Min}) {
    EXPECT_EQ(*ParseDecimalSecondsToNs(FormatDecimalSeconds(stamp_ns)), stamp_ns);
  }
}

TEST(DecimalStampTest, PrefixStopsWhereTheNumberEnds) {
  struct Case {
    std::string_view text;
    int64_t stamp_ns;
    size_t used;
  };
  for (const Case& c :
       {Case{"1.5e", 1'500'000'000, 3}, Case{"1.5e+", 1'500'000'000, 3},
        Case{"2 3", 2'000'000'000, 1}, Case{"1e-9,", 1, 4}, Case{"-0.25x", -250'000'000, 5}}) {
    const char* next = nullptr;
    const auto stamp_ns =
        ParseDecimalSecondsPrefix(c.text.data(), c.text.data() + c.text.size(), &next);
    ASSERT_TRUE(stamp_ns.ok()) << c.text;
    EXPECT_EQ(*stamp_ns, c.stamp_ns) << c.text;
    EXPECT_EQ(static_cast<size_t>(next - c.text.data()), c.used) << c.text;
  }
  const std::string_view garbage = "x1";
  const char* next = nullptr;
  EXPECT_FALSE(ParseDecimalSecondsPrefix(garbage.data(), garbage.data() + 2, &next).ok());
  EXPECT_EQ(next, garbage.data());
}

// ---------------------------------------------------------------------------
// Format names and detection

TEST(TrajectoryFormatTest, ParsesEveryFormatName) {
  for (const TrajectoryFormat format : {TrajectoryFormat::kAuto, TrajectoryFormat::kTum,
                                        TrajectoryFormat::kKitti, TrajectoryFormat::kEuroc}) {
    EXPECT_EQ(*ParseTrajectoryFormat(TrajectoryFormatName(format)), format);
  }
  EXPECT_EQ(TrajectoryFormatName(TrajectoryFormat::kEuroc), "euroc");
}

TEST(TrajectoryFormatTest, RejectsUnknownOrMisspelledFormatName) {
  EXPECT_EQ(ParseTrajectoryFormat("TUM").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(MessageOf(ParseTrajectoryFormat("bag")), "\"bag\""));
}

TEST(TrajectoryFormatTest, DetectsFormatFromFirstDataLine) {
  EXPECT_EQ(*DetectTrajectoryFormat("# c\n\n1 0 0 0 0 0 0 1\n", "x"), TrajectoryFormat::kTum);
  EXPECT_EQ(*DetectTrajectoryFormat("1 0 0 0 0 1 0 0 0 0 1 0\n", "x"), TrajectoryFormat::kKitti);
  EXPECT_EQ(*DetectTrajectoryFormat("#timestamp,x\n1,0,0,0,1,0,0,0\n", "x"),
            TrajectoryFormat::kEuroc);
  // The first data line decides, whatever follows.
  EXPECT_EQ(*DetectTrajectoryFormat("1 0 0 0 0 0 0 1\n1 2\n", "x"), TrajectoryFormat::kTum);
}

TEST(TrajectoryFormatTest, DetectionFailsNamingTheLine) {
  const auto result = DetectTrajectoryFormat("# header\n\n1 2 3\n", "x.txt");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(BeginsWith(MessageOf(result), "x.txt:3: cannot tell the format: found 3 columns"));
}

TEST(TrajectoryFormatTest, DetectionOfContentWithoutDataFails) {
  EXPECT_EQ(MessageOf(DetectTrajectoryFormat("# only a comment\n", "x.txt")), "x.txt: no poses");
}

TEST(TrajectoryFormatTest, AutoParsesEachFormat) {
  EXPECT_TRUE(Parse("1 0 0 0 0 0 0 1\n", TrajectoryFormat::kAuto)->has_stamps());
  EXPECT_FALSE(Parse("1 0 0 0 0 1 0 0 0 0 1 0\n", TrajectoryFormat::kAuto)->has_stamps());
  EXPECT_EQ(Parse("7,0,0,0,1,0,0,0\n", TrajectoryFormat::kAuto)->stamps_ns[0], 7);
}

// ---------------------------------------------------------------------------
// TUM

TEST(TumFormatTest, ParsesTumSkippingCommentsAndBlankLines) {
  const auto trajectory = Parse(
      "# timestamp tx ty tz qx qy qz qw\n\n1.0 1 2 3 0 0 0 1\n  \t\n  # mid\n2.5\t4  5\t 6 0 0 0 "
      "1\n",
      TrajectoryFormat::kTum);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  ASSERT_EQ(trajectory->size(), 2u);
  EXPECT_EQ(trajectory->stamps_ns, (std::vector<int64_t>{1'000'000'000, 2'500'000'000}));
  EXPECT_EQ(trajectory->positions[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(trajectory->positions[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(trajectory->rotations[1], Eigen::Matrix3d::Identity());
}

TEST(TumFormatTest, ReadsQuaternionWithWLast) {
  // qz = 1: half a turn about z.
  const auto half_turn = Parse("0 0 0 0 0 0 1 0\n", TrajectoryFormat::kTum);
  ASSERT_TRUE(half_turn.ok()) << half_turn.status();
  EXPECT_LE(MaxAbsDiff(half_turn->rotations[0], Eigen::Vector3d(-1, -1, 1).asDiagonal()), 1e-15);
  // (qx, qw) = (sqrt(1/2), sqrt(1/2)): a quarter turn about x.
  const auto quarter_turn =
      Parse("0 0 0 0 0.7071067811865476 0 0 0.7071067811865476\n", TrajectoryFormat::kTum);
  ASSERT_TRUE(quarter_turn.ok()) << quarter_turn.status();
  Eigen::Matrix3d expected;
  expected << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_LE(MaxAbsDiff(quarter_turn->rotations[0], expected), 1e-15);
}

TEST(TumFormatTest, NormalizesQuaternionNearUnit) {
  const auto trajectory =
      Parse("0 0 0 0 0 0 0 1.009\n1 0 0 0 0 0 2e-3 0.995\n", TrajectoryFormat::kTum);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_EQ(trajectory->rotations[0], Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d& R = trajectory->rotations[1];
  EXPECT_LE((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(TumFormatTest, RejectsQuaternionFarFromUnit) {
  const auto result = Parse(TumLine("1") + "2 0 0 0 0 0 0 0.5\n", TrajectoryFormat::kTum);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(BeginsWith(MessageOf(result), "traj.txt:2: quaternion norm 0.5 is too far from 1"));
  EXPECT_TRUE(Contains(MessageOf(Parse("0 0 0 0 0 0 0 1.011\n", TrajectoryFormat::kTum)),
                       "traj.txt:1: quaternion norm 1.011"));
  EXPECT_TRUE(Contains(MessageOf(Parse("0 0 0 0 0 0 0 0\n", TrajectoryFormat::kTum)),
                       "traj.txt:1: quaternion norm 0 "));
  EXPECT_TRUE(Contains(MessageOf(Parse("0 0 0 0 1e300 1e300 0 0\n", TrajectoryFormat::kTum)),
                       "traj.txt:1: quaternion norm inf"));
}

TEST(TumFormatTest, RejectsWrongColumnCount) {
  EXPECT_EQ(MessageOf(Parse(TumLine("1") + "2 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:2: expected 8 columns, found 7");
  EXPECT_EQ(MessageOf(Parse("# c\n2 0 0 0 0 0 0 1 9\n", TrajectoryFormat::kTum)),
            "traj.txt:2: expected 8 columns, found 9");
}

TEST(TumFormatTest, RejectsNonNumericTokenNamingTheColumn) {
  EXPECT_EQ(MessageOf(Parse(TumLine("1") + "2 0 x 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:2: column 3 (ty): \"x\" is not a number");
  EXPECT_EQ(MessageOf(Parse("abc 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 1 (t): \"abc\" is not a number");
  EXPECT_EQ(MessageOf(Parse("1 0 0 0 0 0 0 1,0\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 8 (qw): \"1,0\" is not a number");
}

TEST(TumFormatTest, RejectsNonFiniteValues) {
  EXPECT_EQ(MessageOf(Parse("1 nan 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 2 (tx): \"nan\" is not finite");
  EXPECT_EQ(MessageOf(Parse("1 0 0 0 0 0 0 -inf\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 8 (qw): \"-inf\" is not finite");
  EXPECT_EQ(MessageOf(Parse("inf 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 1 (t): \"inf\" is not finite");
  EXPECT_EQ(MessageOf(Parse("1 1e999 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 2 (tx): \"1e999\" is out of range");
}

TEST(TumFormatTest, RejectsTokensWithTrailingJunk) {
  EXPECT_EQ(MessageOf(Parse("1 0 1.5x 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 3 (ty): \"1.5x\" is not a number");
  EXPECT_EQ(MessageOf(Parse("1 0 nanx 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 3 (ty): \"nanx\" is not a number");
  EXPECT_EQ(MessageOf(Parse("1.5e 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 1 (t): \"1.5e\" is not a number");
  EXPECT_EQ(MessageOf(Parse("0x1 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 1 (t): \"0x1\" is not a number");
}

TEST(TumFormatTest, AcceptsLeadingPlusSigns) {
  const auto trajectory = Parse("+1.5 +2 -3 +4e-1 0 0 0 +1\n", TrajectoryFormat::kTum);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_EQ(trajectory->stamps_ns[0], 1'500'000'000);
  EXPECT_EQ(trajectory->positions[0], Eigen::Vector3d(2, -3, 0.4));
  EXPECT_EQ(MessageOf(Parse("1 +-2 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 2 (tx): \"+-2\" is not a number");
}

TEST(TumFormatTest, ReadsEveryDecimalAsStrtodDoes) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> digit(0, 9);
  std::uniform_int_distribution<int> length(1, 24);
  std::string content;
  std::vector<double> expected;
  for (int i = 0; i < 3000; ++i) {
    std::string number = i % 2 ? "-" : "";
    const int digits = length(rng);
    const int point = std::uniform_int_distribution<int>(0, digits)(rng);
    for (int d = 0; d < digits; ++d) {
      if (d == point) number += '.';
      number += static_cast<char>('0' + digit(rng));
    }
    if (i % 3 == 0)
      number += "e" + std::to_string(std::uniform_int_distribution<int>(-30, 30)(rng));
    expected.push_back(std::strtod(number.c_str(), nullptr));
    content += std::to_string(i + 1) + " " + number + " 0 0 0 0 0 1\n";
  }
  const auto trajectory = Parse(content, TrajectoryFormat::kTum);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  for (size_t i = 0; i < expected.size(); ++i) {
    ASSERT_EQ(trajectory->positions[i].x(), expected[i]) << "line " << i + 1;
  }
}

TEST(TumFormatTest, ReadsValuesBelowDoubleRangeAsZero) {
  const auto trajectory = Parse("1 1e-400 -1e-400 +2 0 0 0 1\n", TrajectoryFormat::kTum);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_EQ(trajectory->positions[0], Eigen::Vector3d(0, 0, 2));
}

TEST(TumFormatTest, RejectsStampOverflowingInt64) {
  EXPECT_EQ(MessageOf(Parse("1e10 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum)),
            "traj.txt:1: column 1 (t): \"1e10\" does not fit int64 nanoseconds");
}

TEST(TumFormatTest, RejectsStampThatRepeats) {
  EXPECT_EQ(MessageOf(Parse(TumLine("1") + "# c\n" + TumLine("1.0"), TrajectoryFormat::kTum)),
            "traj.txt:3: timestamp 1.000000000 s is not after the previous one, "
            "1.000000000 s (line 1): a repeated stamp; pass --allow-repeated-stamps (CLI) or "
            "allow_repeated_stamps (upload) to keep such poses as evo does");
}

TEST(TumFormatTest, KeepsARepeatedStampOnlyWhenAsked) {
  const std::string text = TumLine("1") + TumLine("1.0") + TumLine("2");
  const auto kept = ParseTrajectory(text, TrajectoryFormat::kTum, "traj.txt",
                                    ReadOptions{.allow_repeated_stamps = true});
  ASSERT_TRUE(kept.ok()) << kept.status();
  EXPECT_EQ(kept->stamps_ns, (std::vector<int64_t>{1'000'000'000, 1'000'000'000, 2'000'000'000}));
  // Backwards is never allowed.
  EXPECT_FALSE(ParseTrajectory(TumLine("2") + TumLine("1"), TrajectoryFormat::kTum, "traj.txt",
                               ReadOptions{.allow_repeated_stamps = true})
                   .ok());
}

TEST(TumFormatTest, RejectsStampThatGoesBackwards) {
  EXPECT_EQ(MessageOf(Parse(TumLine("1") + TumLine("2") + TumLine("1.5"), TrajectoryFormat::kTum)),
            "traj.txt:3: timestamp 1.500000000 s is not after the previous one, "
            "2.000000000 s (line 2)");
}

TEST(TumFormatTest, KeepsStampsOneNanosecondApart) {
  // As doubles both stamps would be the same number.
  const auto trajectory = Parse(TumLine("1305031102.175300000") + TumLine("1305031102.175300001"),
                                TrajectoryFormat::kTum);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_EQ(trajectory->stamps_ns[1] - trajectory->stamps_ns[0], 1);
}

TEST(TumFormatTest, RejectsFileWithoutPoses) {
  EXPECT_EQ(MessageOf(Parse("", TrajectoryFormat::kTum)), "traj.txt: no poses");
  EXPECT_EQ(MessageOf(Parse("# a\n\n  \r\n# b", TrajectoryFormat::kTum)), "traj.txt: no poses");
  EXPECT_EQ(MessageOf(Parse("", TrajectoryFormat::kAuto)), "traj.txt: no poses");
}

TEST(TumFormatTest, AcceptsCrlfLineEnds) {
  const auto trajectory =
      Parse("# c\r\n1 0 0 0 0 0 0 1\r\n\r\n2 0 0 3.5 0 0 0 1\r\n", TrajectoryFormat::kTum);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  ASSERT_EQ(trajectory->size(), 2u);
  EXPECT_EQ(trajectory->positions[1].z(), 3.5);
  EXPECT_EQ(MessageOf(Parse("1 0 0 0 0 0 0 1\r\n2 0 0 0 0 0 1\r\n", TrajectoryFormat::kTum)),
            "traj.txt:2: expected 8 columns, found 7");
}

TEST(TumFormatTest, AcceptsMissingTrailingNewlineAndByteOrderMark) {
  const auto trajectory = Parse(
      "\xEF\xBB\xBF"
      "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1",
      TrajectoryFormat::kTum);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_EQ(trajectory->size(), 2u);
}

TEST(TumFormatTest, CountsLinesAcrossCommentsAndCrlf) {
  std::string content = "# header\r\n\r\n";
  for (int i = 1; i <= 997; ++i) content += std::to_string(i) + " 0 0 0 0 0 0 1\r\n";
  content += "1000 0 0 0 0 0 0\r\n";  // line 1000
  EXPECT_EQ(MessageOf(Parse(content, TrajectoryFormat::kTum)),
            "traj.txt:1000: expected 8 columns, found 7");
}

TEST(TumFormatTest, NeverReturnsAPartialTrajectory) {
  const auto result = Parse(TumLine("1") + TumLine("2") + "3 0 0 0 0 0 0 y\n" + TumLine("4"),
                            TrajectoryFormat::kTum);
  EXPECT_FALSE(result.ok());
}

TEST(TumFormatTest, QuotesGarbageTokensEscapedAndShort) {
  const std::string message =
      MessageOf(Parse(std::string("1 0 0 \x01\xff") + std::string(10'000, 'z') + " 0 0 0 1\n",
                      TrajectoryFormat::kTum));
  EXPECT_TRUE(BeginsWith(message, "traj.txt:1: column 4 (tz): \"\\x01\\xffzzz"));
  EXPECT_TRUE(Contains(message, "...\" is not a number"));
  EXPECT_LT(message.size(), 200u);
}

TEST(TumFormatTest, SurvivesHugeLines) {
  EXPECT_EQ(MessageOf(Parse(std::string(1'000'000, 'x'), TrajectoryFormat::kTum)),
            "traj.txt:1: expected 8 columns, found 1");
  const std::string huge_stamp = std::string(200'000, '9') + " 0 0 0 0 0 0 1\n";
  const std::string message = MessageOf(Parse(huge_stamp, TrajectoryFormat::kTum));
  EXPECT_TRUE(Contains(message, "does not fit int64 nanoseconds"));
  EXPECT_LT(message.size(), 200u);
  EXPECT_EQ(MessageOf(Parse(std::string(100'000, ' ') + "1 2\n", TrajectoryFormat::kAuto)),
            "traj.txt:1: cannot tell the format: found 2 columns, expected 8 (TUM), 12 (KITTI) "
            "or a comma-separated EuRoC line");
}

TEST(TrajectoryFormatTest, SurvivesBinaryGarbage) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(0, 3000);
  for (int round = 0; round < 300; ++round) {
    std::string content(static_cast<size_t>(length(rng)), '\0');
    for (char& c : content) c = static_cast<char>(byte(rng));
    for (const TrajectoryFormat format : {TrajectoryFormat::kAuto, TrajectoryFormat::kTum,
                                          TrajectoryFormat::kKitti, TrajectoryFormat::kEuroc}) {
      const auto result = Parse(content, format);
      if (result.ok()) {
        EXPECT_EQ(result->rotations.size(), result->size());
      } else {
        EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
        EXPECT_FALSE(Contains(MessageOf(result), "malformed line")) << MessageOf(result);
      }
    }
  }
}

// Lines of near-miss tokens: whatever the fast path refuses, the diagnosis
// must name a column or a count ("malformed line" means the two disagree).
TEST(TrajectoryFormatTest, EveryRefusedLineGetsAReason) {
  const std::vector<std::string> tokens = {
      "1",    "-0.5",         "+2", "1e-400", "1e400", "nan", "-inf", "1,0", "",
      "x",    "1.5e",         ".",  "+-1",    "0x1",   "1.",  ".5",   "1e5", "9223372036.854775808",
      "\x01", "1.0000000005", "0",  "1.2.3"};
  const std::vector<std::string> separators = {" ", "\t", ",", " , ", "  ", ",,", "\r"};
  std::mt19937_64 rng(13);
  std::uniform_int_distribution<size_t> pick_token(0, tokens.size() - 1);
  std::uniform_int_distribution<size_t> pick_separator(0, separators.size() - 1);
  std::uniform_int_distribution<int> columns(6, 14);
  for (int round = 0; round < 3000; ++round) {
    std::string line;
    const int n = columns(rng);
    for (int c = 0; c < n; ++c) {
      if (c > 0) line += separators[pick_separator(rng)];
      line += tokens[pick_token(rng)];
    }
    for (const TrajectoryFormat format :
         {TrajectoryFormat::kTum, TrajectoryFormat::kKitti, TrajectoryFormat::kEuroc}) {
      const auto result = Parse(line, format);
      if (!result.ok()) {
        EXPECT_TRUE(BeginsWith(MessageOf(result), "traj.txt:1: ")) << line;
        EXPECT_FALSE(Contains(MessageOf(result), "malformed line")) << line;
      }
    }
  }
}

// ---------------------------------------------------------------------------
// KITTI

TEST(KittiFormatTest, ParsesRowMajorPosesWithoutStamps) {
  const auto trajectory = Parse("0 -1 0 10 1 0 0 20 0 0 1 30\n", TrajectoryFormat::kKitti);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_FALSE(trajectory->has_stamps());
  EXPECT_EQ(trajectory->positions[0], Eigen::Vector3d(10, 20, 30));
  EXPECT_EQ(trajectory->rotations[0], RotZ90());
}

TEST(KittiFormatTest, KeepsRotationUnprojected) {
  const auto trajectory =
      Parse("1.000001 0 0 0 0 0.999999 1e-4 0 0 0 1 0\n", TrajectoryFormat::kKitti);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_EQ(trajectory->rotations[0](0, 0), 1.000001);
  EXPECT_EQ(trajectory->rotations[0](1, 1), 0.999999);
  EXPECT_EQ(trajectory->rotations[0](1, 2), 1e-4);
}

TEST(KittiFormatTest, RejectsMatrixFarFromRotation) {
  const std::string message = MessageOf(
      Parse("1 0 0 0 0 1 0 0 0 0 1 0\n1.1 0 0 0 0 1 0 0 0 0 1 0\n", TrajectoryFormat::kKitti));
  EXPECT_TRUE(BeginsWith(message,
                         "traj.txt:2: rotation is not a rotation matrix: "
                         "max |R^T R - I| = 0.21"));
}

TEST(KittiFormatTest, RejectsReflection) {
  EXPECT_TRUE(Contains(MessageOf(Parse("1 0 0 0 0 1 0 0 0 0 -1 0\n", TrajectoryFormat::kKitti)),
                       "traj.txt:1: rotation is not a rotation matrix: max |R^T R - I| = 0 "));
  EXPECT_TRUE(
      Contains(MessageOf(Parse("1e300 0 0 0 0 1e300 0 0 0 0 1e300 0\n", TrajectoryFormat::kKitti)),
               "max |R^T R - I| = inf"));
}

TEST(KittiFormatTest, RejectsWrongColumnCount) {
  EXPECT_EQ(MessageOf(Parse("1 0 0 0 0 1 0 0 0 0 1\n", TrajectoryFormat::kKitti)),
            "traj.txt:1: expected 12 columns, found 11");
  EXPECT_EQ(MessageOf(Parse("1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0 5\n",
                            TrajectoryFormat::kKitti)),
            "traj.txt:2: expected 12 columns, found 13");
}

TEST(KittiFormatTest, RejectsNonNumericTokenNamingTheColumn) {
  EXPECT_EQ(MessageOf(Parse("\n1 0 0 a 0 1 0 0 0 0 1 0\n", TrajectoryFormat::kKitti)),
            "traj.txt:2: column 4 (tx): \"a\" is not a number");
  EXPECT_EQ(MessageOf(Parse("1 0 0 0 0 1 0 0 0 0 nan 0\n", TrajectoryFormat::kKitti)),
            "traj.txt:1: column 11 (r33): \"nan\" is not finite");
}

TEST(KittiFormatTest, RejectsFileWithoutPoses) {
  EXPECT_EQ(MessageOf(Parse("\n\n", TrajectoryFormat::kKitti)), "traj.txt: no poses");
}

// ---------------------------------------------------------------------------
// EuRoC

TEST(EurocFormatTest, ParsesQuaternionWithWFirstAndIgnoresExtraColumns) {
  const auto trajectory = Parse(
      "#timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x\n"
      "1403715524907143168,0.5,1.5,-2,0,1,0,0,9,9,anything\n",
      TrajectoryFormat::kEuroc);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_EQ(trajectory->stamps_ns[0], 1'403'715'524'907'143'168);
  EXPECT_EQ(trajectory->positions[0], Eigen::Vector3d(0.5, 1.5, -2));
  // q_x = 1: half a turn about x.
  EXPECT_LE(MaxAbsDiff(trajectory->rotations[0], Eigen::Vector3d(1, -1, -1).asDiagonal()), 1e-15);
}

TEST(EurocFormatTest, AcceptsSpacesAroundCommasAndCrlf) {
  const auto trajectory =
      Parse("# h\r\n1, 0 ,0,\t0 , 1,0,0,0\r\n2 ,1,2,3,1,0,0,0", TrajectoryFormat::kEuroc);
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  EXPECT_EQ(trajectory->stamps_ns, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(trajectory->positions[1], Eigen::Vector3d(1, 2, 3));
}

TEST(EurocFormatTest, RejectsTooFewColumns) {
  EXPECT_EQ(MessageOf(Parse("#h\n1,0,0,0,1,0,0\n", TrajectoryFormat::kEuroc)),
            "traj.txt:2: expected at least 8 columns, found 7");
}

TEST(EurocFormatTest, RejectsNonIntegerStamp) {
  EXPECT_EQ(MessageOf(Parse("1.5,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc)),
            "traj.txt:1: column 1 (timestamp): \"1.5\" is not an integer");
  EXPECT_EQ(MessageOf(Parse("99999999999999999999,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc)),
            "traj.txt:1: column 1 (timestamp): \"99999999999999999999\" is out of int64 range");
}

TEST(EurocFormatTest, RejectsEmptyAndNonNumericFields) {
  EXPECT_EQ(MessageOf(Parse("1,,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc)),
            "traj.txt:1: column 2 (p_x): \"\" is not a number");
  EXPECT_EQ(MessageOf(Parse("1,0,0,0,1,0,0,\n", TrajectoryFormat::kEuroc)),
            "traj.txt:1: column 8 (q_z): \"\" is not a number");
  EXPECT_EQ(MessageOf(Parse("1,0.5 7,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc)),
            "traj.txt:1: column 2 (p_x): \"0.5 7\" is not a number");
  EXPECT_EQ(MessageOf(Parse("1,0,0,0,1,0,0,zz\n", TrajectoryFormat::kEuroc)),
            "traj.txt:1: column 8 (q_z): \"zz\" is not a number");
}

TEST(EurocFormatTest, RejectsQuaternionFarFromUnit) {
  EXPECT_TRUE(
      BeginsWith(MessageOf(Parse("1,0,0,0,1,0,0,0\n2,0,0,0,2,0,0,0\n", TrajectoryFormat::kEuroc)),
                 "traj.txt:2: quaternion norm 2 is too far from 1"));
}

TEST(EurocFormatTest, RejectsStampsThatDoNotIncrease) {
  EXPECT_EQ(MessageOf(Parse("10,0,0,0,1,0,0,0\n5,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc)),
            "traj.txt:2: timestamp 5 ns is not after the previous one, 10 ns (line 1)");
  EXPECT_EQ(MessageOf(Parse("#h\n10,0,0,0,1,0,0,0\n10,0,0,0,1,0,0,0\n", TrajectoryFormat::kEuroc)),
            "traj.txt:3: timestamp 10 ns is not after the previous one, 10 ns (line 2): a "
            "repeated stamp; pass --allow-repeated-stamps (CLI) or allow_repeated_stamps "
            "(upload) to keep such poses as evo does");
}

TEST(EurocFormatTest, RejectsFileWithOnlyAHeader) {
  EXPECT_EQ(MessageOf(Parse("#timestamp,p_x\n", TrajectoryFormat::kEuroc)), "traj.txt: no poses");
}

// ---------------------------------------------------------------------------
// Writers and round trips

TEST(TrajectoryWriterTest, WritesTumWithExactDecimalSeconds) {
  Trajectory trajectory;
  trajectory.stamps_ns = {1'305'031'102'175'304'000};
  trajectory.positions = {Eigen::Vector3d(1.5, -2, 0.1)};
  trajectory.rotations = {Eigen::Matrix3d::Identity()};
  EXPECT_EQ(*FormatTrajectory(trajectory, TrajectoryFormat::kTum),
            "1305031102.175304000 1.5 -2 0.1 0 0 0 1\n");
  EXPECT_EQ(*FormatTrajectory(trajectory, TrajectoryFormat::kAuto),
            "1305031102.175304000 1.5 -2 0.1 0 0 0 1\n");
}

TEST(TrajectoryWriterTest, WritesKittiRowMajor) {
  Trajectory trajectory;
  trajectory.positions = {Eigen::Vector3d(1, 2, 3.25)};
  trajectory.rotations = {RotZ90()};
  EXPECT_EQ(*FormatTrajectory(trajectory, TrajectoryFormat::kKitti),
            "0 -1 0 1 1 0 0 2 0 0 1 3.25\n");
  EXPECT_EQ(*FormatTrajectory(trajectory, TrajectoryFormat::kAuto),
            "0 -1 0 1 1 0 0 2 0 0 1 3.25\n");
}

TEST(TrajectoryWriterTest, WritesEurocHeaderAndIntegerStamps) {
  Trajectory trajectory;
  trajectory.stamps_ns = {5, 1'403'715'524'907'143'168};
  trajectory.positions = {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, 0)};
  trajectory.rotations = {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()};
  EXPECT_EQ(*FormatTrajectory(trajectory, TrajectoryFormat::kEuroc),
            "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],"
            "q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n"
            "5,1,2,3,1,0,0,0\n"
            "1403715524907143168,0,0,0,1,0,0,0\n");
}

TEST(TrajectoryWriterTest, FailsForTumAndEurocWithoutStamps) {
  const Trajectory trajectory = RandomTrajectory(3, /*with_stamps=*/false, 1);
  EXPECT_EQ(FormatTrajectory(trajectory, TrajectoryFormat::kTum).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatTrajectory(trajectory, TrajectoryFormat::kEuroc).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(FormatTrajectory(trajectory, TrajectoryFormat::kKitti).ok());
}

TEST(TrajectoryWriterTest, RejectsTrajectoriesItCouldNotReadBack) {
  const Trajectory good = RandomTrajectory(3, /*with_stamps=*/true, 2);
  EXPECT_FALSE(FormatTrajectory(Trajectory{}, TrajectoryFormat::kKitti).ok());

  Trajectory short_rotations = good;
  short_rotations.rotations.pop_back();
  EXPECT_TRUE(Contains(MessageOf(FormatTrajectory(short_rotations, TrajectoryFormat::kTum)),
                       "3 positions but 2 rotations"));

  Trajectory short_stamps = good;
  short_stamps.stamps_ns.pop_back();
  EXPECT_TRUE(Contains(MessageOf(FormatTrajectory(short_stamps, TrajectoryFormat::kTum)),
                       "3 poses but 2 stamps"));

  Trajectory not_finite = good;
  not_finite.positions[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(MessageOf(FormatTrajectory(not_finite, TrajectoryFormat::kKitti)),
            "pose 1 is not finite");

  Trajectory scaled = good;
  scaled.rotations[2] *= 2;
  EXPECT_TRUE(BeginsWith(MessageOf(FormatTrajectory(scaled, TrajectoryFormat::kKitti)),
                         "pose 2: rotation is not a rotation matrix"));

  Trajectory backwards = good;
  backwards.stamps_ns[2] = backwards.stamps_ns[1] - 1;
  EXPECT_TRUE(
      BeginsWith(MessageOf(FormatTrajectory(backwards, TrajectoryFormat::kEuroc)), "stamp 2 ("));
}

TEST(TrajectoryRoundTripTest, TumReproducesStampsAndPositionsExactly) {
  const Trajectory original = RandomTrajectory(2000, /*with_stamps=*/true, 3);
  const auto text = FormatTrajectory(original, TrajectoryFormat::kTum);
  ASSERT_TRUE(text.ok()) << text.status();
  const auto read = Parse(*text, TrajectoryFormat::kTum);
  ASSERT_TRUE(read.ok()) << read.status();
  ASSERT_EQ(read->size(), original.size());
  EXPECT_EQ(read->stamps_ns, original.stamps_ns);
  EXPECT_EQ(read->positions, original.positions);
  for (size_t i = 0; i < original.size(); ++i) {
    ASSERT_LE(MaxAbsDiff(read->rotations[i], original.rotations[i]), 1e-15) << "pose " << i;
  }
}

TEST(TrajectoryRoundTripTest, EurocReproducesStampsAndPositionsExactly) {
  const Trajectory original = RandomTrajectory(2000, /*with_stamps=*/true, 4);
  const auto text = FormatTrajectory(original, TrajectoryFormat::kEuroc);
  ASSERT_TRUE(text.ok()) << text.status();
  const auto read = Parse(*text, TrajectoryFormat::kAuto);
  ASSERT_TRUE(read.ok()) << read.status();
  ASSERT_EQ(read->size(), original.size());
  EXPECT_EQ(read->stamps_ns, original.stamps_ns);
  EXPECT_EQ(read->positions, original.positions);
  for (size_t i = 0; i < original.size(); ++i) {
    ASSERT_LE(MaxAbsDiff(read->rotations[i], original.rotations[i]), 1e-15) << "pose " << i;
  }
}

TEST(TrajectoryRoundTripTest, KittiReproducesMatricesBitExactly) {
  Trajectory original = RandomTrajectory(2000, /*with_stamps=*/false, 5);
  // Unprojected rotations, as real KITTI files hold, must survive as they are.
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> noise(-1e-4, 1e-4);
  for (Eigen::Matrix3d& R : original.rotations) {
    for (int k = 0; k < 9; ++k) R.data()[k] += noise(rng);
  }
  const auto text = FormatTrajectory(original, TrajectoryFormat::kKitti);
  ASSERT_TRUE(text.ok()) << text.status();
  const auto read = Parse(*text, TrajectoryFormat::kAuto);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_FALSE(read->has_stamps());
  EXPECT_EQ(read->positions, original.positions);
  EXPECT_EQ(read->rotations, original.rotations);
}

TEST(TrajectoryFileTest, WritesAndReadsBackAFile) {
  const Trajectory original = RandomTrajectory(50, /*with_stamps=*/true, 8);
  const std::string path = TempPath("formats_test_round_trip.tum");
  ASSERT_TRUE(WriteTrajectoryFile(path, original, TrajectoryFormat::kTum).ok());
  const auto read = ReadTrajectoryFile(path, TrajectoryFormat::kAuto);
  std::remove(path.c_str());
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->stamps_ns, original.stamps_ns);
  EXPECT_EQ(read->positions, original.positions);
}

TEST(TrajectoryFileTest, MissingFileIsNotFound) {
  const std::string path = TempPath("formats_test_no_such_file.txt");
  const auto read = ReadTrajectoryFile(path, TrajectoryFormat::kTum);
  EXPECT_EQ(read.status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(Contains(MessageOf(read), path));
}

TEST(TrajectoryFileTest, ReadingADirectoryFails) {
  const auto read = ReadTrajectoryFile(::testing::TempDir(), TrajectoryFormat::kAuto);
  EXPECT_FALSE(read.ok());
}

TEST(TrajectoryFileTest, ErrorsNameTheFilePath) {
  const std::string path = TempPath("formats_test_bad.txt");
  std::FILE* file = std::fopen(path.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  std::fputs("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", file);
  std::fclose(file);
  const auto read = ReadTrajectoryFile(path, TrajectoryFormat::kTum);
  std::remove(path.c_str());
  EXPECT_EQ(MessageOf(read), path + ":2: expected 8 columns, found 7");
}

TEST(TrajectoryFileTest, WriteIntoMissingDirectoryFails) {
  const Trajectory trajectory = RandomTrajectory(2, /*with_stamps=*/true, 9);
  const absl::Status status =
      WriteTrajectoryFile(TempPath("no_such_dir/x.tum"), trajectory, TrajectoryFormat::kTum);
  EXPECT_EQ(status.code(), absl::StatusCode::kNotFound);
}

// ---------------------------------------------------------------------------
// The shared evo test files

struct RealFile {
  const char* path;
  TrajectoryFormat format;
  size_t poses;
};

class RealTrajectoryFileTest : public ::testing::TestWithParam<RealFile> {};

TEST_P(RealTrajectoryFileTest, ReadsEveryPoseAndDetectsTheFormat) {
  const RealFile& file = GetParam();
  GTB_REQUIRE_SHARED_DATA(file.path);
  const std::string path = gtbench::testing::SharedDataPath(file.path).string();
  const auto explicit_format = ReadTrajectoryFile(path, file.format);
  ASSERT_TRUE(explicit_format.ok()) << explicit_format.status();
  EXPECT_EQ(explicit_format->size(), file.poses);
  EXPECT_EQ(explicit_format->has_stamps(), file.format != TrajectoryFormat::kKitti);
  const auto detected = ReadTrajectoryFile(path, TrajectoryFormat::kAuto);
  ASSERT_TRUE(detected.ok()) << detected.status();
  EXPECT_EQ(detected->size(), file.poses);
}

TEST_P(RealTrajectoryFileTest, RoundTripsThroughItsOwnFormat) {
  const RealFile& file = GetParam();
  GTB_REQUIRE_SHARED_DATA(file.path);
  const auto original =
      ReadTrajectoryFile(gtbench::testing::SharedDataPath(file.path).string(), file.format);
  ASSERT_TRUE(original.ok()) << original.status();
  const auto text = FormatTrajectory(*original, file.format);
  ASSERT_TRUE(text.ok()) << text.status();
  const auto read = Parse(*text, file.format);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->stamps_ns, original->stamps_ns);
  EXPECT_EQ(read->positions, original->positions);
  for (size_t i = 0; i < original->size(); ++i) {
    if (file.format == TrajectoryFormat::kKitti) {
      ASSERT_EQ(read->rotations[i], original->rotations[i]) << "pose " << i;
    } else {
      ASSERT_LE(MaxAbsDiff(read->rotations[i], original->rotations[i]), 1e-15) << "pose " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    EvoData, RealTrajectoryFileTest,
    ::testing::Values(
        RealFile{"trajectories/tum_rgbd/fr2_desk_ORB.txt", TrajectoryFormat::kTum, 2893},
        RealFile{"trajectories/tum_rgbd/fr2_desk_ORB_kf_mono.txt", TrajectoryFormat::kTum, 157},
        RealFile{"trajectories/tum_rgbd/freiburg1_xyz-groundtruth.txt", TrajectoryFormat::kTum,
                 3000},
        RealFile{"trajectories/tum_rgbd/freiburg1_xyz-rgbdslam.txt", TrajectoryFormat::kTum, 788},
        RealFile{"trajectories/tum_rgbd/freiburg1_xyz-rgbdslam_drift.txt", TrajectoryFormat::kTum,
                 788},
        RealFile{"trajectories/tum_rgbd/freiburg1_xyz-rgbdslam_drift_short.txt",
                 TrajectoryFormat::kTum, 40},
        RealFile{"trajectories/tum_rgbd/freiburg1_xyz-ORB_kf_mono.txt", TrajectoryFormat::kTum, 32},
        RealFile{"trajectories/kitti/KITTI_00_gt.txt", TrajectoryFormat::kKitti, 4541},
        RealFile{"trajectories/kitti/KITTI_00_ORB.txt", TrajectoryFormat::kKitti, 4541},
        RealFile{"trajectories/kitti/KITTI_00_SPTAM.txt", TrajectoryFormat::kKitti, 4541},
        RealFile{"trajectories/euroc/V102_groundtruth.csv", TrajectoryFormat::kEuroc, 16702},
        RealFile{"trajectories/misc/georeferenced.tum", TrajectoryFormat::kTum, 1000}),
    [](const ::testing::TestParamInfo<RealFile>& info) {
      std::string name = std::filesystem::path(info.param.path).filename().string();
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

absl::StatusOr<Trajectory> ReadShared(const std::string& relative, TrajectoryFormat format) {
  return ReadTrajectoryFile(gtbench::testing::SharedDataPath(relative).string(), format);
}

// Values below are copied from the files.

TEST(RealTrajectoryValuesTest, Freiburg1GroundTruthFirstAndLastPose) {
  const std::string file = "trajectories/tum_rgbd/freiburg1_xyz-groundtruth.txt";
  GTB_REQUIRE_SHARED_DATA(file);
  const auto t = ReadShared(file, TrajectoryFormat::kTum);
  ASSERT_TRUE(t.ok()) << t.status();
  // 1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986
  EXPECT_EQ(t->stamps_ns.front(), 1'305'031'098'665'900'000);
  EXPECT_EQ(t->positions.front(), Eigen::Vector3d(1.3563, 0.6305, 1.6380));
  // 1305031128.7555 1.2788 0.5813 1.4568 0.6649 0.6517 -0.2803 -0.2336
  EXPECT_EQ(t->stamps_ns.back(), 1'305'031'128'755'500'000);
  EXPECT_EQ(t->positions.back(), Eigen::Vector3d(1.2788, 0.5813, 1.4568));
  const Eigen::Matrix3d expected =
      Eigen::Quaterniond(-0.2336, 0.6649, 0.6517, -0.2803).normalized().toRotationMatrix();
  EXPECT_LE(MaxAbsDiff(t->rotations.back(), expected), 1e-15);
}

std::string ReadSharedText(const std::string& relative) {
  std::FILE* file = std::fopen(gtbench::testing::SharedDataPath(relative).c_str(), "rb");
  std::string text;
  if (file == nullptr) return text;
  char buffer[1 << 16];
  size_t read;
  while ((read = std::fread(buffer, 1, sizeof(buffer), file)) > 0) text.append(buffer, read);
  std::fclose(file);
  return text;
}

// The first `lines` lines of `text`.
std::string_view HeadLines(std::string_view text, size_t lines) {
  size_t end = 0;
  for (size_t i = 0; i < lines; ++i) {
    const size_t newline = text.find('\n', end);
    if (newline == std::string_view::npos) return text;
    end = newline + 1;
  }
  return text.substr(0, end);
}

// evo loads 20957 poses here because it does not check the stamps; line 10863
// repeats the stamp of line 10862 with a different pose, which our readers
// reject unless asked to keep repeats (formats.h).
TEST(RealTrajectoryValuesTest, Fr2DeskGroundTruthRepeatsAStampAtLine10863) {
  const std::string file = "trajectories/tum_rgbd/fr2_desk_groundtruth.txt";
  GTB_REQUIRE_SHARED_DATA(file);
  const std::string path = gtbench::testing::SharedDataPath(file).string();
  EXPECT_EQ(MessageOf(ReadTrajectoryFile(path, TrajectoryFormat::kAuto)),
            path +
                ":10863: timestamp 1311868229.576000000 s is not after the previous one, "
                "1311868229.576000000 s (line 10862): a repeated stamp; pass "
                "--allow-repeated-stamps (CLI) or allow_repeated_stamps (upload) to keep such "
                "poses as evo does");

  const auto whole = ReadTrajectoryFile(path, TrajectoryFormat::kAuto,
                                        ReadOptions{.allow_repeated_stamps = true});
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_EQ(whole->size(), 20957u);  // what evo loads

  const std::string text = ReadSharedText(file);
  const auto head = ParseTrajectory(HeadLines(text, 10862), TrajectoryFormat::kTum, file);
  ASSERT_TRUE(head.ok()) << head.status();
  EXPECT_EQ(head->size(), 10862u - 3u);  // three header comments
  // 1311868163.8697 -0.1357 -1.4217 1.4764 0.6453 -0.5498 0.3363 -0.4101
  EXPECT_EQ(head->stamps_ns.front(), 1'311'868'163'869'700'000);
  EXPECT_EQ(head->positions.front(), Eigen::Vector3d(-0.1357, -1.4217, 1.4764));
  // 1311868229.5760 1.4054 0.9615 1.3677 -0.0136 0.8959 -0.4384 0.0707
  EXPECT_EQ(head->stamps_ns.back(), 1'311'868'229'576'000'000);
  EXPECT_EQ(head->positions.back(), Eigen::Vector3d(1.4054, 0.9615, 1.3677));
}

// Same story as fr2_desk: evo counts 807 poses, line 433 repeats line 432.
TEST(RealTrajectoryValuesTest, V102EstimateStampsAreExactToTheNanosecond) {
  const std::string file = "trajectories/euroc/V102.txt";
  GTB_REQUIRE_SHARED_DATA(file);
  const std::string path = gtbench::testing::SharedDataPath(file).string();
  EXPECT_EQ(MessageOf(ReadTrajectoryFile(path, TrajectoryFormat::kTum)),
            path +
                ":433: timestamp 1403715572.212143183 s is not after the previous one, "
                "1403715572.212143183 s (line 432): a repeated stamp; pass "
                "--allow-repeated-stamps (CLI) or allow_repeated_stamps (upload) to keep such "
                "poses as evo does");

  const auto whole = ReadTrajectoryFile(path, TrajectoryFormat::kTum,
                                        ReadOptions{.allow_repeated_stamps = true});
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_EQ(whole->size(), 807u);  // what evo loads

  const std::string text = ReadSharedText(file);
  const auto head = ParseTrajectory(HeadLines(text, 432), TrajectoryFormat::kAuto, file);
  ASSERT_TRUE(head.ok()) << head.status();
  EXPECT_EQ(head->size(), 432u);
  // 1.403715529112143517e+09 -6.151000000000000217e-02 4.837999999999999939e-02 ...
  EXPECT_EQ(head->stamps_ns.front(), 1'403'715'529'112'143'517);
  EXPECT_EQ(head->positions.front().x(), -6.151000000000000217e-02);
  // 1.403715572212143183e+09 1.165640000000000009e+00 ...
  EXPECT_EQ(head->stamps_ns.back(), 1'403'715'572'212'143'183);
  EXPECT_EQ(head->positions.back().x(), 1.165640000000000009e+00);
}

TEST(RealTrajectoryValuesTest, V102GroundTruthCsvFirstAndLastPose) {
  const std::string file = "trajectories/euroc/V102_groundtruth.csv";
  GTB_REQUIRE_SHARED_DATA(file);
  const auto t = ReadShared(file, TrajectoryFormat::kEuroc);
  ASSERT_TRUE(t.ok()) << t.status();
  // 1403715524907143168,0.515356,1.996773,0.971104,0.161996,0.789985,-0.205376,0.554528,...
  EXPECT_EQ(t->stamps_ns.front(), 1'403'715'524'907'143'168);
  EXPECT_EQ(t->positions.front(), Eigen::Vector3d(0.515356, 1.996773, 0.971104));
  const Eigen::Matrix3d expected =
      Eigen::Quaterniond(0.161996, 0.789985, -0.205376, 0.554528).normalized().toRotationMatrix();
  EXPECT_LE(MaxAbsDiff(t->rotations.front(), expected), 1e-15);
  // 1403715608412143104,0.524978,1.987190,0.971496,...
  EXPECT_EQ(t->stamps_ns.back(), 1'403'715'608'412'143'104);
  EXPECT_EQ(t->positions.back(), Eigen::Vector3d(0.524978, 1.987190, 0.971496));
}

TEST(RealTrajectoryValuesTest, Kitti00GroundTruthFirstAndLastPose) {
  const std::string file = "trajectories/kitti/KITTI_00_gt.txt";
  GTB_REQUIRE_SHARED_DATA(file);
  const auto t = ReadShared(file, TrajectoryFormat::kKitti);
  ASSERT_TRUE(t.ok()) << t.status();
  // 1.000000e+00 9.043680e-12 2.326809e-11 5.551115e-17 9.043683e-12 1.000000e+00 ...
  EXPECT_EQ(t->rotations.front()(0, 1), 9.043680e-12);
  EXPECT_EQ(t->rotations.front()(1, 0), 9.043683e-12);
  EXPECT_EQ(t->rotations.front()(2, 2), 9.999999e-01);  // kept as read, not projected
  EXPECT_EQ(t->positions.front(), Eigen::Vector3d(5.551115e-17, 3.330669e-16, -4.440892e-16));
  // ... -5.583931e+00 ... -3.562758e+00 ... 9.696153e+01
  EXPECT_EQ(t->positions.back(), Eigen::Vector3d(-5.583931e+00, -3.562758e+00, 9.696153e+01));
  EXPECT_EQ(t->rotations.back()(2, 0), 4.588779e-02);
}

TEST(RealTrajectoryValuesTest, GeoreferencedTumKeepsLargeCoordinates) {
  const std::string file = "trajectories/misc/georeferenced.tum";
  GTB_REQUIRE_SHARED_DATA(file);
  const auto t = ReadShared(file, TrajectoryFormat::kAuto);
  ASSERT_TRUE(t.ok()) << t.status();
  // 1.706282470098386526e+09 4.580746042933629942e+05 5.429380172093272209e+06
  // 1.629059191997378946e+02 ...
  EXPECT_EQ(t->stamps_ns.front(), 1'706'282'470'098'386'526);
  EXPECT_EQ(t->positions.front(),
            Eigen::Vector3d(4.580746042933629942e+05, 5.429380172093272209e+06,
                            1.629059191997378946e+02));
}

TEST(RealTrajectoryValuesTest, KittiTimesFileIsNotATrajectory) {
  const std::string file = "trajectories/kitti/KITTI_00_gt_times.txt";
  GTB_REQUIRE_SHARED_DATA(file);
  const std::string path = gtbench::testing::SharedDataPath(file).string();
  EXPECT_TRUE(BeginsWith(MessageOf(ReadTrajectoryFile(path, TrajectoryFormat::kAuto)),
                         path + ":1: cannot tell the format: found 1 columns"));
  EXPECT_EQ(MessageOf(ReadTrajectoryFile(path, TrajectoryFormat::kKitti)),
            path + ":1: expected 12 columns, found 1");
}

}  // namespace
}  // namespace gtbench
