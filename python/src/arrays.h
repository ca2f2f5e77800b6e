// numpy arrays that own a vector: no copy of what the library returns.
#pragma once

#include <vector>

#include <pybind11/numpy.h>

namespace holocast::python {

// The array's base is a capsule that owns the vector (moved, not copied).
template <class T>
pybind11::array_t<T> ownedArray(std::vector<T>&& values, std::vector<pybind11::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  pybind11::capsule base(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return pybind11::array_t<T>(shape, owned->data(), base);
}

}  // namespace holocast::python
