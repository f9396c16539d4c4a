#include "common/auth/principal.h"

#include "common/strings/identifier.h"

namespace gtbench {

absl::Status ValidatePrincipalName(std::string_view name) {
  constexpr auto allowed = [](char c) {
    return IsLowerAlnum(c) || (c >= 'A' && c <= 'Z') || c == '_' || c == '.' || c == '@' ||
           c == '-';
  };
  return CheckIdentifier("owner", name, {64, allowed, allowed, "[A-Za-z0-9_.@-]{1,64}"});
}

}  // namespace gtbench
