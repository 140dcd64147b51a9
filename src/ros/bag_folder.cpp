// rosbag2 folders (what `ros2 bag record` writes): metadata.yaml plus split files, read as one bag in
// log-time order (a k-way merge over the files' readers); and the metadata YAML itself.

#include <navee/core/error.hpp>
#include <navee/ros/bag.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>
#include <queue>
#include <set>

#include "ros/bag_internal.hpp"

namespace navee::ros::detail {
namespace {

class FolderReader final : public BagReader {
 public:
  explicit FolderReader(const std::filesystem::path& folder) : folder_(folder) {
    const auto yaml_path = folder / "metadata.yaml";
    std::error_code ec;
    if (!std::filesystem::is_regular_file(yaml_path, ec))
      fail("{}: no metadata.yaml: not a rosbag2 folder (open a .db3 or .mcap file directly)", folder.string());
    YAML::Node info;
    try {
      info = YAML::LoadFile(yaml_path.string())["rosbag2_bagfile_information"];
    } catch (const YAML::Exception& e) {
      fail("{}: {}", yaml_path.string(), e.what());
    }
    const std::string where = yaml_path.string();
    if (!info || !info.IsMap()) fail("{}: no 'rosbag2_bagfile_information' map", where);
    std::vector<std::string> files;
    uint64_t expected_messages = 0;
    bool have_expected = false;
    try {
      if (auto c = info["compression_format"]; c && !c.as<std::string>().empty())
        fail("{}: compression_format '{}' (rosbag2 file/message compression) is not supported; decompress the bag "
             "first (ros2 bag convert, or zstd -d on each file)",
             where, c.as<std::string>());
      const auto paths = info["relative_file_paths"];
      if (!paths || !paths.IsSequence() || paths.size() == 0)
        fail("{}: 'relative_file_paths' must be a non-empty list of the bag's files", where);
      for (const auto& p : paths) files.push_back(p.as<std::string>());
      if (auto n = info["message_count"]) {
        expected_messages = n.as<uint64_t>();
        have_expected = true;
      }
    } catch (const YAML::Exception& e) {
      fail("{}: {}", where, e.what());
    }
    for (const auto& rel : files) {
      auto path = folder / rel;
      // Foxy wrote the paths relative to the folder's parent ("<bag>/<bag>_0.db3").
      if (!std::filesystem::exists(path, ec) && std::filesystem::exists(folder.parent_path() / rel, ec))
        path = folder.parent_path() / rel;
      if (!std::filesystem::is_regular_file(path, ec))
        fail("{}: relative_file_paths names '{}', which is not a file in the folder", where, rel);
      readers_.push_back(BagReader::open(path));
    }
    // One topic per name across the files; counts add up.
    std::map<std::string, size_t> by_name;
    uint64_t total = 0;
    for (const auto& r : readers_) {
      for (const auto& t : r->topics()) {
        auto [it, inserted] = by_name.try_emplace(t.name, topics_.size());
        if (inserted) {
          topics_.push_back(t);
        } else {
          topics_[it->second].message_count += t.message_count;
        }
        outer_.emplace(&t, it->second);
        total += t.message_count;
      }
    }
    if (have_expected && expected_messages != total)
      own_warnings_.push_back(fmt::format("{}: message_count says {} messages, the files hold {}", where,
                                          expected_messages, total));
    heads_.resize(readers_.size());
  }

  const std::vector<BagTopic>& topics() const override { return topics_; }

  const std::vector<std::string>& warnings() const override {
    all_warnings_ = own_warnings_;
    for (const auto& r : readers_) all_warnings_.insert(all_warnings_.end(), r->warnings().begin(), r->warnings().end());
    return all_warnings_;
  }

  void set_topics(const std::vector<std::string>& names) override {
    if (started_) fail("{}: set_topics() must come before the first next()", folder_.string());
    for (const auto& n : names) {
      if (std::none_of(topics_.begin(), topics_.end(), [&](const BagTopic& t) { return t.name == n; }))
        fail("{}: no topic '{}' in the bag", folder_.string(), n);
    }
    for (const auto& r : readers_) {
      std::vector<std::string> here;
      for (const auto& n : names) {
        if (std::any_of(r->topics().begin(), r->topics().end(), [&](const BagTopic& t) { return t.name == n; }))
          here.push_back(n);
      }
      r->set_topics(here);
    }
  }

  bool next(BagMessage& out) override {
    if (!started_) {
      started_ = true;
      for (size_t i = 0; i < readers_.size(); ++i) advance(i);
    }
    if (heap_.empty()) return false;
    const size_t i = heap_.top().reader;
    heap_.pop();
    BagMessage& h = heads_[i];
    out.topic = &topics_[outer_.at(h.topic)];
    out.log_time_ns = h.log_time_ns;
    std::swap(out.data, h.data);
    out.sequence = sequence_++;
    advance(i);
    return true;
  }

 private:
  struct Item {
    int64_t time;
    size_t reader;
    bool operator<(const Item& o) const { return time != o.time ? time > o.time : reader > o.reader; }
  };
  void advance(size_t i) {
    if (readers_[i]->next(heads_[i])) heap_.push({heads_[i].log_time_ns, i});
  }

  std::filesystem::path folder_;
  std::vector<std::unique_ptr<BagReader>> readers_;
  std::vector<BagTopic> topics_;
  std::map<const BagTopic*, size_t> outer_;
  std::vector<BagMessage> heads_;
  std::priority_queue<Item> heap_;
  std::vector<std::string> own_warnings_;
  mutable std::vector<std::string> all_warnings_;
  bool started_ = false;
  uint64_t sequence_ = 0;
};

}  // namespace

std::unique_ptr<BagReader> open_folder_reader(const std::filesystem::path& folder) {
  return std::make_unique<FolderReader>(folder);
}

std::string rosbag2_metadata_yaml(const BagFileSummary& s) {
  YAML::Emitter y;
  auto time = [&](const char* key, const char* unit, int64_t v) {
    y << YAML::Key << key << YAML::Value << YAML::BeginMap << YAML::Key << unit << YAML::Value << v << YAML::EndMap;
  };
  y << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "version" << YAML::Value << 5;
  y << YAML::Key << "storage_identifier" << YAML::Value << s.storage_identifier;
  time("duration", "nanoseconds", s.duration_ns);
  time("starting_time", "nanoseconds_since_epoch", s.starting_time_ns);
  y << YAML::Key << "message_count" << YAML::Value << s.message_count;
  y << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : s.topics) {
    y << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "name" << YAML::Value << t.name;
    y << YAML::Key << "type" << YAML::Value << t.type;
    y << YAML::Key << "serialization_format" << YAML::Value << t.serialization_format;
    y << YAML::Key << "offered_qos_profiles" << YAML::Value << YAML::DoubleQuoted << t.offered_qos_profiles;
    y << YAML::EndMap << YAML::Key << "message_count" << YAML::Value << t.message_count << YAML::EndMap;
  }
  y << YAML::EndSeq;
  y << YAML::Key << "compression_format" << YAML::Value << YAML::DoubleQuoted << "";
  y << YAML::Key << "compression_mode" << YAML::Value << YAML::DoubleQuoted << "";
  y << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq << s.relative_path << YAML::EndSeq;
  y << YAML::Key << "files" << YAML::Value << YAML::BeginSeq << YAML::BeginMap;
  y << YAML::Key << "path" << YAML::Value << s.relative_path;
  time("starting_time", "nanoseconds_since_epoch", s.starting_time_ns);
  time("duration", "nanoseconds", s.duration_ns);
  y << YAML::Key << "message_count" << YAML::Value << s.message_count;
  y << YAML::EndMap << YAML::EndSeq;
  y << YAML::Key << "custom_data" << YAML::Value << YAML::Null;
  y << YAML::EndMap << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

}  // namespace navee::ros::detail
