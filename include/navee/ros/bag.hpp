#pragma once
// rosbag2 recordings without ROS: read and write the two storage formats of `ros2 bag` (sqlite3 `.db3`,
// Humble's default, and MCAP `.mcap`, the default since Iron) and rosbag2 folders (metadata.yaml plus
// split files). Messages are opaque serialized bytes (for ROS 2: the 4-byte encapsulation header plus the
// CDR body); decoding them is the CDR codec's business (navee/ros/cdr*.hpp). See docs/rosbag2.md.
//
// Every input is untrusted: a bad record, a truncated file, a bad CRC, a chunk that does not decompress to
// its stated size, a message on an unknown channel or a database without the rosbag2 tables is a
// navee::Error naming the file, the byte offset and the record or field. A recording that was cut off
// (an MCAP file without its footer) is read up to its last complete record, with a warning.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::ros {

struct BagTopic {
  std::string name;                  // "/sensing/camera/traffic_light/image_raw"
  std::string type;                  // "sensor_msgs/msg/Image"
  std::string serialization_format;  // "cdr"
  std::string offered_qos_profiles;  // rosbag2's YAML list of QoS profiles, "" if none was recorded
  std::string message_definition;    // MCAP schema text or db3 message_definitions (Jazzy), "" if none
  uint64_t message_count = 0;        // in the whole bag (all files of a folder)
};

struct BagMessage {
  const BagTopic* topic = nullptr;  // points into the reader's topics(); valid while the reader lives
  int64_t log_time_ns = 0;          // the recorder's receive time (db3 `timestamp`, MCAP `log_time`)
  std::vector<uint8_t> data;        // the serialized message, exactly as recorded
  uint64_t sequence = 0;            // 0, 1, 2, ...: position among the messages this reader has returned
};

enum class BagFormat { sqlite3, mcap };
enum class BagCompression { none, zstd, lz4 };

// Reads messages in log-time order across the whole bag (ties keep file order). Single-pass: next()
// streams the file; MCAP chunks are decompressed one at a time (several only while their time ranges
// overlap), db3 rows come from one prepared `ORDER BY timestamp` statement.
class BagReader {
 public:
  // A `.db3` or `.mcap` file (picked by its magic bytes, not its name), or a rosbag2 folder (or its
  // metadata.yaml): every file in relative_file_paths is read, merged into one log-time order.
  static std::unique_ptr<BagReader> open(const std::filesystem::path& path_or_folder);
  // An MCAP file held in memory (tests, fuzzing); `bytes` must outlive the reader. `name` is used in errors.
  static std::unique_ptr<BagReader> open_mcap(std::span<const uint8_t> bytes, std::string name = "<memory>");

  virtual ~BagReader();
  BagReader() = default;
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  virtual const std::vector<BagTopic>& topics() const = 0;
  // The next message in log-time order into `out` (its buffer is reused); false at the end of the bag.
  virtual bool next(BagMessage& out) = 0;
  // Only these topics from now on (call before the first next()); a name not in the bag is an error.
  virtual void set_topics(const std::vector<std::string>& names) = 0;
  // What was tolerated: a cut-off MCAP file (naming the offset of the first incomplete record), counts
  // that disagree with the file's statistics, ...
  virtual const std::vector<std::string>& warnings() const = 0;
};

// Writes one bag file the ROS 2 tools read: a db3 with Humble's schema (schema, metadata with the bag's
// metadata YAML, topics, messages, timestamp index) or an MCAP file with the ros2 profile as
// rosbag2_storage_mcap writes it (schemas, channels, chunks followed by their message indexes, a summary
// with schemas, channels, statistics and chunk indexes, summary offsets, footer). Messages may come in any
// time order. Compression applies to MCAP chunks only (a db3 must use BagCompression::none); chunk_bytes
// is the uncompressed size at which an MCAP chunk is closed (for db3: the bytes per committed transaction).
class BagWriter {
 public:
  static std::unique_ptr<BagWriter> create(const std::filesystem::path& path, BagFormat format,
                                           BagCompression compression = BagCompression::none,
                                           size_t chunk_bytes = size_t{1} << 20);
  virtual ~BagWriter();  // closes the file if close() was not called (errors are then swallowed)
  BagWriter() = default;
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // A topic before its first message; message_count is ignored (the writer counts).
  virtual void add_topic(const BagTopic& topic) = 0;
  virtual void write(std::string_view topic, int64_t log_time_ns, std::span<const uint8_t> data) = 0;
  // Writes the index/summary and closes the file; a file is only complete after close().
  virtual void close() = 0;
};

}  // namespace navee::ros
