// The first few words of a SQL statement ("INSERT INTO jobs"), so an error
// says which statement failed without quoting a whole schema or any bound
// value into the message. Both backends' errors use it.
#pragma once

#include <string>
#include <string_view>

namespace gtbench {

std::string SqlHead(std::string_view sql);

}  // namespace gtbench
