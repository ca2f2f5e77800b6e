// Small text helpers shared by the library's messages.
#pragma once

#include <string>

namespace holocast {

// Concatenates strings (and string literals) into one. Used instead of `"literal" + std::string`
// chains, on which GCC 12 raises false -Wrestrict warnings at -O2 (GCC bug 105329).
template <class... Parts>
std::string concat(const Parts&... parts) {
  std::string out;
  (out.append(parts), ...);
  return out;
}

}  // namespace holocast
