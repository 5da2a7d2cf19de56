// Scratch lists a step keeps and reuses, so that it allocates only where one outgrows its capacity.
#pragma once

#include <algorithm>
#include <cstddef>

namespace pdsfem {

// Resizes a scratch list to n, its capacity growing at least twofold when it must grow.
// std::vector::resize grows from the size, not the capacity: a list resized to a front that grows a
// little every step (and to a smaller size between), or a gather's buffer that a small gather left
// short, would otherwise be reallocated at exactly the new size every time.
template <typename Vector>
void resize_scratch(Vector& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(std::max(n, 2 * v.capacity()));
  v.resize(n);
}

}  // namespace pdsfem
