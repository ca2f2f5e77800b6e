#include "options.h"

#include <cstdio>

#include <CLI/CLI.hpp>

#include "holocast/cgh/error.h"

namespace holocast::python {

std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n') c = ' ';
  return text;
}

void OptionArgs::text(const char* option, const std::string& value) {
  args_.push_back(std::string(option) + "=" + value);
}

void OptionArgs::quantity(const char* option, const py::handle& value, const char* unit,
                          const char* what) {
  if (value.is_none()) return;
  if (py::isinstance<py::str>(value)) return text(option, value.cast<std::string>());
  // bool is an int in Python: True metres is a mistake, not 1 m.
  if (!py::isinstance<py::bool_>(value) && (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g%s", value.cast<double>(), unit);
    return text(option, buffer);
  }
  throwUsage(std::string(option) + ": expected " + what + " (a float, or a text with its unit), not " +
             std::string(py::str(py::type::handle_of(value).attr("__name__"))));
}

void OptionArgs::length(const char* option, const py::handle& value) {
  quantity(option, value, "m", "a length in metres");
}
void OptionArgs::angle(const char* option, const py::handle& value) {
  quantity(option, value, "rad", "an angle in radians");
}
void OptionArgs::duration(const char* option, const py::handle& value) {
  quantity(option, value, "s", "a duration in seconds");
}

void OptionArgs::integer(const char* option, const py::handle& value) {
  if (value.is_none()) return;
  if (py::isinstance<py::str>(value)) return text(option, value.cast<std::string>());
  if (py::isinstance<py::int_>(value) && !py::isinstance<py::bool_>(value))
    return text(option, std::string(py::str(value)));
  throwUsage(std::string(option) + ": expected an integer, not " +
             std::string(py::str(py::type::handle_of(value).attr("__name__"))));
}

void OptionArgs::real(const char* option, const py::handle& value) {
  if (value.is_none()) return;
  if (!py::isinstance<py::bool_>(value) && (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g", value.cast<double>());
    return text(option, buffer);
  }
  throwUsage(std::string(option) + ": expected a number, not " +
             std::string(py::str(py::type::handle_of(value).attr("__name__"))));
}

void OptionArgs::pair(const char* option, const py::handle& value, char separator) {
  if (value.is_none()) return;
  if (py::isinstance<py::str>(value)) return text(option, value.cast<std::string>());
  if (py::isinstance<py::sequence>(value) && py::len(value) == 2) {
    py::sequence s = value.cast<py::sequence>();
    if (py::isinstance<py::int_>(s[0]) && py::isinstance<py::int_>(s[1]) &&
        !py::isinstance<py::bool_>(s[0]) && !py::isinstance<py::bool_>(s[1]))
      return text(option, std::string(py::str(s[0])) + separator + std::string(py::str(s[1])));
  }
  throwUsage(std::string(option) + ": expected a pair of integers, not " + std::string(py::repr(value)));
}

void OptionArgs::flag(const char* option, bool on) {
  if (on) args_.push_back(option);
}

void parseHologramOptions(const OptionArgs& args, cli::RenderOptions& o, bool slm) {
  CLI::App app{"holocast"};
  CLI::App* cmd = app.add_subcommand("render");
  cli::addHologramOptions(cmd, o);
  if (slm) cli::addSlmOptions(cmd, o);
  std::vector<std::string> all = {"holocast", "render"};
  all.insert(all.end(), args.args().begin(), args.args().end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  try {
    app.parse(int(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    throwUsage(oneLine(e.what()));
  }
}

std::string animationText(const py::handle& value) {
  if (value.is_none()) return "";
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::int_>(value) && !py::isinstance<py::bool_>(value)) return std::string(py::str(value));
  if (py::isinstance<py::sequence>(value)) {
    std::string text;
    for (const py::handle item : value.cast<py::sequence>())
      text += (text.empty() ? "" : ",") + animationText(item);
    return text;
  }
  throwUsage("animation: expected a name, an index, a list of them or \"all\", not " + std::string(py::repr(value)));
}

}  // namespace holocast::python
