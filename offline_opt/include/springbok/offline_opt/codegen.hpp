#pragma once
// Writing generated C++ (the compiled tables): numbers that read back bit for bit,
// so regenerating from the same inputs gives byte-identical files.
#include <string>

namespace springbok::offline_opt {

/// The shortest "%.Ng" text (N = 15..17) that parses back to exactly `x`.
std::string exact_double(double x);
/// `s` as a C++ string literal.
std::string cpp_string_literal(const std::string& s);

}  // namespace springbok::offline_opt
