#pragma once
// What a field's C++ type is on the ROS side: a sequence (std::vector), a fixed array (std::array), and a
// primitive's ROS name. Shared by the CDR reader/writer, the codec's visitors and their tests.

#include <array>
#include <cstddef>
#include <string_view>
#include <type_traits>
#include <vector>

namespace navee::ros {

template <class T>
struct is_vector : std::false_type {};
template <class E, class A>
struct is_vector<std::vector<E, A>> : std::true_type {};

template <class T>
struct is_array : std::false_type {};
template <class E, size_t N>
struct is_array<std::array<E, N>> : std::true_type {};

// "bool", "float32", "int64", "uint8", ... (the .msg spelling).
template <class T>
constexpr std::string_view primitive_ros_name() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_floating_point_v<T>) return sizeof(T) == 4 ? "float32" : "float64";
  else if constexpr (std::is_signed_v<T>) {
    if constexpr (sizeof(T) == 1) return "int8";
    else if constexpr (sizeof(T) == 2) return "int16";
    else if constexpr (sizeof(T) == 4) return "int32";
    else return "int64";
  } else {
    if constexpr (sizeof(T) == 1) return "uint8";
    else if constexpr (sizeof(T) == 2) return "uint16";
    else if constexpr (sizeof(T) == 4) return "uint32";
    else return "uint64";
  }
}

}  // namespace navee::ros
