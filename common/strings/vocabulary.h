// One table per enum that crosses a boundary: the domain value, its name (in
// SQL rows, JSON, CLI flags, messages) and its proto number, so parsing,
// naming and proto conversion cannot drift apart. The proto's UNSPECIFIED (0)
// means the vocabulary's default when it has one and is refused otherwise.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench {

template <typename E>
struct Term {
  E value;
  std::string_view name;
  int proto;  // the proto enum's number; 0 for a value the proto lacks
};

template <typename E, size_t N>
struct Vocabulary {
  std::string_view what;  // "statistic", for messages
  std::array<Term<E>, N> terms;
  std::optional<E> unspecified = std::nullopt;  // what proto 0 means

  constexpr std::string_view Name(E value) const {
    for (const auto& term : terms) {
      if (term.value == value) return term.name;
    }
    return "?";
  }

  // "rmse, mean, median": for help texts and errors.
  std::string Names() const {
    std::string out;
    for (const auto& term : terms) {
      if (!out.empty()) out += ", ";
      out += term.name;
    }
    return out;
  }

  absl::StatusOr<E> Parse(std::string_view name) const {
    for (const auto& term : terms) {
      if (term.name == name) return term.value;
    }
    return absl::InvalidArgumentError(
        StrCat("unknown ", what, " ", QuoteForMessage(name), " (one of: ", Names(), ")"));
  }

  constexpr int ToProto(E value) const {
    for (const auto& term : terms) {
      if (term.value == value) return term.proto;
    }
    return 0;
  }

  // `field` names the proto field in the error.
  absl::StatusOr<E> FromProto(int proto, std::string_view field) const {
    if (proto == 0 && unspecified) return *unspecified;
    for (const auto& term : terms) {
      if (proto != 0 && term.proto == proto) return term.value;
    }
    if (proto == 0) return absl::InvalidArgumentError(StrCat(field, ": a ", what, " is required"));
    return absl::InvalidArgumentError(StrCat(field, ": unknown ", what, " value ", proto));
  }
};

}  // namespace gtbench
