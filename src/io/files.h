// Output files that are complete or absent: written to a temporary name, then renamed.
#pragma once
#include <string>

namespace facet {

// Writes `text` to `path` through `path.partial` and a rename. Throws std::runtime_error.
void writeFileAtomic(const std::string& path, const std::string& text);

}  // namespace facet
