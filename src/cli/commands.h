#pragma once

namespace facet::cli {
int bench(int argc, char** argv);
int demo(int argc, char** argv);
}  // namespace facet::cli
