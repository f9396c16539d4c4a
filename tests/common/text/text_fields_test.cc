// FieldCursor reads short decimals itself, other doubles with fast_float
// inline, and falls back to std::from_chars (ParseDoublePrefix) for what
// fast_float cannot classify; stamps likewise, plain ones itself and others
// with ParseDecimalSecondsPrefix. Every path must read every field alike, to
// the bit, stopping at the same byte.
#include "common/text/text_fields.h"

#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace gtbench::text {
namespace {

// What the cursor makes of `field`: ok, the value's bits, where it stopped
// (its accepting a field means it stopped at the field's end).
struct Read {
  bool ok;
  uint64_t bits;
};

Read ViaCursor(const std::string& field) {
  FieldCursor cursor(field, Separator::kWhitespace);
  double value = 0;
  const bool ok = cursor.NextDouble(&value) && cursor.AtEnd();
  return {ok, ok ? std::bit_cast<uint64_t>(value) : 0};
}

Read ViaFromChars(const std::string& field) {
  double value = 0;
  const char* end = field.data() + field.size();
  const ParsedNumber parsed = ParseDoublePrefix(field.data(), end, &value);
  const bool ok = parsed.error == NumberError::kNone && parsed.next == end;
  return {ok, ok ? std::bit_cast<uint64_t>(value) : 0};
}

void ExpectSameRead(const std::string& field) {
  const Read fast = ViaCursor(field);
  const Read slow = ViaFromChars(field);
  EXPECT_EQ(fast.ok, slow.ok) << '"' << field << '"';
  EXPECT_EQ(fast.bits, slow.bits) << '"' << field << '"';
}

TEST(FieldCursorTest, ReadsEdgeCaseDoublesAsFromCharsDoes) {
  for (const char* field :
       {"0", "-0", "+0", "0.0", "-0.0e5", "1e-400", "-1e-400", "4.9406564584124654e-324",
        "2.4703282292062327e-324", "2.4703282292062328e-324", "2.2250738585072011e-308",
        "2.2250738585072014e-308", "1.7976931348623157e308", "1.7976931348623159e308", "1e309",
        "-1e309", "inf", "-inf", "nan", "1e", "1e+", "1.", ".5", "-.5", "+-1", "++1", "0x10",
        "1.5e-3x", "9007199254740993", "123456789012345678901234567890",
        "0.1000000000000000055511151231257827", "1e22", "1e23", "-2.5e-5"}) {
    ExpectSameRead(field);
  }
}

TEST(FieldCursorTest, ReadsRandomDoublesAsFromCharsDoes) {
  std::mt19937_64 rng(99);
  char buffer[64];
  for (int i = 0; i < 20000; ++i) {
    const double value = std::bit_cast<double>(rng());
    // Shortest, and with more digits than a double holds.
    const auto shortest = std::to_chars(buffer, buffer + sizeof(buffer), value);
    ExpectSameRead(std::string(buffer, shortest.ptr));
    std::snprintf(buffer, sizeof(buffer), "%.25e", value);
    ExpectSameRead(buffer);
    // Plain decimals as trajectory files hold them.
    std::snprintf(buffer, sizeof(buffer), "%.*f", static_cast<int>(rng() % 12),
                  static_cast<double>(static_cast<int64_t>(rng() % 2'000'001) - 1'000'000) / 997);
    ExpectSameRead(buffer);
  }
}

// Every digit count and point position the short path takes, and the
// 16-digit ones it hands on, with signs and leading zeros.
TEST(FieldCursorTest, ReadsShortDecimalsAsFromCharsDoes) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200000; ++i) {
    const int digits = 1 + static_cast<int>(rng() % 17);
    std::string field = rng() % 2 ? "-" : "";
    std::string number;
    for (int d = 0; d < digits; ++d) number += static_cast<char>('0' + rng() % 10);
    const size_t point = rng() % (number.size() + 1);
    if (point > 0 && rng() % 4 != 0) number.insert(point, ".");
    ExpectSameRead(field + number);
  }
  for (const char* field : {"1.", "-1.", "0.", "-0", "000000000000001.5", "0.000000000000001",
                            "999999999999999", "9999999999999999", "0.123456789012345",
                            "0.1234567890123456", "-0.000501930", "1.000000000"}) {
    ExpectSameRead(field);
  }
}

int64_t StampViaCursor(const std::string& field, bool* ok) {
  FieldCursor cursor(field, Separator::kWhitespace);
  int64_t ns = 0;
  *ok = cursor.NextSecondsToNs(&ns) && cursor.AtEnd();
  return *ok ? ns : 0;
}

int64_t StampViaGeneral(const std::string& field, bool* ok) {
  const char* next = nullptr;
  auto ns = ParseDecimalSecondsPrefix(field.data(), field.data() + field.size(), &next);
  *ok = ns.ok() && next == field.data() + field.size();
  return *ok ? *ns : 0;
}

TEST(FieldCursorTest, ReadsStampsAsTheGeneralParserDoes) {
  std::mt19937_64 rng(11);
  std::vector<std::string> fields = {"1311868163.8697", "0", "0.", "1.000000000", "1.0000000001",
                                     "9223372035.999999999", "9223372036", "9223372036.854775807",
                                     "99999999999", "00000000001.5", "1e9", "1.5E3", "-1.5",
                                     "+2", ".5", "1..2"};
  for (int i = 0; i < 100000; ++i) {
    std::string field;
    const int int_digits = 1 + static_cast<int>(rng() % 12);
    for (int d = 0; d < int_digits; ++d) field += static_cast<char>('0' + rng() % 10);
    if (rng() % 3 != 0) {
      field += '.';
      const int decimals = static_cast<int>(rng() % 12);
      for (int d = 0; d < decimals; ++d) field += static_cast<char>('0' + rng() % 10);
    }
    fields.push_back(field);
  }
  for (const std::string& field : fields) {
    bool cursor_ok = false, general_ok = false;
    const int64_t cursor_ns = StampViaCursor(field, &cursor_ok);
    const int64_t general_ns = StampViaGeneral(field, &general_ok);
    EXPECT_EQ(cursor_ok, general_ok) << field;
    EXPECT_EQ(cursor_ns, general_ns) << field;
  }
}

}  // namespace
}  // namespace gtbench::text

namespace gtbench::text {
namespace {

TEST(ParseNumberListTest, ReadsCommasWhitespaceAndMatrixRows) {
  auto matrix = ParseNumberList("1 0 0 0.5\n0,1,0,-2\r\n0\t0 1 +3e-1\n0 0 0 1\n");
  ASSERT_TRUE(matrix.ok()) << matrix.status();
  ASSERT_EQ(matrix->size(), 16u);
  EXPECT_EQ((*matrix)[3], 0.5);
  EXPECT_EQ((*matrix)[7], -2.0);
  EXPECT_EQ((*matrix)[11], 0.3);
  EXPECT_EQ(ParseNumberList("2.5,1.0")->size(), 2u);
  EXPECT_TRUE(ParseNumberList(" , \n")->empty());
}

TEST(ParseNumberListTest, NamesTheFirstTokenThatIsNotAFiniteNumber) {
  for (const char* bad : {"1,inf", "nan", "1 2x", "1e999", "--1", "0x10"}) {
    auto parsed = ParseNumberList(bad);
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(parsed.status().message().find("is not a finite number"), std::string_view::npos)
        << parsed.status();
  }
  EXPECT_NE(ParseNumberList("1 2x").status().message().find("\"2x\""), std::string_view::npos);
  // A control character is no separator; a 1 MiB token is named in a few
  // dozen bytes, not echoed whole.
  EXPECT_FALSE(ParseNumberList("1\x01 2").ok());
  const std::string huge(1 << 20, '7');
  auto long_token = ParseNumberList("1, " + huge + "x");
  ASSERT_FALSE(long_token.ok());
  EXPECT_LT(long_token.status().message().size(), 200u) << long_token.status().message().size();
}

}  // namespace
}  // namespace gtbench::text
