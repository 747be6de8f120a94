// The error every layer throws for an invalid model input (a shape, a material, a wall, a
// time step): the message names the item, the key, the value and what was expected.
#pragma once
#include <stdexcept>

namespace facet {

struct ModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace facet
