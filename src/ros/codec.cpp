// Messages <-> XCDR1 and their ros2msg definitions: four visitors over the field lists of fields.hpp (encode,
// decode, the minimum wire size that bounds a sequence count before allocating, and the .msg printer).

#include <navee/ros/cdr.hpp>
#include <navee/ros/codec.hpp>
#include <navee/ros/fields.hpp>

#include <array>
#include <charconv>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

namespace navee::ros {

// ---- small value helpers ----

namespace {

std::pair<int32_t, uint32_t> split_ns(int64_t ns, std::string_view type) {
  int64_t sec = ns / 1'000'000'000;
  int64_t rest = ns % 1'000'000'000;
  if (rest < 0) {
    rest += 1'000'000'000;
    --sec;
  }
  if (sec < std::numeric_limits<int32_t>::min() || sec > std::numeric_limits<int32_t>::max()) {
    fail("{}::from_ns({}): {} s does not fit the int32 seconds of builtin_interfaces/{}", type, ns, sec, type);
  }
  return {static_cast<int32_t>(sec), static_cast<uint32_t>(rest)};
}

}  // namespace

Time Time::from_ns(int64_t ns) {
  const auto [sec, nanosec] = split_ns(ns, "Time");
  return Time{sec, nanosec};
}

Duration Duration::from_ns(int64_t ns) {
  const auto [sec, nanosec] = split_ns(ns, "Duration");
  return Duration{sec, nanosec};
}

AutowareMsgsVersion AutowareMsgsVersion::parse(std::string_view text) {
  std::string_view rest = text;
  if (rest.starts_with('v')) rest.remove_prefix(1);
  int parts[3] = {0, 0, 0};
  int n = 0;
  while (true) {
    if (n == 3) break;
    const char* begin = rest.data();
    const char* end = rest.data() + rest.size();
    const auto [ptr, ec] = std::from_chars(begin, end, parts[n]);
    if (ec != std::errc() || ptr == begin || parts[n] < 0) break;
    ++n;
    rest.remove_prefix(static_cast<size_t>(ptr - begin));
    if (rest.empty() || rest.front() != '.') break;
    rest.remove_prefix(1);
    if (rest.empty()) {
      n = 0;  // a trailing '.'
      break;
    }
  }
  if (n < 2 || !rest.empty()) {
    fail("autoware_msgs version '{}': expected MAJOR.MINOR[.PATCH] such as 1.12.0", text);
  }
  return AutowareMsgsVersion{parts[0], parts[1], parts[2]};
}

std::string AutowareMsgsVersion::str() const { return fmt::format("{}.{}.{}", major, minor, patch); }

std::string dds_type_name(std::string_view ros_type_name) {
  // "pkg/msg/Type" -> "pkg::msg::dds_::Type_" (rmw_cyclonedds MessageTypeSupport_impl.hpp)
  const size_t last = ros_type_name.rfind('/');
  if (last == std::string_view::npos || last == 0 || last + 1 == ros_type_name.size()) {
    fail("ROS type name '{}': expected pkg/msg/Type", ros_type_name);
  }
  std::string out;
  for (const char c : ros_type_name.substr(0, last)) {
    if (c == '/') {
      out += "::";
    } else {
      out += c;
    }
  }
  out += "::dds_::";
  out += ros_type_name.substr(last + 1);
  out += '_';
  return out;
}

// ---- type classification ----

namespace {

template <class T>
constexpr bool kIsMessage = HasFields<T>;

// "pkg/msg/Type" -> "pkg/Type", the spelling .msg files use for a field's type.
std::string short_type_name(std::string_view ros_type) {
  const size_t first = ros_type.find('/');
  const size_t last = ros_type.rfind('/');
  if (first == last) return std::string(ros_type);
  return std::string(ros_type.substr(0, first)) + std::string(ros_type.substr(last));
}

template <class X>
std::string ros_field_type() {
  if constexpr (std::is_same_v<X, bool> || CdrPrimitive<X>) {
    return std::string(primitive_ros_name<X>());
  } else if constexpr (std::is_same_v<X, std::string>) {
    return "string";
  } else if constexpr (is_vector<X>::value) {
    return ros_field_type<typename X::value_type>() + "[]";
  } else if constexpr (is_array<X>::value) {
    return fmt::format("{}[{}]", ros_field_type<typename X::value_type>(), std::tuple_size_v<X>);
  } else {
    static_assert(kIsMessage<X>, "a field must be a primitive, string, vector, array or message");
    return short_type_name(MessageFields<X>::ros_type);
  }
}

// ---- encode ----

struct Encoder {
  CdrWriter& w;
  const MessageOptions& options;

  template <class X>
  void operator()(std::string_view name, const X& value) {
    put(name, value);
  }

  template <class X>
  void put(std::string_view name, const X& value) {
    if constexpr (std::is_same_v<X, bool>) {
      w.write_bool(value);
    } else if constexpr (CdrPrimitive<X>) {
      w.write(value);
    } else if constexpr (std::is_same_v<X, std::string>) {
      w.write_string(value);
    } else if constexpr (is_vector<X>::value) {
      static_assert(!std::is_same_v<typename X::value_type, bool>, "std::vector<bool> has no contiguous storage");
      w.write_length(value.size(), name);
      put_elements(name, std::span<const typename X::value_type>(value));
    } else if constexpr (is_array<X>::value) {
      put_elements(name, std::span<const typename X::value_type>(value));
    } else {
      MessageFields<X>::visit(value, *this, options);
    }
  }

  template <class E>
  void put_elements(std::string_view name, std::span<const E> values) {
    if constexpr (CdrPrimitive<E>) {
      w.write_array(values);
    } else {
      for (const E& e : values) put(name, e);
    }
  }
};

// ---- minimum wire size (alignment ignored: a lower bound) ----

template <class X>
size_t min_wire_size(const MessageOptions& options);

struct MinSize {
  const MessageOptions& options;
  size_t total = 0;
  template <class X>
  void operator()(std::string_view, const X&) {
    total += min_wire_size<X>(options);
  }
};

template <class X>
size_t min_wire_size(const MessageOptions& options) {
  if constexpr (std::is_same_v<X, bool> || CdrPrimitive<X>) {
    return sizeof(X);
  } else if constexpr (std::is_same_v<X, std::string> || is_vector<X>::value) {
    return 4;  // the length
  } else if constexpr (is_array<X>::value) {
    return std::tuple_size_v<X> * min_wire_size<typename X::value_type>(options);
  } else {
    MinSize size{options};
    const X empty{};
    MessageFields<X>::visit(empty, size, options);
    return size.total;
  }
}

// ---- decode ----

struct Decoder {
  CdrReader& r;
  const MessageOptions& options;

  template <class X>
  void operator()(std::string_view name, X& value) {
    r.push_field(name);
    get(value);
    r.pop();
  }

  template <class X>
  void get(X& value) {
    if constexpr (std::is_same_v<X, bool>) {
      value = r.read_bool();
    } else if constexpr (CdrPrimitive<X>) {
      value = r.read<X>();
    } else if constexpr (std::is_same_v<X, std::string>) {
      value = r.read_string();
    } else if constexpr (is_vector<X>::value) {
      using E = typename X::value_type;
      const uint32_t count = r.read_length(min_wire_size<E>(options));  // bounded by the bytes left
      value.resize(count);
      get_elements(std::span<E>(value));
    } else if constexpr (is_array<X>::value) {
      get_elements(std::span<typename X::value_type>(value));
    } else {
      MessageFields<X>::visit(value, *this, options);
    }
  }

  template <class E>
  void get_elements(std::span<E> values) {
    if constexpr (CdrPrimitive<E>) {
      r.read_array(values);
    } else {
      for (size_t i = 0; i < values.size(); ++i) {
        r.push_index(i);
        get(values[i]);
        r.pop();
      }
    }
  }
};

// ---- ros2msg printer ----

struct Spec {
  std::string text;                                                 // the type's own lines
  std::map<std::string, std::function<Spec(const MessageOptions&)>> deps;  // "pkg/Type" -> its spec, sorted
};

template <class T>
Spec spec_of(const MessageOptions& options);

struct Printer {
  const MessageOptions& options;
  Spec spec;

  template <class X>
  void operator()(std::string_view name, const X&) {
    add_dependency<X>();
    spec.text += fmt::format("{} {}\n", ros_field_type<X>(), name);
  }
  template <class X>
  void with_default(std::string_view name, const X&, std::string_view ros_default) {
    add_dependency<X>();
    spec.text += fmt::format("{} {} {}\n", ros_field_type<X>(), name, ros_default);
  }
  template <class C>
  void constant(std::string_view name, const C& value) {
    if constexpr (std::is_same_v<C, std::string_view>) {
      spec.text += fmt::format("string {}=\"{}\"\n", name, value);
    } else {
      spec.text += fmt::format("{} {}={}\n", primitive_ros_name<C>(), name, +value);
    }
  }
  template <class W, class X>
  void wrapped(std::string_view name, const X&) {
    const std::string type = short_type_name(W::ros_type);
    spec.text += fmt::format("{} {}\n", type, name);
    spec.deps.emplace(type, [](const MessageOptions&) {
      return Spec{fmt::format("{} {}\n", ros_field_type<X>(), W::field), {}};
    });
  }

  template <class X>
  void add_dependency() {
    if constexpr (is_vector<X>::value || is_array<X>::value) {
      add_dependency<typename X::value_type>();
    } else if constexpr (kIsMessage<X>) {
      spec.deps.emplace(short_type_name(MessageFields<X>::ros_type), &spec_of<X>);
    }
  }
};

template <class T>
Spec spec_of(const MessageOptions& options) {
  Printer printer{options, {}};
  const T empty{};
  MessageFields<T>::visit(empty, printer, options);
  return std::move(printer.spec);
}

// rosbag2 LocalMessageDefinitionSource::get_full_text: the root's text, then each dependency not yet
// written - in sorted order, depth first - behind "\n" + 80 '=' + "\nMSG: pkg/Type\n".
std::string full_text(const Spec& root, const MessageOptions& options) {
  std::set<std::string> seen;
  const std::string rule(80, '=');
  std::function<std::string(const Spec&)> append = [&](const Spec& spec) {
    std::string out = spec.text;
    for (const auto& [name, make] : spec.deps) {
      if (!seen.insert(name).second) continue;
      out += fmt::format("\n{}\nMSG: {}\n", rule, name);
      out += append(make(options));
    }
    return out;
  };
  return append(root);
}

template <class T>
std::vector<uint8_t> encode_message(const T& message, const MessageOptions& options) {
  CdrWriter writer;
  Encoder encoder{writer, options};
  MessageFields<T>::visit(message, encoder, options);
  return writer.finish();
}

}  // namespace

template <Message T>
T decode(std::span<const uint8_t> bytes, std::string_view source, const MessageOptions& options) {
  CdrReader reader(bytes, source);
  T message{};
  Decoder decoder{reader, options};
  MessageFields<T>::visit(message, decoder, options);
  // Bytes after the last field (the padding to 4, or fields a newer publisher appended) are ignored, as
  // rmw_cyclonedds ignores them.
  return message;
}

template <Message T>
std::string_view ros_type_name() {
  return MessageFields<T>::ros_type;
}

template <Message T>
std::string message_definition(const MessageOptions& options) {
  return full_text(spec_of<T>(options), options);
}

// One encode overload and the three template instantiations per message type.
#define NAVEE_ROS_MESSAGE(T)                                                                      \
  std::vector<uint8_t> encode(const T& message, const MessageOptions& options) {                  \
    return encode_message(message, options);                                                      \
  }                                                                                               \
  template T decode<T>(std::span<const uint8_t>, std::string_view, const MessageOptions&);        \
  template std::string_view ros_type_name<T>();                                                   \
  template std::string message_definition<T>(const MessageOptions&);

NAVEE_ROS_MESSAGE(Time)
NAVEE_ROS_MESSAGE(Duration)
NAVEE_ROS_MESSAGE(Header)
NAVEE_ROS_MESSAGE(Point)
NAVEE_ROS_MESSAGE(Quaternion)
NAVEE_ROS_MESSAGE(Pose)
NAVEE_ROS_MESSAGE(Vector3)
NAVEE_ROS_MESSAGE(Twist)
NAVEE_ROS_MESSAGE(PoseWithCovariance)
NAVEE_ROS_MESSAGE(TwistWithCovariance)
NAVEE_ROS_MESSAGE(Odometry)
NAVEE_ROS_MESSAGE(Image)
NAVEE_ROS_MESSAGE(CompressedImage)
NAVEE_ROS_MESSAGE(RegionOfInterest)
NAVEE_ROS_MESSAGE(CameraInfo)
NAVEE_ROS_MESSAGE(LaneletPrimitive)
NAVEE_ROS_MESSAGE(LaneletSegment)
NAVEE_ROS_MESSAGE(LaneletRoute)
NAVEE_ROS_MESSAGE(RouteState)
NAVEE_ROS_MESSAGE(LaneletMapBin)
NAVEE_ROS_MESSAGE(GeoPoint)
NAVEE_ROS_MESSAGE(MapProjectorInfo)
NAVEE_ROS_MESSAGE(Tier4MapProjectorInfo)
NAVEE_ROS_MESSAGE(TrafficLightElement)
NAVEE_ROS_MESSAGE(PredictedTrafficLightState)
NAVEE_ROS_MESSAGE(TrafficLightGroup)
NAVEE_ROS_MESSAGE(TrafficLightGroupArray)
NAVEE_ROS_MESSAGE(NaveeTaskResult)
NAVEE_ROS_MESSAGE(NaveeFrameResult)

#undef NAVEE_ROS_MESSAGE

// Every type of MessageTypes has its instantiations above.
static_assert(std::tuple_size_v<MessageTypes> == 29);

}  // namespace navee::ros
