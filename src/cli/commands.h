#pragma once
#include <string>

namespace facet::cli {
int bench(int argc, char** argv);
int shapes(int argc, char** argv);
int info(int argc, char** argv);
int run(int argc, char** argv);
int check(int argc, char** argv);
int render(int argc, char** argv);       // with FACET_RENDER only
int benchRender(int argc, char** argv);  // with FACET_RENDER only

// Parses a whole number text for `option`; the error names the option, the text and `expected`.
double parseNumber(const std::string& option, const std::string& text, const char* expected);
}  // namespace facet::cli
