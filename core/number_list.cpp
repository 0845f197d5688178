#include "core/number_list.h"

#include <cctype>
#include <cmath>
#include <sstream>

#include "core/errors.h"

namespace dynremesh {

std::vector<double> parse_numbers(const std::string& text, const std::string& option,
                                  std::size_t count) {
  std::vector<double> out;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (used == 0 || used != item.size() || !std::isfinite(x))
      throw InputError(option + ": entry " + std::to_string(out.size()) + " ('" + item +
                       "') is not a finite number");
    out.push_back(x);
  }
  if (out.size() != count)
    throw InputError(option + ": expected " + std::to_string(count) +
                     " comma-separated numbers, got " + std::to_string(out.size()));
  return out;
}

}  // namespace dynremesh
