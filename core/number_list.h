#pragma once
// Comma-separated number lists of command-line options (--region-ball X,Y,Z,R,
// --transform m00,...,m33), shared by the CLI and the client.
#include <cstddef>
#include <string>
#include <vector>

namespace dynremesh {

// `count` comma-separated finite numbers (surrounding spaces allowed). Throws InputError naming
// `option` and the offending entry, or the count found.
std::vector<double> parse_numbers(const std::string& text, const std::string& option,
                                  std::size_t count);

}  // namespace dynremesh
