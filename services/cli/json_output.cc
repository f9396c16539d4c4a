#include "services/cli/json_output.h"

#include <cctype>
#include <cstdio>
#include <iostream>
#include <map>

#include "services/cli/evaluation_json.h"

namespace gtbench::cli {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// "SubmissionState" -> "SUBMISSION_STATE_": the prefix protobuf style puts on
// every value of an enum.
std::string EnumValuePrefix(const std::string& enum_name) {
  std::string prefix;
  for (size_t i = 0; i < enum_name.size(); ++i) {
    const char c = enum_name[i];
    if (i > 0 && std::isupper(static_cast<unsigned char>(c))) prefix.push_back('_');
    prefix.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  return prefix + "_";
}

// Where the flags spell a value differently from its enum suffix, JSON uses
// the flag's spelling so that what a command prints can be typed back.
const std::map<std::string, std::string>& FlagSpellings() {
  static const auto* spellings = new std::map<std::string, std::string>{
      {"POSE_RELATION_UNSPECIFIED", "trans"},
      {"POSE_RELATION_TRANSLATION", "trans"},
      {"POSE_RELATION_ROTATION_PART", "rot"},
      {"DELTA_UNIT_METERS", "m"},
      {"DELTA_UNIT_DEGREES", "deg"},
      {"DELTA_UNIT_RADIANS", "rad"},
      {"DIRECTION_LOWER_IS_BETTER", "lower"},
      {"DIRECTION_HIGHER_IS_BETTER", "higher"},
  };
  return *spellings;
}

nlohmann::json ScalarToJson(const Message& m, const Reflection& r, const FieldDescriptor& f, int index) {
  const bool rep = index >= 0;
  switch (f.cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32: return rep ? r.GetRepeatedInt32(m, &f, index) : r.GetInt32(m, &f);
    case FieldDescriptor::CPPTYPE_INT64: return rep ? r.GetRepeatedInt64(m, &f, index) : r.GetInt64(m, &f);
    case FieldDescriptor::CPPTYPE_UINT32: return rep ? r.GetRepeatedUInt32(m, &f, index) : r.GetUInt32(m, &f);
    case FieldDescriptor::CPPTYPE_UINT64: return rep ? r.GetRepeatedUInt64(m, &f, index) : r.GetUInt64(m, &f);
    case FieldDescriptor::CPPTYPE_DOUBLE: return rep ? r.GetRepeatedDouble(m, &f, index) : r.GetDouble(m, &f);
    case FieldDescriptor::CPPTYPE_FLOAT: return rep ? r.GetRepeatedFloat(m, &f, index) : r.GetFloat(m, &f);
    case FieldDescriptor::CPPTYPE_BOOL: return rep ? r.GetRepeatedBool(m, &f, index) : r.GetBool(m, &f);
    case FieldDescriptor::CPPTYPE_ENUM:
      return EnumValueName(rep ? *r.GetRepeatedEnum(m, &f, index) : *r.GetEnum(m, &f));
    case FieldDescriptor::CPPTYPE_STRING:
      return rep ? r.GetRepeatedString(m, &f, index) : r.GetString(m, &f);
    case FieldDescriptor::CPPTYPE_MESSAGE:
      return MessageToJson(rep ? r.GetRepeatedMessage(m, &f, index) : r.GetMessage(m, &f));
  }
  return nullptr;
}

nlohmann::json Sim3MessageToJson(const v1::Sim3& s) {
  Sim3 T;
  for (int i = 0; i < 9 && i < s.rotation_size(); ++i) T.rotation(i / 3, i % 3) = s.rotation(i);
  for (int i = 0; i < 3 && i < s.translation_size(); ++i) T.translation(i) = s.translation(i);
  T.scale = s.scale();
  return Sim3ToJson(T);
}

// Bytes of the UTF-8 character at s[i] when it is one JSON leaves raw but a
// terminal must not see raw (DEL, C1, bidi, line separators); else 0.
size_t UnsafeCharacterAt(const std::string& s, size_t i, unsigned* code_point) {
  const auto b = [&](size_t k) { return k < s.size() ? static_cast<unsigned char>(s[k]) : 0u; };
  if (b(i) == 0x7F) {
    *code_point = 0x7F;
    return 1;
  }
  if (b(i) == 0xC2 && b(i + 1) >= 0x80 && b(i + 1) <= 0x9F) {
    *code_point = b(i + 1);
    return 2;
  }
  if (b(i) == 0xD8 && b(i + 1) == 0x9C) {  // U+061C arabic letter mark
    *code_point = 0x061C;
    return 2;
  }
  if (b(i) == 0xE2 && (b(i + 1) == 0x80 || b(i + 1) == 0x81)) {
    const unsigned cp = 0x2000 | ((b(i + 1) & 0x3F) << 6) | (b(i + 2) & 0x3F);
    if ((cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069) || cp == 0x2028 ||
        cp == 0x2029 || cp == 0x200E || cp == 0x200F) {
      *code_point = cp;
      return 3;
    }
  }
  return 0;
}

}  // namespace

std::string EnumValueName(const google::protobuf::EnumValueDescriptor& value) {
  const auto& spellings = FlagSpellings();
  if (auto it = spellings.find(value.name()); it != spellings.end()) return it->second;
  std::string name = value.name();
  const std::string prefix = EnumValuePrefix(value.type()->name());
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

std::optional<int> EnumValueNamed(const google::protobuf::EnumDescriptor& type,
                                  std::string_view name) {
  std::string wanted(name);
  for (char& c : wanted) c = c == '-' ? '_' : c;
  for (int i = 0; i < type.value_count(); ++i) {
    const auto& value = *type.value(i);
    if (value.number() != 0 && EnumValueName(value) == wanted) return value.number();
  }
  return std::nullopt;
}

nlohmann::json MessageToJson(const Message& message) {
  if (const auto* sim3 = dynamic_cast<const v1::Sim3*>(&message)) return Sim3MessageToJson(*sim3);
  if (const auto* score = dynamic_cast<const v1::Score*>(&message)) return ScoreToJson(*score);
  nlohmann::json out = nlohmann::json::object();
  const Reflection& r = *message.GetReflection();
  const auto& d = *message.GetDescriptor();
  for (int i = 0; i < d.field_count(); ++i) {
    const FieldDescriptor& f = *d.field(i);
    if (f.options().deprecated()) continue;
    if (f.is_map()) {
      nlohmann::json map = nlohmann::json::object();
      for (int k = 0; k < r.FieldSize(message, &f); ++k) {
        const Message& entry = r.GetRepeatedMessage(message, &f, k);
        const auto& er = *entry.GetReflection();
        const auto* kd = entry.GetDescriptor()->map_key();
        const auto* vd = entry.GetDescriptor()->map_value();
        map[er.GetString(entry, kd)] = ScalarToJson(entry, er, *vd, -1);
      }
      out[f.name()] = std::move(map);
    } else if (f.is_repeated()) {
      nlohmann::json list = nlohmann::json::array();
      for (int k = 0; k < r.FieldSize(message, &f); ++k) list.push_back(ScalarToJson(message, r, f, k));
      out[f.name()] = std::move(list);
    } else if (f.has_presence() && !r.HasField(message, &f)) {
      continue;  // unset sub-message or `optional` scalar
    } else {
      out[f.name()] = ScalarToJson(message, r, f, -1);
    }
  }
  return out;
}

nlohmann::json ScoreToJson(const v1::Score& s) {
  nlohmann::json out = {
      {"sequence", s.sequence()},
      {"metric", s.metric()},
      {"ground_truth_version", s.ground_truth_version()},
      {"matched_poses", s.matched_poses()},
      {"error_count", s.error_count()},
      {"value", s.value()},
      {"stats", ErrorStatsToJson({.rmse = s.rmse(), .mean = s.mean(), .median = s.median(),
                                  .std = s.std(), .min = s.min(), .max = s.max(), .sse = s.sse()})},
  };
  // A KITTI column's own numbers; the server leaves them 0 on APE/RPE scores.
  if (s.kitti_translation_percent() != 0 || s.kitti_rotation_deg_per_100m() != 0) {
    out["translation_error_percent"] = s.kitti_translation_percent();
    out["rotation_error_deg_per_100m"] = s.kitti_rotation_deg_per_100m();
  }
  if (s.has_alignment() && s.alignment().rotation_size() == 9) {
    out["alignment"] = Sim3MessageToJson(s.alignment());
  }
  // Only when the GT version has covariances (scoring.proto, Score).
  if (s.has_value_low() && s.has_value_high()) {
    out["value_low"] = s.value_low();
    out["value_high"] = s.value_high();
  }
  return out;
}

namespace {

std::string Escaped(const std::string& raw) {
  std::string out;
  out.reserve(raw.size());
  for (size_t i = 0; i < raw.size();) {
    unsigned cp = 0;
    // These characters occur only inside strings, where \uXXXX means them.
    if (const size_t n = UnsafeCharacterAt(raw, i, &cp); n > 0) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", cp);
      out.append(buf);
      i += n;
    } else {
      out.push_back(raw[i++]);
    }
  }
  return out;
}

}  // namespace

std::string DumpJson(const nlohmann::json& json) {
  return Escaped(json.dump(2, ' ', false, nlohmann::json::error_handler_t::replace));
}

std::string DumpJsonLine(const nlohmann::json& json) {
  return Escaped(json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

void PrintJson(const nlohmann::json& json, std::ostream& out) { out << DumpJson(json) << "\n"; }

void PrintJson(const google::protobuf::Message& message) { PrintJson(MessageToJson(message), std::cout); }

}  // namespace gtbench::cli
