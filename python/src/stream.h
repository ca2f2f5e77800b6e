// holocast.Stream: the CLI's frame loop (runtime/engine/frame_loop.h) as a Python iterator.
#pragma once

#include <pybind11/pybind11.h>

namespace holocast::python {

void addStream(pybind11::module_& m);

}  // namespace holocast::python
