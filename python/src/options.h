// Python values to the CLI's option texts, parsed by the CLI's own option definitions
// (runtime/cli/commands.h), so that a keyword argument means exactly what the option means:
// SI floats are written with 17 significant digits and their unit ("6.3500000000000004e-07m"),
// which cgh/units.h reads back to the same double, and every range and member check, default
// and message is the command line's.
#pragma once

#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "holocast/runtime/cli/commands.h"

namespace holocast::python {

namespace py = pybind11;

// The message of an exception as the CLI prints it: one line.
std::string oneLine(std::string text);

// "--name=value" pairs for a CLI::App; a value may start with '-' (a negative lens focal length).
class OptionArgs {
 public:
  void text(const char* option, const std::string& value);
  // None: not given. A str is taken as the CLI's text (with its unit); a float or int as metres,
  // radians or seconds. Anything else is Error(Usage) naming the option.
  void length(const char* option, const py::handle& value);
  void angle(const char* option, const py::handle& value);
  void duration(const char* option, const py::handle& value);
  // An int (or a str of one); None: not given.
  void integer(const char* option, const py::handle& value);
  // A real number without a unit (--ka); None: not given.
  void real(const char* option, const py::handle& value);
  // (W, H) or "WxH"; (A, B) or "A,B"; None: not given.
  void pair(const char* option, const py::handle& value, char separator);
  void flag(const char* option, bool on);
  const std::vector<std::string>& args() const { return args_; }

 private:
  void quantity(const char* option, const py::handle& value, const char* unit, const char* what);
  std::vector<std::string> args_;
};

// Parses args with addHologramOptions (and addSlmOptions when slm) into o, as `holocast render`
// (or stream) would; CLI11's parse errors are Error(Usage) with CLI11's message.
void parseHologramOptions(const OptionArgs& args, cli::RenderOptions& o, bool slm);

// The text of an animation selection: None -> "" (the default), an int, a str, or a list of them.
std::string animationText(const py::handle& value);

}  // namespace holocast::python
