#pragma once

// Reading a value of a JSON file that a user hands over (a run folder's manifest, its episode
// rows): a missing key, a value of the wrong type, or a number that is not whole or does not fit
// the field is std::invalid_argument naming the key, never a cast that overflows.

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace pomona {

template <class T>
T JsonGet(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw std::invalid_argument(std::string("missing key '") + key + "'");
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    using Limits = std::numeric_limits<T>;
    if (it->is_number_unsigned()) {
      const std::uint64_t v = it->template get<std::uint64_t>();
      if (v <= static_cast<std::uint64_t>(Limits::max())) return static_cast<T>(v);
    } else if (it->is_number_integer()) {
      const std::int64_t v = it->template get<std::int64_t>();
      const bool fits = std::is_signed_v<T> ? v >= static_cast<std::int64_t>(Limits::min()) &&
                                                  v <= static_cast<std::int64_t>(Limits::max())
                                            : v >= 0 && static_cast<std::uint64_t>(v) <= static_cast<std::uint64_t>(Limits::max());
      if (fits) return static_cast<T>(v);
    }
    throw std::invalid_argument(std::string("key '") + key + "' is not a whole number in range: " + it->dump());
  } else {
    try {
      return it->template get<T>();
    } catch (const nlohmann::json::exception&) {
      throw std::invalid_argument(std::string("key '") + key + "' has the wrong type: " + it->dump());
    }
  }
}

}  // namespace pomona
