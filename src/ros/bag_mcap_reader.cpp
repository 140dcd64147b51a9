// MCAP reader (foxglove/mcap docs/specification/README.md, ros2 profile).
//
// open() reads the footer and summary (schemas, channels, statistics) and then walks the data section
// record by record, reading only record prefixes and chunk headers (one small read per record, a seek
// past each chunk's payload). That walk gives every chunk's time range whether or not the file has chunk
// indexes, finds messages outside chunks, and finds where a cut-off recording ends. Without a summary
// (or statistics) the chunks are decompressed once at open to learn the channels and message counts.
//
// next() merges "segments" (a chunk, or a run of messages outside chunks) in log-time order: segments are
// sorted by message_start_time and a segment is loaded (decompressed, its messages sorted) only when its
// start time is <= the earliest pending message, so only the chunks whose time ranges overlap are held at
// once (one, for a recorder's in-order chunks).

#include <navee/core/error.hpp>
#include <navee/ros/bag.hpp>

#include <algorithm>
#include <limits>
#include <map>
#include <queue>
#include <set>
#include <unordered_map>

#include "ros/bag_internal.hpp"
#include "ros/bag_mcap_format.hpp"

namespace navee::ros::detail {
namespace {

using namespace mcap;

constexpr uint64_t kLooseSegmentBytes = uint64_t{4} << 20;  // runs of messages outside chunks are cut here

struct Schema {
  std::string name, encoding, data;
  bool operator==(const Schema&) const = default;
};

struct Channel {
  uint16_t schema_id = 0;
  std::string topic, message_encoding, qos;
  int64_t topic_index = -1;  // into topics_; -1: defined after open (not in the summary)
  bool wanted = true;
  bool same_as(const Channel& o) const {
    return schema_id == o.schema_id && topic == o.topic && message_encoding == o.message_encoding;
  }
};

struct Segment {
  uint64_t offset = 0;  // of the Chunk record, or of the first message of a run outside chunks
  uint64_t end = 0;     // end of the record(s)
  bool chunk = false;
  uint64_t start_time = 0, end_time = 0;
};

struct ChunkHeader {
  uint64_t start_time, end_time, uncompressed_size;
  uint32_t crc;
  std::string compression;
  uint64_t records_offset, records_size;  // in the file
};

struct Entry {
  uint64_t time;
  size_t data_offset, data_size;  // in the cursor's records
  size_t topic;
};

struct Cursor {
  uint64_t segment_offset;
  std::vector<uint8_t> records;
  std::vector<Entry> entries;
  size_t pos = 0;
};

class McapReader final : public BagReader {
 public:
  explicit McapReader(std::unique_ptr<ByteSource> source) : src_(std::move(source)), name_(src_->name()) { open(); }

  const std::vector<BagTopic>& topics() const override { return topics_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  void set_topics(const std::vector<std::string>& names) override {
    if (started_) fail("{}: set_topics() must come before the first next()", name_);
    std::set<std::string> wanted(names.begin(), names.end());
    for (const auto& n : wanted) {
      if (std::none_of(topics_.begin(), topics_.end(), [&](const BagTopic& t) { return t.name == n; }))
        fail("{}: no topic '{}' in the bag", name_, n);
    }
    for (auto& [id, ch] : channels_) ch.wanted = wanted.contains(ch.topic);
    filtered_ = true;
  }

  bool next(BagMessage& out) override {
    started_ = true;
    while (next_segment_ < segments_.size() &&
           (heap_.empty() || segments_[next_segment_].start_time <= heap_.top().time)) {
      load(segments_[next_segment_++]);
    }
    if (heap_.empty()) {
      finish();
      return false;
    }
    const HeapItem top = heap_.top();
    heap_.pop();
    Cursor& c = *top.cursor;
    const Entry& e = c.entries[c.pos];
    out.topic = &topics_[e.topic];
    out.log_time_ns = static_cast<int64_t>(e.time);
    out.data.assign(c.records.begin() + static_cast<std::ptrdiff_t>(e.data_offset),
                    c.records.begin() + static_cast<std::ptrdiff_t>(e.data_offset + e.data_size));
    out.sequence = sequence_++;
    ++delivered_[e.topic];
    if (++c.pos < c.entries.size()) {
      heap_.push({c.entries[c.pos].time, c.segment_offset, &c});
    } else {
      std::erase_if(active_, [&](const std::unique_ptr<Cursor>& p) { return p.get() == &c; });
    }
    return true;
  }

 private:
  struct HeapItem {
    uint64_t time;
    uint64_t segment_offset;
    Cursor* cursor;
    bool operator<(const HeapItem& o) const {  // std::priority_queue is a max-heap: invert
      return time != o.time ? time > o.time : segment_offset > o.segment_offset;
    }
  };

  // ---- open ----------------------------------------------------------------------------------------

  void open() {
    const uint64_t size = src_->size();
    uint8_t magic[8] = {};
    if (size < 8) fail("{}: {} bytes is too short for an MCAP file (magic is 8 bytes)", name_, size);
    src_->read(0, magic);
    if (std::memcmp(magic, kMagic, 8) != 0) fail("{}: no MCAP magic at offset 0", name_);
    read_footer_and_summary();
    scan_data_section();
    if (!have_counts_) scan_chunks();
    build_topics();
    std::stable_sort(segments_.begin(), segments_.end(), [](const Segment& a, const Segment& b) {
      return a.start_time != b.start_time ? a.start_time < b.start_time : a.offset < b.offset;
    });
    delivered_.assign(topics_.size(), 0);
  }

  std::vector<uint8_t> read_bytes(uint64_t offset, uint64_t n) {
    std::vector<uint8_t> b(static_cast<size_t>(n));
    src_->read(offset, b);
    return b;
  }

  void read_footer_and_summary() {
    const uint64_t size = src_->size();
    constexpr uint64_t kTail = kRecordPrefix + kFooterContent + 8;
    if (size < 8 + kTail) return;
    const auto tail = read_bytes(size - kTail, kTail);
    if (std::memcmp(tail.data() + kTail - 8, kMagic, 8) != 0 || tail[0] != kFooter || le64(tail.data() + 1) != kFooterContent)
      return;
    footer_offset_ = size - kTail;
    has_footer_ = true;
    const Where where{&name_, footer_offset_, kFooter};
    const uint64_t summary_start = le64(tail.data() + 9);
    const uint64_t summary_offset_start = le64(tail.data() + 17);
    const uint32_t summary_crc = le32(tail.data() + 25);
    if (summary_start == 0) return;
    if (summary_start < 8 || summary_start > footer_offset_)
      fail("{}: summary_start {} is outside the file's records (8..{})", where.str(), summary_start, footer_offset_);
    if (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_offset_))
      fail("{}: summary_offset_start {} is outside the summary section ({}..{})", where.str(), summary_offset_start,
           summary_start, footer_offset_);
    summary_start_ = summary_start;
    const auto summary = read_bytes(summary_start, footer_offset_ - summary_start);
    if (summary_crc != 0) {
      const uint32_t crc = crc32_final(crc32_update(crc32_update(kCrc32Init, summary), std::span(tail).first(1 + 8 + 16)));
      if (crc != summary_crc)
        fail("{}: summary_crc is 0x{:08X} but the summary section's CRC32 is 0x{:08X}", where.str(), summary_crc, crc);
    }
    size_t pos = 0;
    while (pos < summary.size()) {
      const uint64_t at = summary_start + pos;
      if (summary.size() - pos < kRecordPrefix)
        fail("{}: summary record at offset {} is cut off by the footer", name_, at);
      const uint8_t op = summary[pos];
      const uint64_t len = le64(summary.data() + pos + 1);
      if (len > summary.size() - pos - kRecordPrefix)
        fail("{}: {} record at offset {}: length {} runs past the summary section (ends at {})", name_, op_name(op), at,
             len, footer_offset_);
      const Where w{&name_, at, op};
      Fields f{std::span<const uint8_t>(summary).subspan(pos + kRecordPrefix, static_cast<size_t>(len)), w};
      if (op == kSchema) {
        read_schema(f);
      } else if (op == kChannel) {
        read_channel(f);
      } else if (op == kStatistics) {
        read_statistics(f);
      }
      pos += static_cast<size_t>(kRecordPrefix + len);
    }
  }

  void read_schema(Fields& f) {
    const uint16_t id = f.u16("id");
    Schema s;
    s.name = f.str("name");
    s.encoding = f.str("encoding");
    const auto data = f.bytes32("data");
    s.data.assign(data.begin(), data.end());
    if (id == 0) return;  // invalid by the spec, ignored
    auto [it, inserted] = schemas_.try_emplace(id, s);
    if (!inserted && !(it->second == s))
      fail("{}: schema {} is defined twice, differently ('{}' and '{}')", f.where().str(), id, it->second.name, s.name);
  }

  void read_channel(Fields& f) {
    const uint16_t id = f.u16("id");
    Channel c;
    c.schema_id = f.u16("schema_id");
    c.topic = f.str("topic");
    c.message_encoding = f.str("message_encoding");
    Fields m = f.sub("metadata");
    while (!m.done()) {
      const auto key = m.str("metadata key");
      const auto value = m.str("metadata value");
      if (key == "offered_qos_profiles") c.qos = value;
    }
    auto it = channels_.find(id);
    if (it == channels_.end()) {
      if (topics_built_) c.wanted = !filtered_;
      channels_.emplace(id, std::move(c));
    } else if (!it->second.same_as(c)) {
      fail("{}: channel {} is defined twice, differently (topic '{}' and '{}')", f.where().str(), id, it->second.topic,
           c.topic);
    }
  }

  void read_statistics(Fields& f) {
    stats_message_count_ = f.u64("message_count");
    f.u16("schema_count");
    f.u32("channel_count");
    f.u32("attachment_count");
    f.u32("metadata_count");
    f.u32("chunk_count");
    f.u64("message_start_time");
    f.u64("message_end_time");
    Fields m = f.sub("channel_message_counts");
    while (!m.done()) {
      const uint16_t id = m.u16("channel_id");
      counts_[id] = m.u64("message_count");
    }
    have_stats_ = true;
  }

  // The data section, record by record, up to DataEnd / the summary / the footer, or (a cut-off file) the
  // last complete record.
  void scan_data_section() {
    const uint64_t limit = summary_start_ != 0 ? summary_start_ : has_footer_ ? footer_offset_ : src_->size();
    uint64_t pos = 8;
    bool first = true;
    bool ended = false;
    constexpr size_t kNone = ~size_t{0};
    size_t loose = kNone;  // index of the run of messages outside chunks being extended
    std::map<uint16_t, uint64_t> loose_counts;
    while (pos < limit) {
      uint8_t prefix[kRecordPrefix];
      if (limit - pos < kRecordPrefix) {
        cut_off(pos, "a record's opcode and length");
        break;
      }
      src_->read(pos, prefix);
      const uint8_t op = prefix[0];
      const uint64_t len = le64(prefix + 1);
      if (len > limit - pos - kRecordPrefix) {
        cut_off(pos, fmt::format("a {} record of {} bytes", op_name(op), len));
        break;
      }
      const Where w{&name_, pos, op};
      const uint64_t content = pos + kRecordPrefix;
      if (first && op != kHeader) fail("{}: expected the Header record after the magic", w.str());
      first = false;
      if (op == kSchema || op == kChannel || op == kHeader) {
        const auto bytes = read_bytes(content, len);
        Fields f(bytes, w);
        if (op == kSchema) read_schema(f);
        if (op == kChannel) read_channel(f);
        if (op == kHeader) {
          f.str("profile");
          f.str("library");
        }
      } else if (op == kMessage) {
        if (len < kMessageHeader) fail("{}: {} bytes is shorter than a Message's {}-byte header", w.str(), len, kMessageHeader);
        uint8_t h[kMessageHeader];
        src_->read(content, h);
        const uint64_t t = le64(h + 6);
        ++loose_counts[le16(h)];
        if (loose == kNone || segments_[loose].end != pos || segments_[loose].end - segments_[loose].offset >= kLooseSegmentBytes) {
          segments_.push_back({pos, pos, false, t, t});
          loose = segments_.size() - 1;
        }
        Segment& run = segments_[loose];
        run.end = content + len;
        run.start_time = std::min(run.start_time, t);
        run.end_time = std::max(run.end_time, t);
      } else if (op == kChunk) {
        const ChunkHeader h = chunk_header(pos, len);
        if (h.end_time < h.start_time)
          fail("{}: message_end_time {} is before message_start_time {}", w.str(), h.end_time, h.start_time);
        segments_.push_back({pos, content + len, true, h.start_time, h.end_time});
        loose = kNone;
      } else if (op == kDataEnd || op == kFooter) {
        ended = true;
        break;
      } else {
        loose = kNone;  // MessageIndex, Attachment, Metadata, summary records, extensions: skipped
      }
      pos = content + len;
    }
    if (first) fail("{}: no complete Header record after the magic (the file has {} bytes)", name_, src_->size());
    if (!has_footer_ && !cut_off_) {
      warnings_.push_back(fmt::format("{}: no MCAP footer (the recording was cut off?); {} at offset {}", name_,
                                      ended ? "read up to the Data End record" : "read up to the end of the file", pos));
    }
    for (const auto& [id, n] : loose_counts) scanned_counts_[id] += n;
    // Statistics give the counts without decompressing anything, if every counted channel is known by now.
    have_counts_ = have_stats_ && std::all_of(counts_.begin(), counts_.end(), [&](const auto& kv) {
      return kv.second == 0 || channels_.contains(kv.first);
    });
  }

  void cut_off(uint64_t pos, const std::string& what) {
    if (has_footer_)
      fail("{}: {} at offset {} runs past the data section (ends at {})", name_, what, pos,
           summary_start_ != 0 ? summary_start_ : footer_offset_);
    warnings_.push_back(fmt::format("{}: truncated at offset {}: {} does not fit in the file ({} bytes); read up to "
                                    "the last complete record (the recording was cut off?)",
                                    name_, pos, what, src_->size()));
    cut_off_ = true;
  }

  ChunkHeader chunk_header(uint64_t pos, uint64_t len) {
    const Where w{&name_, pos, kChunk};
    const uint64_t content = pos + kRecordPrefix;
    constexpr uint64_t kFixed = 8 + 8 + 8 + 4 + 4;
    if (len < kFixed) fail("{}: {} bytes is shorter than a Chunk's {}-byte header", w.str(), len, kFixed + 4 + 8);
    const auto fixed = read_bytes(content, kFixed);
    ChunkHeader h{};
    h.start_time = le64(fixed.data());
    h.end_time = le64(fixed.data() + 8);
    h.uncompressed_size = le64(fixed.data() + 16);
    h.crc = le32(fixed.data() + 24);
    const uint32_t clen = le32(fixed.data() + 28);
    if (uint64_t{clen} + 8 > len - kFixed)
      fail("{}: field 'compression' of {} bytes and 'records' length do not fit in the record's {} bytes", w.str(), clen, len);
    const auto rest = read_bytes(content + kFixed, uint64_t{clen} + 8);
    h.compression.assign(reinterpret_cast<const char*>(rest.data()), clen);
    h.records_size = le64(rest.data() + clen);
    h.records_offset = content + kFixed + clen + 8;
    if (h.records_size != len - kFixed - clen - 8)
      fail("{}: field 'records' says {} bytes but the record holds {}", w.str(), h.records_size, len - kFixed - clen - 8);
    return h;
  }

  // A file without statistics: decompress every chunk once to learn its channels and count its messages.
  void scan_chunks() {
    for (const auto& s : segments_) {
      if (!s.chunk) continue;
      Cursor c = decode(s, /*collect=*/false);
      (void)c;
    }
    counts_ = scanned_counts_;
    have_counts_ = true;
  }

  void build_topics() {
    for (auto& [id, ch] : channels_) {
      BagTopic t;
      t.name = ch.topic;
      t.serialization_format = ch.message_encoding;
      t.offered_qos_profiles = ch.qos;
      if (ch.schema_id != 0) {
        auto s = schemas_.find(ch.schema_id);
        if (s == schemas_.end())
          fail("{}: channel {} ('{}') refers to schema {}, which is not in the file", name_, id, ch.topic, ch.schema_id);
        t.type = s->second.name;
        t.message_definition = s->second.data;
      }
      auto n = counts_.find(id);
      t.message_count = n != counts_.end() ? n->second : 0;
      ch.topic_index = static_cast<int64_t>(topics_.size());
      topics_.push_back(std::move(t));
    }
    for (const auto& [id, n] : counts_) {
      if (n > 0 && !channels_.contains(id))
        fail("{}: the statistics count {} messages on channel {}, which is not defined in the file", name_, n, id);
    }
    topics_built_ = true;
  }

  // ---- reading -------------------------------------------------------------------------------------

  // Reads (and decompresses) one segment; its messages, sorted by log time, when `collect`. Before the
  // topics are built (scan_chunks) it registers the chunk's schemas and channels and counts messages.
  Cursor decode(const Segment& s, bool collect) {
    Cursor c;
    c.segment_offset = s.offset;
    if (s.chunk) {
      const ChunkHeader h = chunk_header(s.offset, s.end - s.offset - kRecordPrefix);
      const std::string where = fmt::format("{}: Chunk at offset {}", name_, s.offset);
      auto payload = read_bytes(h.records_offset, h.records_size);
      if (h.compression.empty()) {
        if (h.uncompressed_size != h.records_size)
          fail("{}: uncompressed chunk holds {} bytes of records but uncompressed_size says {}", where, h.records_size,
               h.uncompressed_size);
        c.records = std::move(payload);
      } else if (h.compression == "zstd") {
        c.records = zstd_decompress(payload, h.uncompressed_size, where);
      } else if (h.compression == "lz4") {
        c.records = lz4_decompress(payload, h.uncompressed_size, where);
      } else {
        fail("{}: unknown compression '{}' (supported: \"\", \"zstd\", \"lz4\")", where, h.compression);
      }
      if (h.crc != 0) {
        const uint32_t crc = crc32(c.records);
        if (crc != h.crc)
          fail("{}: uncompressed_crc is 0x{:08X} but the records' CRC32 is 0x{:08X}", where, h.crc, crc);
      }
    } else {
      c.records = read_bytes(s.offset, s.end - s.offset);
    }
    const std::span<const uint8_t> r(c.records);
    size_t pos = 0;
    while (pos < r.size()) {
      Where w{&name_, s.chunk ? pos : s.offset + pos, 0, s.chunk ? s.offset : Where::kNoChunk};
      if (r.size() - pos < kRecordPrefix)
        fail("{}: {} bytes left, too few for a record's opcode and length", w.str(), r.size() - pos);
      w.op = r[pos];
      const uint64_t len = le64(r.data() + pos + 1);
      if (len > r.size() - pos - kRecordPrefix)
        fail("{}: length {} runs past the end of the records ({} bytes left)", w.str(), len, r.size() - pos - kRecordPrefix);
      const size_t content = pos + kRecordPrefix;
      Fields f(r.subspan(content, static_cast<size_t>(len)), w);
      if (w.op == kSchema) {
        read_schema(f);
      } else if (w.op == kChannel) {
        read_channel(f);
      } else if (w.op == kMessage) {
        const uint16_t channel = f.u16("channel_id");
        f.u32("sequence");
        const uint64_t t = f.u64("log_time");
        f.u64("publish_time");
        auto ch = channels_.find(channel);
        if (ch == channels_.end())
          fail("{}: message on channel {}, which no Channel record before it defines", w.str(), channel);
        if (s.chunk && (t < s.start_time || t > s.end_time))
          fail("{}: log_time {} is outside the chunk's message_start_time..message_end_time ({}..{})", w.str(), t,
               s.start_time, s.end_time);
        if (t > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) fail("{}: log_time {} does not fit in int64 nanoseconds", w.str(), t);
        if (!topics_built_) {
          ++scanned_counts_[channel];
        } else if (collect && ch->second.wanted) {
          if (ch->second.topic_index < 0)
            fail("{}: message on channel {} ('{}'), which is missing from the file's summary", w.str(), channel,
                 ch->second.topic);
          c.entries.push_back({t, content + kMessageHeader, static_cast<size_t>(len - kMessageHeader),
                               static_cast<size_t>(ch->second.topic_index)});
        }
      }
      pos = content + static_cast<size_t>(len);
    }
    std::stable_sort(c.entries.begin(), c.entries.end(), [](const Entry& a, const Entry& b) { return a.time < b.time; });
    return c;
  }

  void load(const Segment& s) {
    auto c = std::make_unique<Cursor>(decode(s, /*collect=*/true));
    if (c->entries.empty()) return;
    heap_.push({c->entries.front().time, c->segment_offset, c.get()});
    active_.push_back(std::move(c));
  }

  void finish() {
    if (finished_) return;
    finished_ = true;
    if (filtered_ || cut_off_) return;
    for (size_t i = 0; i < topics_.size(); ++i) {
      if (delivered_[i] != topics_[i].message_count)
        warnings_.push_back(fmt::format("{}: topic '{}': the statistics say {} messages, the file holds {}", name_,
                                        topics_[i].name, topics_[i].message_count, delivered_[i]));
    }
  }

  std::unique_ptr<ByteSource> src_;
  std::string name_;
  bool has_footer_ = false, have_stats_ = false, have_counts_ = false, cut_off_ = false;
  bool topics_built_ = false, filtered_ = false, started_ = false, finished_ = false;
  uint64_t footer_offset_ = 0, summary_start_ = 0, stats_message_count_ = 0;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::map<uint16_t, uint64_t> counts_, scanned_counts_;
  std::vector<BagTopic> topics_;
  std::vector<std::string> warnings_;
  std::vector<Segment> segments_;
  size_t next_segment_ = 0;
  std::vector<std::unique_ptr<Cursor>> active_;
  std::priority_queue<HeapItem> heap_;
  std::vector<uint64_t> delivered_;
  uint64_t sequence_ = 0;
};

}  // namespace

std::unique_ptr<BagReader> open_mcap_reader(std::unique_ptr<ByteSource> source) {
  return std::make_unique<McapReader>(std::move(source));
}

}  // namespace navee::ros::detail
