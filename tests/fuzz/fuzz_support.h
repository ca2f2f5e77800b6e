// What every fuzz target holds a parser to (spec §10): an input is accepted, or refused with a
// holocast::Error of a kind the parser documents (Usage or Input for files), with a message (the
// CLI prints it on one line). Any other exception is left to escape, and libFuzzer reports it as
// a crash; so do the checks below, by abort().
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string_view>

#include "holocast/cgh/error.h"

namespace holocast::fuzz {

[[noreturn]] inline void broken(const char* what, std::string_view detail = {}) {
  std::fprintf(stderr, "fuzz: %s%s%.*s\n", what, detail.empty() ? "" : ": ", int(detail.size()),
               detail.data());
  std::abort();
}

using Kinds = std::initializer_list<ErrorKind>;

inline void checkRefusal(const Error& e, Kinds kinds = {ErrorKind::Usage, ErrorKind::Input}) {
  const std::string_view message = e.what();
  // HOLOCAST_FUZZ_VERBOSE=1 prints every refusal, to see how far an input gets.
  static const bool verbose = std::getenv("HOLOCAST_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %.*s\n", int(message.size()), message.data());
  if (message.empty()) broken("an Error with an empty message");
  if (std::find(kinds.begin(), kinds.end(), e.kind()) == kinds.end())
    broken("an Error of a kind this parser does not throw", message);
}

// Runs `parse`; true when it returned, false when it refused cleanly.
template <class F>
bool attempt(F&& parse, Kinds kinds = {ErrorKind::Usage, ErrorKind::Input}) {
  try {
    parse();
    return true;
  } catch (const Error& e) {
    checkRefusal(e, kinds);
    return false;
  }
}

inline void require(bool condition, const char* what) {
  if (!condition) broken(what);
}

}  // namespace holocast::fuzz
