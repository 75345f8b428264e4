// The extension's array types and the one way it hands a new buffer to numpy.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstddef>
#include <initializer_list>

namespace biped_pin {

namespace nb = nanobind;

// Inputs: C-contiguous CPU arrays (numpy's np.ascontiguousarray) of D dimensions.
template <typename T, int D>
using In = nb::ndarray<const T, nb::ndim<D>, nb::c_contig, nb::device::cpu>;
using In1 = In<double, 1>;
using In2 = In<double, 2>;
using In3 = In<double, 3>;

template <typename T = double>
using Out = nb::ndarray<nb::numpy, T>;

// A numpy array of this shape on a new buffer filled with `fill`, freed with the array.
template <typename T = double>
Out<T> owned_array(std::initializer_list<size_t> shape, T fill = T(0)) {
  size_t n = 1;
  for (size_t s : shape) n *= s;
  T *buf = new T[n == 0 ? 1 : n];
  for (size_t i = 0; i < n; ++i) buf[i] = fill;
  nb::capsule owner(buf, [](void *p) noexcept { delete[] static_cast<T *>(p); });
  return Out<T>(buf, shape.size(), shape.begin(), owner);
}

}  // namespace biped_pin
