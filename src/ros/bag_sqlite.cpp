// rosbag2 sqlite3 storage (.db3): the reader (Humble and Jazzy schemas, and older bags without the schema
// and metadata tables) and a writer of Humble's schema (rosbag2_storage_default_plugins sqlite_storage).

#include <navee/core/error.hpp>
#include <navee/ros/bag.hpp>

#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <map>
#include <set>
#include <unordered_map>

#include "ros/bag_internal.hpp"

namespace navee::ros::detail {
namespace {

class Db {
 public:
  Db(const std::string& path, int flags) : path_(path) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string why = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close_v2(db_);
      db_ = nullptr;
      fail("{}: cannot open as SQLite: {}", path, why);
    }
  }
  ~Db() { sqlite3_close_v2(db_); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  sqlite3* get() const { return db_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void error(std::string_view what) const { fail("{}: {}: {}", path_, what, sqlite3_errmsg(db_)); }
  void exec(const std::string& sql) const {
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) error(sql);
  }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

class Stmt {
 public:
  Stmt(const Db& db, const std::string& sql) : db_(&db) {
    if (sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &st_, nullptr) != SQLITE_OK) db.error(sql);
  }
  ~Stmt() { sqlite3_finalize(st_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  // true: a row; false: done.
  bool step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    db_->error(fmt::format("reading '{}'", sqlite3_sql(st_)));
  }
  void reset() {
    if (sqlite3_reset(st_) != SQLITE_OK) db_->error("sqlite3_reset");
  }
  int type(int col) const { return sqlite3_column_type(st_, col); }
  int64_t i64(int col) const { return sqlite3_column_int64(st_, col); }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(st_, col);
    return p != nullptr ? std::string(reinterpret_cast<const char*>(p), static_cast<size_t>(sqlite3_column_bytes(st_, col)))
                        : std::string();
  }
  std::span<const uint8_t> blob(int col) const {
    const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(st_, col));
    const int n = sqlite3_column_bytes(st_, col);
    return p != nullptr ? std::span<const uint8_t>(p, static_cast<size_t>(n)) : std::span<const uint8_t>();
  }
  void bind(int i, int64_t v) {
    if (sqlite3_bind_int64(st_, i, v) != SQLITE_OK) db_->error("bind");
  }
  void bind(int i, std::string_view v) {
    if (sqlite3_bind_text(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK) db_->error("bind");
  }
  void bind(int i, std::span<const uint8_t> v) {
    if (sqlite3_bind_blob64(st_, i, v.data(), v.size(), SQLITE_TRANSIENT) != SQLITE_OK) db_->error("bind");
  }

 private:
  const Db* db_;
  sqlite3_stmt* st_ = nullptr;
};

std::set<std::string> columns(const Db& db, const std::string& table) {
  std::set<std::string> out;
  Stmt st(db, fmt::format("PRAGMA table_info(\"{}\")", table));
  while (st.step()) out.insert(st.text(1));
  return out;
}

void require_columns(const Db& db, const std::string& table, const std::set<std::string>& have,
                     std::initializer_list<const char*> need) {
  for (const char* c : need) {
    if (!have.contains(c))
      fail("{}: table '{}' has no column '{}' (not a rosbag2 sqlite3 bag, or an unknown schema)", db.path(), table, c);
  }
}

class SqliteReader final : public BagReader {
 public:
  explicit SqliteReader(const std::filesystem::path& path)
      : db_(path.string(), SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX) {
    std::set<std::string> tables;
    {
      Stmt st(db_, "SELECT name FROM sqlite_master WHERE type = 'table'");
      while (st.step()) tables.insert(st.text(0));
    }
    for (const char* t : {"topics", "messages"}) {
      if (!tables.contains(t))
        fail("{}: no '{}' table: not a rosbag2 sqlite3 bag (tables: {})", db_.path(), t, fmt::join(tables, ", "));
    }
    const auto topic_cols = columns(db_, "topics");
    require_columns(db_, "topics", topic_cols, {"id", "name", "type", "serialization_format"});
    require_columns(db_, "messages", columns(db_, "messages"), {"id", "topic_id", "timestamp", "data"});

    std::map<std::string, std::string> definitions;  // Jazzy: topic_type -> encoded_message_definition
    if (tables.contains("message_definitions")) {
      const auto cols = columns(db_, "message_definitions");
      require_columns(db_, "message_definitions", cols, {"topic_type", "encoded_message_definition"});
      Stmt st(db_, "SELECT topic_type, encoded_message_definition FROM message_definitions");
      while (st.step()) definitions.emplace(st.text(0), st.text(1));
    }
    const bool has_qos = topic_cols.contains("offered_qos_profiles");
    Stmt st(db_, fmt::format("SELECT id, name, type, serialization_format, {} FROM topics ORDER BY id",
                             has_qos ? "offered_qos_profiles" : "''"));
    while (st.step()) {
      if (st.type(0) != SQLITE_INTEGER) fail("{}: topics: a row's id is not an integer", db_.path());
      BagTopic t;
      t.name = st.text(1);
      t.type = st.text(2);
      t.serialization_format = st.text(3);
      t.offered_qos_profiles = st.text(4);
      if (auto d = definitions.find(t.type); d != definitions.end()) t.message_definition = d->second;
      index_.emplace(st.i64(0), topics_.size());
      ids_.push_back(st.i64(0));
      topics_.push_back(std::move(t));
    }
    Stmt counts(db_, "SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id");
    while (counts.step()) {
      auto it = index_.find(counts.i64(0));
      if (it == index_.end() || counts.type(0) != SQLITE_INTEGER)
        fail("{}: {} messages have topic_id {}, which is not in the topics table", db_.path(), counts.i64(1),
             counts.text(0));
      topics_[it->second].message_count = static_cast<uint64_t>(counts.i64(1));
    }
  }

  const std::vector<BagTopic>& topics() const override { return topics_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  void set_topics(const std::vector<std::string>& names) override {
    if (rows_) fail("{}: set_topics() must come before the first next()", db_.path());
    std::set<int64_t> ids;
    for (const auto& n : names) {
      bool found = false;
      for (size_t i = 0; i < topics_.size(); ++i) {
        if (topics_[i].name == n) {
          ids.insert(ids_[i]);
          found = true;
        }
      }
      if (!found) fail("{}: no topic '{}' in the bag", db_.path(), n);
    }
    filter_ = fmt::format(" WHERE topic_id IN ({})", fmt::join(ids, ","));
  }

  bool next(BagMessage& out) override {
    if (!rows_) {
      // Streamed: one row at a time (the timestamp index rosbag2 creates gives the order without a sort).
      rows_ = std::make_unique<Stmt>(db_, "SELECT id, topic_id, timestamp, data FROM messages" + filter_ +
                                              " ORDER BY timestamp, id");
    }
    if (done_ || !rows_->step()) {
      done_ = true;  // a finished statement would start over on the next step
      return false;
    }
    auto it = index_.find(rows_->i64(1));
    if (it == index_.end())
      fail("{}: messages row {}: topic_id {} is not in the topics table", db_.path(), rows_->i64(0), rows_->text(1));
    if (rows_->type(2) != SQLITE_INTEGER)
      fail("{}: messages row {}: timestamp '{}' is not an integer", db_.path(), rows_->i64(0), rows_->text(2));
    const int data_type = rows_->type(3);
    if (data_type != SQLITE_BLOB && data_type != SQLITE_NULL)
      fail("{}: messages row {}: data is not a BLOB", db_.path(), rows_->i64(0));
    out.topic = &topics_[it->second];
    out.log_time_ns = rows_->i64(2);
    const auto data = rows_->blob(3);
    out.data.assign(data.begin(), data.end());
    out.sequence = sequence_++;
    return true;
  }

 private:
  Db db_;
  std::vector<BagTopic> topics_;
  std::vector<int64_t> ids_;
  std::unordered_map<int64_t, size_t> index_;
  std::vector<std::string> warnings_;
  std::string filter_;
  std::unique_ptr<Stmt> rows_;
  bool done_ = false;
  uint64_t sequence_ = 0;
};

class SqliteWriter final : public BagWriter {
 public:
  SqliteWriter(const std::filesystem::path& path, size_t batch_bytes)
      : path_(path), db_(replace(path), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX),
        batch_bytes_(batch_bytes) {
    db_.exec("PRAGMA journal_mode = MEMORY");
    db_.exec("PRAGMA synchronous = NORMAL");
    db_.exec("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL)");
    db_.exec("CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL)");
    db_.exec("CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
             "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL)");
    db_.exec("CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, "
             "data BLOB NOT NULL)");
    db_.exec("CREATE INDEX timestamp_idx ON messages (timestamp ASC)");
    db_.exec("INSERT INTO schema (schema_version, ros_distro) VALUES (3, 'humble')");
    insert_topic_ = std::make_unique<Stmt>(
        db_, "INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles) VALUES (?, ?, ?, ?, ?)");
    insert_message_ = std::make_unique<Stmt>(db_, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)");
    db_.exec("BEGIN TRANSACTION");
  }
  ~SqliteWriter() override {
    try {
      close();
    } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
    }
  }

  void add_topic(const BagTopic& topic) override {
    check_open();
    if (by_name_.contains(topic.name)) fail("{}: topic '{}' is added twice", path_.string(), topic.name);
    BagTopic t = topic;
    if (t.serialization_format.empty()) t.serialization_format = "cdr";
    t.message_count = 0;
    const auto id = static_cast<int64_t>(topics_.size() + 1);
    insert_topic_->bind(1, id);
    insert_topic_->bind(2, std::string_view(t.name));
    insert_topic_->bind(3, std::string_view(t.type));
    insert_topic_->bind(4, std::string_view(t.serialization_format));
    insert_topic_->bind(5, std::string_view(t.offered_qos_profiles));
    insert_topic_->step();
    insert_topic_->reset();
    by_name_.emplace(t.name, topics_.size());
    topics_.push_back(std::move(t));
  }

  void write(std::string_view topic, int64_t log_time_ns, std::span<const uint8_t> data) override {
    check_open();
    auto it = by_name_.find(std::string(topic));
    if (it == by_name_.end()) fail("{}: message on topic '{}', which was not added (add_topic first)", path_.string(), topic);
    insert_message_->bind(1, static_cast<int64_t>(it->second + 1));
    insert_message_->bind(2, log_time_ns);
    insert_message_->bind(3, data);
    insert_message_->step();
    insert_message_->reset();
    ++topics_[it->second].message_count;
    start_ = count_ == 0 ? log_time_ns : std::min(start_, log_time_ns);
    end_ = count_ == 0 ? log_time_ns : std::max(end_, log_time_ns);
    ++count_;
    batch_ += data.size();
    if (batch_ >= batch_bytes_) {
      db_.exec("COMMIT");
      db_.exec("BEGIN TRANSACTION");
      batch_ = 0;
    }
  }

  void close() override {
    if (closed_) return;
    closed_ = true;
    BagFileSummary s;
    s.storage_identifier = "sqlite3";
    s.relative_path = path_.filename().string();
    s.topics = topics_;
    s.starting_time_ns = start_;
    s.duration_ns = end_ - start_;
    s.message_count = count_;
    Stmt meta(db_, "INSERT INTO metadata (metadata_version, metadata) VALUES (5, ?)");
    const std::string yaml = rosbag2_metadata_yaml(s);
    meta.bind(1, std::string_view(yaml));
    meta.step();
    db_.exec("COMMIT");
    insert_topic_.reset();
    insert_message_.reset();
  }

 private:
  static std::string replace(const std::filesystem::path& path) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return path.string();
  }
  void check_open() const {
    if (closed_) fail("{}: the writer is closed", path_.string());
  }

  std::filesystem::path path_;
  Db db_;
  size_t batch_bytes_;
  std::unique_ptr<Stmt> insert_topic_, insert_message_;
  std::vector<BagTopic> topics_;
  std::unordered_map<std::string, size_t> by_name_;
  int64_t start_ = 0, end_ = 0;
  uint64_t count_ = 0;
  size_t batch_ = 0;
  bool closed_ = false;
};

}  // namespace

std::unique_ptr<BagReader> open_sqlite_reader(const std::filesystem::path& path) {
  return std::make_unique<SqliteReader>(path);
}

std::unique_ptr<BagWriter> create_sqlite_writer(const std::filesystem::path& path, size_t batch_bytes) {
  return std::make_unique<SqliteWriter>(path, batch_bytes);
}

}  // namespace navee::ros::detail
