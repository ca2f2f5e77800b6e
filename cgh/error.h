// holocast::Error: the one error type that library code returns or throws.
// spec §10: the CLI prints `holocast: error: <message>` and exits 2 for usage errors, 1 otherwise.
// Library code never calls exit(); it throws holocast::Error (or returns it), the CLI catches.
#pragma once

#include <stdexcept>
#include <string>

namespace holocast {

enum class ErrorKind {
  Usage,  // bad option or value on the command line: exit status 2
  Input,  // a file that cannot be read or is malformed: exit status 1
  Device, // Vulkan / device failure: exit status 1
  Internal,
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }
  int exitStatus() const { return kind_ == ErrorKind::Usage ? 2 : 1; }

 private:
  ErrorKind kind_;
};

[[noreturn]] inline void throwUsage(const std::string& m) { throw Error(ErrorKind::Usage, m); }
[[noreturn]] inline void throwInput(const std::string& m) { throw Error(ErrorKind::Input, m); }

}  // namespace holocast
