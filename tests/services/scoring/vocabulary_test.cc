// Every enum that crosses a boundary round-trips through its one vocabulary:
// name -> value -> name, value -> proto -> value, and every number the proto
// enum defines maps to a value (so a proto value added without its domain
// value fails here, not in production as "unknown").
#include <set>
#include <string>

#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include "common/auth/principal.h"
#include "common/trajectory/formats.h"
#include "gtbench/v1/auth.pb.h"
#include "gtbench/v1/scoring.pb.h"
#include "services/scoring/evaluate.h"
#include "services/scoring/model.h"

namespace gtbench {
namespace {

template <typename E, size_t N>
void ExpectRoundTrips(const Vocabulary<E, N>& vocabulary,
                      const google::protobuf::EnumDescriptor* proto) {
  SCOPED_TRACE(std::string(vocabulary.what));
  std::set<std::string_view> names;
  std::set<int> numbers;
  for (const auto& term : vocabulary.terms) {
    EXPECT_TRUE(names.insert(term.name).second) << "name twice: " << term.name;
    auto parsed = vocabulary.Parse(term.name);
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(*parsed, term.value);
    EXPECT_EQ(vocabulary.Name(term.value), term.name);
    if (term.proto == 0) {
      EXPECT_EQ(vocabulary.unspecified, std::optional<E>(term.value))
          << term.name << " has no proto number, so it must be what UNSPECIFIED means";
      continue;
    }
    EXPECT_TRUE(numbers.insert(term.proto).second) << "number twice: " << term.proto;
    EXPECT_NE(proto->FindValueByNumber(term.proto), nullptr)
        << term.name << " = " << term.proto << " is not a value of " << proto->full_name();
    auto back = vocabulary.FromProto(term.proto, "field");
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(*back, term.value);
  }
  for (int i = 0; i < proto->value_count(); ++i) {
    const int number = proto->value(i)->number();
    auto value = vocabulary.FromProto(number, "field");
    if (number == 0) {
      EXPECT_EQ(value.ok(), vocabulary.unspecified.has_value()) << proto->value(i)->name();
      continue;
    }
    ASSERT_TRUE(value.ok()) << proto->value(i)->name() << " has no domain value";
    EXPECT_EQ(vocabulary.ToProto(*value), number) << proto->value(i)->name();
  }
  auto unknown = vocabulary.FromProto(9999, "spec.field");
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(unknown.status().message().rfind("spec.field: ", 0), 0u);
  auto bad_name = vocabulary.Parse("no-such-name\x1b[2J");
  EXPECT_EQ(bad_name.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(bad_name.status().message().find('\x1b'), std::string_view::npos);
}

TEST(VocabularyTest, Roles) { ExpectRoundTrips(kRoles, v1::Role_descriptor()); }
TEST(VocabularyTest, TrajectoryFormats) {
  ExpectRoundTrips(kTrajectoryFormats, v1::TrajectoryFormat_descriptor());
}
TEST(VocabularyTest, Metrics) { ExpectRoundTrips(kMetricKinds, v1::Metric_descriptor()); }
TEST(VocabularyTest, PoseRelations) {
  ExpectRoundTrips(kPoseRelations, v1::PoseRelation_descriptor());
}
TEST(VocabularyTest, Alignments) { ExpectRoundTrips(kAlignmentModes, v1::Alignment_descriptor()); }
TEST(VocabularyTest, DeltaUnits) { ExpectRoundTrips(kDeltaUnits, v1::DeltaUnit_descriptor()); }
TEST(VocabularyTest, Statistics) { ExpectRoundTrips(kStatistics, v1::Statistic_descriptor()); }
TEST(VocabularyTest, RowPolicies) { ExpectRoundTrips(kRowPolicies, v1::RowPolicy_descriptor()); }
TEST(VocabularyTest, SubmissionStates) {
  ExpectRoundTrips(kSubmissionStates, v1::SubmissionState_descriptor());
}

TEST(VocabularyTest, ErrorsNameTheChoices) {
  auto parsed = kAlignmentModes.Parse("se4");
  EXPECT_EQ(parsed.status().message(),
            "unknown alignment \"se4\" (one of: none, se3, sim3, posyaw)");
  auto missing = kMetricKinds.FromProto(0, "benchmark.metrics[0].metric");
  EXPECT_EQ(missing.status().message(), "benchmark.metrics[0].metric: a metric is required");
}

}  // namespace
}  // namespace gtbench
