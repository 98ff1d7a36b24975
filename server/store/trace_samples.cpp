#include "store/trace_samples.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <memory>
#include <vector>

#include "store/sqlite.hpp"

namespace endoswarm::store {
namespace {

static_assert(std::endian::native == std::endian::little,
              "trace samples are stored little-endian: add byte swapping for this host");

constexpr char sample_format = 1;
constexpr unsigned char flag_carrying = 1, flag_beacon = 2, flag_crashed = 4;

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

void put_length(std::string& out, std::size_t length, const char* what) {
  if (length > 255) throw StoreError(std::string("trace sample: ") + what + " longer than 255");
  out.push_back(static_cast<char>(static_cast<unsigned char>(length)));
}

void put_doubles(std::string& out, const std::vector<double>& values, const char* what) {
  put_length(out, values.size(), what);
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double));
}

// Reads a packed sample front to back, refusing to run past its end.
class SampleReader {
 public:
  explicit SampleReader(std::string_view bytes) : bytes_(bytes) {}
  bool done() const { return position_ == bytes_.size(); }
  template <class T>
  T get() {
    T value;
    std::memcpy(&value, take(sizeof(T)).data(), sizeof(T));
    return value;
  }
  std::size_t length() { return get<unsigned char>(); }
  std::string_view take(std::size_t size) {
    if (bytes_.size() - position_ < size) throw StoreError("malformed trace sample (truncated)");
    const auto part = bytes_.substr(position_, size);
    position_ += size;
    return part;
  }
  void doubles(std::vector<double>& out) {
    const std::size_t count = length();
    const auto bytes = take(count * sizeof(double));
    out.resize(count);
    if (count) std::memcpy(out.data(), bytes.data(), bytes.size());
  }
  void skip_doubles() { take(length() * sizeof(double)); }

 private:
  std::string_view bytes_;
  std::size_t position_ = 0;
};

// --- endoswarm_pack_trace: the aggregate of migration 0004 ---

using PendingRows = std::vector<TraceRowData>;

std::vector<double> doubles_of(sqlite3_value* value) {
  const auto* data = static_cast<const char*>(sqlite3_value_blob(value));
  const auto size = static_cast<std::size_t>(sqlite3_value_bytes(value));
  std::vector<double> values(size / sizeof(double));
  if (data && !values.empty()) std::memcpy(values.data(), data, values.size() * sizeof(double));
  return values;
}

void pack_step(sqlite3_context* context, int, sqlite3_value** args) {
  try {
    auto** pending = static_cast<PendingRows**>(sqlite3_aggregate_context(context, sizeof(void*)));
    if (!pending) return sqlite3_result_error_nomem(context);
    if (!*pending) *pending = new PendingRows();
    TraceRowData row;
    row.robot = sqlite3_value_int(args[0]);
    row.x_m = sqlite3_value_double(args[1]);
    row.y_m = sqlite3_value_double(args[2]);
    row.theta_rad = sqlite3_value_double(args[3]);
    row.speed_mps = sqlite3_value_double(args[4]);
    row.battery = sqlite3_value_double(args[5]);
    row.carrying = sqlite3_value_int(args[6]) != 0;
    row.beacon = sqlite3_value_int(args[7]) != 0;
    row.crashed = sqlite3_value_int(args[8]) != 0;
    if (const auto* text = sqlite3_value_text(args[9]))
      row.behaviour.assign(reinterpret_cast<const char*>(text),
                           static_cast<std::size_t>(sqlite3_value_bytes(args[9])));
    row.activation = doubles_of(args[10]);
    row.concentration = doubles_of(args[11]);
    (*pending)->push_back(std::move(row));
  } catch (const std::exception& e) {
    sqlite3_result_error(context, e.what(), -1);
  }
}

void pack_final(sqlite3_context* context) {
  auto** slot = static_cast<PendingRows**>(sqlite3_aggregate_context(context, 0));
  const std::unique_ptr<PendingRows> pending(slot ? *slot : nullptr);
  try {
    std::string blob;
    begin_trace_sample(blob);
    if (pending) {
      std::stable_sort(pending->begin(), pending->end(),
                       [](const auto& a, const auto& b) { return a.robot < b.robot; });
      for (const auto& row : *pending) append_trace_robot(blob, row);
    }
    sqlite3_result_blob64(context, blob.data(), blob.size(), SQLITE_TRANSIENT);
  } catch (const std::exception& e) {
    sqlite3_result_error(context, e.what(), -1);
  }
}

}  // namespace

void begin_trace_sample(std::string& blob) {
  blob.clear();
  blob.push_back(sample_format);
}

void append_trace_robot(std::string& blob, const TraceRowData& row) {
  put<std::int32_t>(blob, row.robot);
  for (const double value : {row.x_m, row.y_m, row.theta_rad, row.speed_mps, row.battery})
    put(blob, value);
  blob.push_back(static_cast<char>((row.carrying ? flag_carrying : 0) |
                                   (row.beacon ? flag_beacon : 0) |
                                   (row.crashed ? flag_crashed : 0)));
  put_length(blob, row.behaviour.size(), "a behaviour name");
  blob.append(row.behaviour);
  put_doubles(blob, row.activation, "a gland list");
  put_doubles(blob, row.concentration, "a gland list");
}

void for_each_trace_robot(double t_s, std::string_view blob, std::optional<int> only_robot,
                          TraceRowData& scratch,
                          const std::function<void(const TraceRowData&)>& row) {
  SampleReader reader(blob);
  if (reader.get<char>() != sample_format)
    throw StoreError("trace sample in an unknown format (a newer endoswarm wrote it?)");
  while (!reader.done()) {
    const int robot = reader.get<std::int32_t>();
    if (only_robot && robot != *only_robot) {
      reader.take(5 * sizeof(double) + 1);
      reader.take(reader.length());
      reader.skip_doubles();
      reader.skip_doubles();
      continue;
    }
    scratch.t_s = t_s;
    scratch.robot = robot;
    scratch.x_m = reader.get<double>();
    scratch.y_m = reader.get<double>();
    scratch.theta_rad = reader.get<double>();
    scratch.speed_mps = reader.get<double>();
    scratch.battery = reader.get<double>();
    const auto flags = reader.get<unsigned char>();
    scratch.carrying = (flags & flag_carrying) != 0;
    scratch.beacon = (flags & flag_beacon) != 0;
    scratch.crashed = (flags & flag_crashed) != 0;
    scratch.behaviour.assign(reader.take(reader.length()));
    reader.doubles(scratch.activation);
    reader.doubles(scratch.concentration);
    row(scratch);
  }
}

void register_trace_functions(sqlite3* db) {
  if (sqlite3_create_function_v2(db, "endoswarm_pack_trace", 12, SQLITE_UTF8, nullptr, nullptr,
                                 pack_step, pack_final, nullptr) != SQLITE_OK)
    throw StoreError(std::string("registering endoswarm_pack_trace: ") + sqlite3_errmsg(db));
}

}  // namespace endoswarm::store
