// MCAP writer with the ros2 profile, laid out like rosbag2_storage_mcap (through the mcap C++ library)
// writes it: magic, Header{profile "ros2"}, then chunks (schemas and channels go into the chunk that is
// open when the topic is added; messages in write order) each followed by one MessageIndex per channel,
// DataEnd with the data section's CRC, a summary (Schema, Channel, Statistics and ChunkIndex groups),
// SummaryOffset records for the groups, Footer with the summary CRC, magic.

#include <navee/core/error.hpp>
#include <navee/ros/bag.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <unordered_map>

#include "ros/bag_internal.hpp"
#include "ros/bag_mcap_format.hpp"

namespace navee::ros::detail {
namespace {

using namespace mcap;

struct ChannelOut {
  uint16_t id;
  uint16_t schema_id;
  BagTopic topic;
  uint32_t sequence = 0;
  uint64_t count = 0;
};

class McapWriter final : public BagWriter {
 public:
  McapWriter(const std::filesystem::path& path, BagCompression compression, size_t chunk_bytes)
      : path_(path.string()), compression_(compression), chunk_bytes_(chunk_bytes) {
    file_ = std::fopen(path_.c_str(), "wb");
    if (file_ == nullptr) fail("{}: cannot create: {}", path_, std::strerror(errno));
    Out o;
    o.raw(std::span<const uint8_t>(kMagic));
    const size_t at = o.begin_record(kHeader);
    o.str("ros2");
    o.str("navee");
    o.finish_record(at);
    emit(o.bytes);
  }
  ~McapWriter() override {
    try {
      close();
    } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
    }
    if (file_ != nullptr) std::fclose(file_);
  }

  void add_topic(const BagTopic& topic) override {
    check_open();
    if (by_topic_.contains(topic.name)) fail("{}: topic '{}' is added twice", path_, topic.name);
    if (channels_.size() >= 0xFFFF) fail("{}: too many topics for MCAP's 16-bit channel ids", path_);
    uint16_t schema_id = 0;
    if (!topic.type.empty()) {
      const auto key = std::make_pair(topic.type, topic.message_definition);
      auto it = schema_ids_.find(key);
      if (it == schema_ids_.end()) {
        schema_id = static_cast<uint16_t>(schema_ids_.size() + 1);
        schema_ids_.emplace(key, schema_id);
        schema_record(chunk_, schema_id, topic.type, topic.message_definition);
        schema_record(summary_schemas_, schema_id, topic.type, topic.message_definition);
      } else {
        schema_id = it->second;
      }
    }
    ChannelOut ch{static_cast<uint16_t>(channels_.size() + 1), schema_id, topic};
    if (ch.topic.serialization_format.empty()) ch.topic.serialization_format = "cdr";
    channel_record(chunk_, ch);
    channel_record(summary_channels_, ch);
    by_topic_.emplace(topic.name, channels_.size());
    channels_.push_back(std::move(ch));
  }

  void write(std::string_view topic, int64_t log_time_ns, std::span<const uint8_t> data) override {
    check_open();
    auto it = by_topic_.find(std::string(topic));
    if (it == by_topic_.end()) fail("{}: message on topic '{}', which was not added (add_topic first)", path_, topic);
    if (log_time_ns < 0) fail("{}: topic '{}': log time {} ns is negative (MCAP times are unsigned)", path_, topic, log_time_ns);
    ChannelOut& ch = channels_[it->second];
    const auto t = static_cast<uint64_t>(log_time_ns);
    index_[ch.id].push_back({t, chunk_.bytes.size()});
    const size_t at = chunk_.begin_record(kMessage);
    chunk_.u16(ch.id);
    chunk_.u32(ch.sequence++);
    chunk_.u64(t);
    chunk_.u64(t);
    chunk_.raw(data);
    chunk_.finish_record(at);
    ++ch.count;
    ++message_count_;
    chunk_start_ = chunk_messages_ == 0 ? t : std::min(chunk_start_, t);
    chunk_end_ = chunk_messages_ == 0 ? t : std::max(chunk_end_, t);
    ++chunk_messages_;
    file_start_ = message_count_ == 1 ? t : std::min(file_start_, t);
    file_end_ = message_count_ == 1 ? t : std::max(file_end_, t);
    if (chunk_.bytes.size() >= chunk_bytes_) flush_chunk();
  }

  void close() override {
    if (closed_) return;
    closed_ = true;
    flush_chunk();
    Out o;
    const size_t de = o.begin_record(kDataEnd);
    o.u32(crc32_final(crc32_update(data_crc_, {})));
    o.finish_record(de);
    emit(o.bytes);
    in_data_ = false;

    // Summary, grouped by opcode; a SummaryOffset record per group.
    const uint64_t summary_start = pos_;
    Out s;
    struct Group {
      uint8_t op;
      uint64_t start, length;
    };
    std::vector<Group> groups;
    auto group = [&](uint8_t op, const std::vector<uint8_t>& bytes) {
      if (bytes.empty()) return;
      groups.push_back({op, summary_start + s.bytes.size(), bytes.size()});
      s.raw(bytes);
    };
    group(kSchema, summary_schemas_.bytes);
    group(kChannel, summary_channels_.bytes);
    Out stats;
    const size_t st = stats.begin_record(kStatistics);
    stats.u64(message_count_);
    stats.u16(static_cast<uint16_t>(schema_ids_.size()));
    stats.u32(static_cast<uint32_t>(channels_.size()));
    stats.u32(0);  // attachments
    stats.u32(0);  // metadata
    stats.u32(chunk_count_);
    stats.u64(message_count_ > 0 ? file_start_ : 0);
    stats.u64(message_count_ > 0 ? file_end_ : 0);
    const size_t counts = stats.begin_len32();
    for (const auto& ch : channels_) {
      stats.u16(ch.id);
      stats.u64(ch.count);
    }
    stats.finish_len32(counts);
    stats.finish_record(st);
    group(kStatistics, stats.bytes);
    group(kChunkIndex, chunk_indexes_.bytes);
    const uint64_t summary_offset_start = summary_start + s.bytes.size();
    for (const auto& g : groups) {
      const size_t at = s.begin_record(kSummaryOffset);
      s.u8(g.op);
      s.u64(g.start);
      s.u64(g.length);
      s.finish_record(at);
    }
    s.u8(kFooter);
    s.u64(kFooterContent);
    s.u64(summary_start);
    s.u64(summary_offset_start);
    s.u32(crc32(s.bytes));  // everything from the summary start through summary_offset_start
    s.raw(std::span<const uint8_t>(kMagic));
    emit(s.bytes);
    FILE* f = file_;
    file_ = nullptr;
    if (std::fflush(f) != 0 || std::ferror(f) != 0) {
      std::fclose(f);
      fail("{}: write error: {}", path_, std::strerror(errno));
    }
    if (std::fclose(f) != 0) fail("{}: close failed: {}", path_, std::strerror(errno));
  }

 private:
  void check_open() const {
    if (closed_) fail("{}: the writer is closed", path_);
  }

  static void schema_record(Out& o, uint16_t id, const std::string& type, const std::string& definition) {
    const size_t at = o.begin_record(kSchema);
    o.u16(id);
    o.str(type);
    o.str("ros2msg");
    o.str(definition);
    o.finish_record(at);
  }

  static void channel_record(Out& o, const ChannelOut& ch) {
    const size_t at = o.begin_record(kChannel);
    o.u16(ch.id);
    o.u16(ch.schema_id);
    o.str(ch.topic.name);
    o.str(ch.topic.serialization_format);
    const size_t map = o.begin_len32();
    o.str("offered_qos_profiles");
    o.str(ch.topic.offered_qos_profiles);
    o.finish_len32(map);
    o.finish_record(at);
  }

  void emit(std::span<const uint8_t> bytes) {
    if (file_ == nullptr) fail("{}: the writer is closed", path_);
    if (bytes.empty()) return;
    if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
      fail("{}: write error at offset {}: {}", path_, pos_, std::strerror(errno));
    if (in_data_) data_crc_ = crc32_update(data_crc_, bytes);
    pos_ += bytes.size();
  }

  void flush_chunk() {
    if (chunk_.bytes.empty()) return;
    const std::vector<uint8_t>& records = chunk_.bytes;
    std::vector<uint8_t> compressed;
    const char* compression = "";
    if (compression_ == BagCompression::zstd) {
      compressed = zstd_compress(records);
      compression = "zstd";
    } else if (compression_ == BagCompression::lz4) {
      compressed = lz4_compress(records);
      compression = "lz4";
    }
    const std::span<const uint8_t> payload = compression_ == BagCompression::none ? std::span(records) : std::span(compressed);
    const uint64_t start = chunk_messages_ > 0 ? chunk_start_ : 0;
    const uint64_t end = chunk_messages_ > 0 ? chunk_end_ : 0;
    Out o;
    const size_t at = o.begin_record(kChunk);
    o.u64(start);
    o.u64(end);
    o.u64(records.size());
    o.u32(crc32(records));
    o.str(compression);
    o.u64(payload.size());
    o.raw(payload);
    o.finish_record(at);
    const uint64_t chunk_offset = pos_;
    const uint64_t chunk_length = o.bytes.size();
    std::vector<std::pair<uint16_t, uint64_t>> index_offsets;
    for (const auto& [channel, entries] : index_) {
      index_offsets.emplace_back(channel, chunk_offset + o.bytes.size());
      const size_t mi = o.begin_record(kMessageIndex);
      o.u16(channel);
      const size_t arr = o.begin_len32();
      for (const auto& [t, offset] : entries) {
        o.u64(t);
        o.u64(offset);
      }
      o.finish_len32(arr);
      o.finish_record(mi);
    }
    const uint64_t index_length = o.bytes.size() - chunk_length;
    emit(o.bytes);

    Out& ci = chunk_indexes_;
    const size_t c = ci.begin_record(kChunkIndex);
    ci.u64(start);
    ci.u64(end);
    ci.u64(chunk_offset);
    ci.u64(chunk_length);
    const size_t map = ci.begin_len32();
    for (const auto& [channel, offset] : index_offsets) {
      ci.u16(channel);
      ci.u64(offset);
    }
    ci.finish_len32(map);
    ci.u64(index_length);
    ci.str(compression);
    ci.u64(payload.size());
    ci.u64(records.size());
    ci.finish_record(c);

    ++chunk_count_;
    chunk_.bytes.clear();
    index_.clear();
    chunk_messages_ = 0;
  }

  std::string path_;
  BagCompression compression_;
  size_t chunk_bytes_;
  std::FILE* file_ = nullptr;
  uint64_t pos_ = 0;
  bool in_data_ = true, closed_ = false;
  uint32_t data_crc_ = kCrc32Init;
  Out chunk_, summary_schemas_, summary_channels_, chunk_indexes_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> index_;  // channel -> (log_time, offset)
  std::map<std::pair<std::string, std::string>, uint16_t> schema_ids_;
  std::vector<ChannelOut> channels_;
  std::unordered_map<std::string, size_t> by_topic_;
  uint64_t message_count_ = 0, chunk_messages_ = 0;
  uint64_t chunk_start_ = 0, chunk_end_ = 0, file_start_ = 0, file_end_ = 0;
  uint32_t chunk_count_ = 0;
};

}  // namespace

std::unique_ptr<BagWriter> create_mcap_writer(const std::filesystem::path& path, BagCompression compression,
                                              size_t chunk_bytes) {
  return std::make_unique<McapWriter>(path, compression, chunk_bytes);
}

}  // namespace navee::ros::detail
