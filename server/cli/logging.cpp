#include "cli/logging.hpp"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/spdlog.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string_view>

#include "cli/commands.hpp"
#include "service/api.hpp"
#include "service/service.hpp"

namespace endoswarm::cli {
namespace {

constexpr const char* text_pattern = "%Y-%m-%dT%H:%M:%S.%e%z %l %v";

// Standard output through stdio's buffer, flushed only when asked: access lines
// at debug cost no write(2) each.
class BufferedStdoutSink final : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& message) override {
    spdlog::memory_buf_t line;
    formatter_->format(message, line);
    std::fwrite(line.data(), 1, line.size(), stdout);
  }
  void flush_() override { std::fflush(stdout); }
};

bool is_key(std::string_view word) {
  if (word.empty() || !(std::islower(static_cast<unsigned char>(word[0])) || word[0] == '_'))
    return false;
  for (const char c : word)
    if (!(std::islower(static_cast<unsigned char>(c)) ||
          std::isdigit(static_cast<unsigned char>(c)) || c == '_'))
      return false;
  return true;
}

// A number as JSON only when it reads back the same (no 2^53 rounding of seeds).
nlohmann::ordered_json field_value(std::string_view text) {
  const bool numeric = !text.empty() && text.size() <= 15 &&
                       text.find_first_not_of("-0123456789.") == std::string_view::npos &&
                       text != "-" && text.front() != '.' && text.back() != '.';
  if (numeric) {
    const auto parsed = nlohmann::ordered_json::parse(text, nullptr, false);
    if (!parsed.is_discarded() && parsed.is_number()) return parsed;
  }
  return std::string(text);
}

// "event=listening port=8080 note=\"two words\"" -> fields; nullopt when the
// message is not all key=value pairs (then it is logged whole as "msg").
std::optional<nlohmann::ordered_json> parse_fields(std::string_view message) {
  nlohmann::ordered_json fields = nlohmann::ordered_json::object();
  while (!message.empty()) {
    if (message.front() == ' ') {
      message.remove_prefix(1);
      continue;
    }
    const auto equals = message.find('=');
    if (equals == std::string_view::npos) return std::nullopt;
    const auto key = message.substr(0, equals);
    if (!is_key(key) || fields.contains(key)) return std::nullopt;
    message.remove_prefix(equals + 1);
    std::string_view value;
    if (!message.empty() && message.front() == '"') {
      // A quoted value ends at a quote followed by a space or the end.
      std::size_t end = 1;
      while (true) {
        end = message.find('"', end);
        if (end == std::string_view::npos) return std::nullopt;
        if (end + 1 == message.size() || message[end + 1] == ' ') break;
        ++end;
      }
      fields[std::string(key)] = std::string(message.substr(1, end - 1));
      message.remove_prefix(end + 1);
      continue;
    }
    const auto space = message.find(' ');
    value = message.substr(0, space);
    message.remove_prefix(space == std::string_view::npos ? message.size() : space);
    fields[std::string(key)] = field_value(value);
  }
  if (fields.empty()) return std::nullopt;
  return fields;
}

class JsonFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& message, spdlog::memory_buf_t& dest) override {
    const auto since_epoch = message.time.time_since_epoch();
    const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(since_epoch);
    const auto millis =
        std::chrono::duration_cast<std::chrono::milliseconds>(since_epoch - seconds).count();
    const std::time_t unix_s = seconds.count();
    std::tm utc{};
    gmtime_r(&unix_s, &utc);
    char time_text[40];
    const auto n = std::strftime(time_text, sizeof time_text, "%Y-%m-%dT%H:%M:%S", &utc);
    std::snprintf(time_text + n, sizeof time_text - n, ".%03dZ", static_cast<int>(millis));

    const std::string_view text(message.payload.data(), message.payload.size());
    nlohmann::ordered_json line = {
        {"time", time_text},
        {"level", std::string_view(spdlog::level::to_string_view(message.level).data(),
                                   spdlog::level::to_string_view(message.level).size())}};
    if (auto fields = parse_fields(text))
      for (auto& [key, value] : fields->items()) line[key] = std::move(value);
    else
      line["msg"] = std::string(text);
    const auto dumped = line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    dest.append(dumped.data(), dumped.data() + dumped.size());
    dest.push_back('\n');
  }
  std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<JsonFormatter>();
  }
};

std::unique_ptr<spdlog::formatter> formatter_for(const std::string& format) {
  if (format == "json") return make_json_formatter();
  return std::make_unique<spdlog::pattern_formatter>(text_pattern);
}

spdlog::level::level_enum parse_level(const std::string& name, const std::string& source) {
  for (int level = spdlog::level::trace; level <= spdlog::level::off; ++level) {
    const auto known = spdlog::level::to_string_view(static_cast<spdlog::level::level_enum>(level));
    if (name == std::string_view(known.data(), known.size()))
      return static_cast<spdlog::level::level_enum>(level);
  }
  // spdlog names warn "warning"; both spellings are accepted.
  if (name == "warn") return spdlog::level::warn;
  throw UsageError("serve: " + source + " '" + name + "' is not a log level (" + log_level_names +
                   ")");
}

}  // namespace

std::unique_ptr<spdlog::formatter> make_json_formatter() {
  return std::make_unique<JsonFormatter>();
}

void configure_serve_logging(const LoggingFlags& flags) {
  spdlog::level::level_enum level = spdlog::level::info;
  if (!flags.level.empty()) {
    level = parse_level(flags.level, "--log-level");
  } else if (const char* env = std::getenv("ENDOSWARM_LOG_LEVEL"); env && *env) {
    level = parse_level(env, "ENDOSWARM_LOG_LEVEL");
  }
  if (flags.format != "text" && flags.format != "json")
    throw UsageError("serve: --log-format must be text or json, not '" + flags.format + "'");

  // Access lines: into a size-rotated file at every level, or to standard output
  // at debug (then through stdio's buffer: no write(2) per request, no hand-off
  // to another thread; they reach the output within a second, or with the next
  // lifecycle event, in order, since both write to stdout).
  spdlog::drop(service::request_logger_name);
  std::shared_ptr<spdlog::logger> requests;
  if (!flags.access_log.empty()) {
    const std::filesystem::path path(flags.access_log);
    if (const auto parent = path.parent_path();
        !parent.empty() && !std::filesystem::is_directory(parent))
      throw UsageError("serve: --access-log: the folder " + parent.string() + " does not exist");
    if (std::filesystem::is_directory(path))
      throw UsageError("serve: --access-log: " + path.string() + " is a folder");
    try {
      requests = std::make_shared<spdlog::logger>(
          service::request_logger_name,
          std::make_shared<spdlog::sinks::rotating_file_sink_mt>(
              flags.access_log, flags.access_log_max_bytes, flags.access_log_files));
    } catch (const spdlog::spdlog_ex& e) {
      throw UsageError(std::string("serve: --access-log: ") + e.what());
    }
    requests->set_level(spdlog::level::trace);
  } else {
    requests = std::make_shared<spdlog::logger>(service::request_logger_name,
                                                std::make_shared<BufferedStdoutSink>());
    requests->set_level(level);
  }
  requests->set_formatter(formatter_for(flags.format));
  requests->flush_on(spdlog::level::warn);
  spdlog::register_logger(requests);

  // Lifecycle events: the default logger, flushed line by line.
  auto lifecycle = spdlog::default_logger();
  lifecycle->set_formatter(formatter_for(flags.format));
  lifecycle->set_level(level);

  // The listening line (the only place --port 0 reports its port without
  // --port-file) on the default logger's sinks, at every level.
  spdlog::drop(service::announce_logger_name);
  auto announce = std::make_shared<spdlog::logger>(
      service::announce_logger_name, lifecycle->sinks().begin(), lifecycle->sinks().end());
  announce->set_level(spdlog::level::trace);
  announce->flush_on(spdlog::level::trace);
  spdlog::register_logger(announce);
  spdlog::flush_every(std::chrono::seconds(1));
}

void flush_logs() {
  spdlog::apply_all([](const std::shared_ptr<spdlog::logger>& logger) { logger->flush(); });
}

}  // namespace endoswarm::cli
