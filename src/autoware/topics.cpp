#include <navee/autoware/topics.hpp>

namespace navee::autoware {

std::string AutowareTopics::camera_topic() const {
  constexpr std::string_view suffix = "/compressed";
  if (!compressed || (camera.size() >= suffix.size() && camera.compare(camera.size() - suffix.size(), suffix.size(), suffix) == 0))
    return camera;
  return camera + std::string(suffix);
}

}  // namespace navee::autoware
