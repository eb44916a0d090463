#include "quadplan/core/log.h"

#include <cstdio>
#include <mutex>

namespace quadplan {

namespace {
std::mutex g_mutex;
LogLevel g_level = LogLevel::kInfo;
void stderrSink(LogLevel level, const std::string& msg) {
  static const char* kTags[] = {"debug", "info", "warn", "error"};
  std::fprintf(stderr, "[quadplan %s] %s\n", kTags[static_cast<int>(level)], msg.c_str());
}
LogSink g_sink = stderrSink;
}  // namespace

LogSink setLogSink(LogSink sink) {
  std::lock_guard<std::mutex> lock(g_mutex);
  LogSink prev = g_sink;
  g_sink = sink ? std::move(sink) : LogSink(stderrSink);
  return prev;
}

void setLogLevel(LogLevel min_level) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_level = min_level;
}

void logMessage(LogLevel level, const std::string& msg) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (level < g_level) return;
  g_sink(level, msg);
}

}  // namespace quadplan
