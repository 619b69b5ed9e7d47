#pragma once

// Enums that cross a text boundary (YAML, JSON, the command line) list their names once, in a
// specialisation of EnumNames<E> with `static constexpr std::pair<E, const char*> kNames[]`.
// ToString, ParseEnum and EnumNameList read that list; the code compares enum values only.

#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace pomona {

template <class E>
struct EnumNames;

template <class E, class = void>
struct HasEnumNames : std::false_type {};
template <class E>
struct HasEnumNames<E, std::void_t<decltype(EnumNames<E>::kNames)>> : std::true_type {};

template <class E, std::enable_if_t<HasEnumNames<E>::value, int> = 0>
const char* ToString(E value) {
  for (const auto& [v, name] : EnumNames<E>::kNames) {
    if (v == value) return name;
  }
  return "?";
}

// False (and `out` unchanged) when `text` names no value.
template <class E, std::enable_if_t<HasEnumNames<E>::value, int> = 0>
bool ParseEnum(std::string_view text, E& out) {
  for (const auto& [v, name] : EnumNames<E>::kNames) {
    if (text == name) {
      out = v;
      return true;
    }
  }
  return false;
}

template <class E, std::enable_if_t<HasEnumNames<E>::value, int> = 0>
std::vector<std::string> EnumNameList() {
  std::vector<std::string> names;
  for (const auto& entry : EnumNames<E>::kNames) names.emplace_back(entry.second);
  return names;
}

template <class E, std::enable_if_t<HasEnumNames<E>::value, int> = 0>
std::vector<E> EnumValues() {
  std::vector<E> values;
  for (const auto& entry : EnumNames<E>::kNames) values.push_back(entry.first);
  return values;
}

}  // namespace pomona
