// rosbag2's bag folder (metadata.yaml, read with yaml-cpp) and its sqlite3 storage (read with
// libsqlite3: tables `topics` and `messages`, as rosbag2_storage_default_plugins writes them).
#include <algorithm>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include <sqlite3.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include "mvf/ros/bag.h"
#include "mvf/ros/decompress.h"

namespace mvf {
namespace {

class SqliteBag : public Bag {
 public:
  explicit SqliteBag(const std::filesystem::path& file) : path_(file) {
    if (!std::filesystem::is_regular_file(file)) throw std::runtime_error(file.string() + ": no such file");
    if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) Fail("cannot open as sqlite3");
  }
  ~SqliteBag() override { sqlite3_close(db_); }

  const std::filesystem::path& path() const override { return path_; }

  void ForEachMessage(const std::function<void(const BagMessage&)>& visit) const override {
    struct Topic {
      std::string name, type;
      bool cdr = false;
    };
    std::map<std::int64_t, Topic> topics;
    Query("SELECT id, name, type, serialization_format FROM topics", [&](sqlite3_stmt* row) {
      topics[sqlite3_column_int64(row, 0)] = {Text(row, 1), Text(row, 2), Text(row, 3) == "cdr"};
    });
    std::string where;
    Query("SELECT id, topic_id, timestamp, data FROM messages ORDER BY timestamp, id", [&](sqlite3_stmt* row) {
      where = path_.string() + ": message id " + std::to_string(sqlite3_column_int64(row, 0));
      const auto topic = topics.find(sqlite3_column_int64(row, 1));
      if (topic == topics.end()) throw std::runtime_error(where + ": topic id " + std::to_string(sqlite3_column_int64(row, 1)) + " is not in the topics table");
      if (!topic->second.cdr) return;
      BagMessage message;
      message.topic = topic->second.name;
      message.type = topic->second.type;
      message.wire = RosWire::kCdr;
      message.log_time_ns = sqlite3_column_int64(row, 2);
      const void* blob = sqlite3_column_blob(row, 3);
      message.data = {static_cast<const std::uint8_t*>(blob), static_cast<std::size_t>(sqlite3_column_bytes(row, 3))};
      message.where = where;
      visit(message);
    });
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw std::runtime_error(path_.string() + ": " + problem + " (" + (db_ ? sqlite3_errmsg(db_) : "no database") + ")");
  }
  static std::string Text(sqlite3_stmt* row, int column) {
    const unsigned char* text = sqlite3_column_text(row, column);
    return text ? reinterpret_cast<const char*>(text) : "";
  }
  void Query(const char* sql, const std::function<void(sqlite3_stmt*)>& each_row) const {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db_, sql, -1, &statement, nullptr) != SQLITE_OK) Fail(std::string("not a rosbag2 sqlite3 file: ") + sql);
    std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> owner(statement, sqlite3_finalize);
    int status;
    while ((status = sqlite3_step(statement)) == SQLITE_ROW) each_row(statement);
    if (status != SQLITE_DONE) Fail(std::string("reading failed: ") + sql);
  }

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

// A folder of this process's own for the decompressed storage files of a bag compressed per
// file, removed with the bag.
class ScratchFolder {
 public:
  ScratchFolder() {
    path_ = std::filesystem::temp_directory_path() / ("mvf_bag_" + std::to_string(getpid()) + "_" + std::to_string(next_++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  static inline int next_ = 0;
  std::filesystem::path path_;
};

// The files of a bag folder, in order, each opened by its storage; messages compressed one by one
// (compression_mode MESSAGE) are decompressed for the visitor.
class BagFolder : public Bag {
 public:
  BagFolder(std::filesystem::path folder, std::vector<std::unique_ptr<Bag>> files, bool message_compressed,
            std::unique_ptr<ScratchFolder> scratch)
      : path_(std::move(folder)), files_(std::move(files)), message_compressed_(message_compressed), scratch_(std::move(scratch)) {}
  ~BagFolder() override { files_.clear(); }  // the storage files close before the scratch folder goes
  const std::filesystem::path& path() const override { return path_; }
  void ForEachMessage(const std::function<void(const BagMessage&)>& visit) const override {
    for (const std::unique_ptr<Bag>& file : files_) {
      if (!message_compressed_) {
        file->ForEachMessage(visit);
        continue;
      }
      file->ForEachMessage([&](const BagMessage& message) {
        const ByteBuffer data = DecompressZstdFrame(message.data, std::string(message.where));
        BagMessage plain = message;
        plain.data = data.bytes();
        visit(plain);
      });
    }
  }

 private:
  std::filesystem::path path_;
  std::vector<std::unique_ptr<Bag>> files_;
  bool message_compressed_;
  std::unique_ptr<ScratchFolder> scratch_;
};

std::unique_ptr<Bag> OpenStorageFile(const std::filesystem::path& file, const std::string& storage) {
  if (storage == "mcap") return OpenMcap(file);
  return OpenSqliteBag(file);
}

}  // namespace

std::unique_ptr<Bag> OpenSqliteBag(const std::filesystem::path& file) { return std::make_unique<SqliteBag>(file); }

std::unique_ptr<Bag> OpenRos2Bag(const std::filesystem::path& path) {
  if (std::filesystem::is_regular_file(path)) {
    if (path.extension() == ".mcap") return OpenMcap(path);
    if (path.extension() == ".db3") return OpenSqliteBag(path);
    throw std::runtime_error(path.string() + ": not a ROS 2 bag (a folder with metadata.yaml, a .mcap or a .db3 file)");
  }
  const std::filesystem::path metadata = path / "metadata.yaml";
  if (!std::filesystem::is_regular_file(metadata)) {
    throw std::runtime_error(path.string() + ": not a ROS 2 bag (no metadata.yaml; a bag folder, a .mcap or a .db3 file)");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(metadata.string());
  } catch (const YAML::Exception& error) {
    throw std::runtime_error(metadata.string() + ": " + error.what());
  }
  const YAML::Node info = root["rosbag2_bagfile_information"];
  const auto fail = [&](const std::string& field, const std::string& problem) {
    throw std::runtime_error(metadata.string() + ": rosbag2_bagfile_information." + field + ": " + problem);
  };
  if (!info.IsMap()) throw std::runtime_error(metadata.string() + ": rosbag2_bagfile_information: missing");
  try {
    const std::string storage = info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "";
    if (storage != "mcap" && storage != "sqlite3") fail("storage_identifier", "'" + storage + "' (known: mcap, sqlite3)");
    // rosbag2's compression: zstd, of each storage file (FILE) or of each message (MESSAGE).
    std::string mode = info["compression_mode"] ? info["compression_mode"].as<std::string>() : "";
    std::transform(mode.begin(), mode.end(), mode.begin(), [](unsigned char c) { return std::toupper(c); });
    if (mode == "NONE") mode.clear();
    if (!mode.empty() && mode != "FILE" && mode != "MESSAGE") fail("compression_mode", "'" + mode + "' (known: none, file, message)");
    const std::string format = info["compression_format"] ? info["compression_format"].as<std::string>() : "";
    if (!mode.empty() && format != "zstd") fail("compression_format", "'" + format + "' (known: zstd)");
    const YAML::Node files = info["relative_file_paths"];
    if (!files.IsSequence() || files.size() == 0) fail("relative_file_paths", "missing or empty");
    std::unique_ptr<ScratchFolder> scratch = mode == "FILE" ? std::make_unique<ScratchFolder>() : nullptr;
    std::vector<std::unique_ptr<Bag>> bags;
    for (const YAML::Node& file : files) {
      std::filesystem::path storage_file = path / file.as<std::string>();
      if (!std::filesystem::is_regular_file(storage_file)) fail("relative_file_paths", storage_file.string() + ": no such file");
      if (scratch) {
        const std::filesystem::path plain = scratch->path() / storage_file.filename().replace_extension();
        DecompressZstdFile(storage_file, plain);
        storage_file = plain;
      }
      bags.push_back(OpenStorageFile(storage_file, storage));
    }
    return std::make_unique<BagFolder>(path, std::move(bags), mode == "MESSAGE", std::move(scratch));
  } catch (const YAML::Exception& error) {
    throw std::runtime_error(metadata.string() + ": " + error.what());
  }
}

}  // namespace mvf
